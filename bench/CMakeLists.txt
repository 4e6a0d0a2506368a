add_executable(petune_bench bench_simulator.cpp)
target_link_libraries(petune_bench PRIVATE petune::core benchmark::benchmark petune_warnings)
