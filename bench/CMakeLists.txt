add_executable(petune_bench bench_simulator.cpp bench_network.cpp bench_hand_written.cpp)
target_link_libraries(petune_bench PRIVATE petune::core petune::generate petune::theory
                      benchmark::benchmark petune_warnings)
