# tests for theory (add petune_add_test(...) calls here)
