# tests for core (add petune_add_test(...) calls here)
