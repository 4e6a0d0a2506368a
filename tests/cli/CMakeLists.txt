# tests for cli (add petune_add_test(...) calls here)
