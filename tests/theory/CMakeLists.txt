# tests for theory: assumption checks, bounds, φ8 readings, parameterisations.
petune_add_test(test_theory test_theory.cpp)
target_link_libraries(test_theory PRIVATE petune::theory)
