petune_add_test(test_simulator test_simulator.cpp test_simulator_limits.cpp test_tables.cpp
                test_noise_loss.cpp test_delay_loss_a.cpp)
petune_unity(test_simulator)
target_link_libraries(test_simulator PRIVATE petune::core)
petune_add_test(test_simulator_variants test_simulator_variants.cpp)
target_link_libraries(test_simulator_variants PRIVATE petune::core)
