petune_add_test(test_simulator test_simulator.cpp)
target_link_libraries(test_simulator PRIVATE petune::core)
