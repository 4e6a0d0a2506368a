# tests for io (add petune_add_test(...) calls here)
