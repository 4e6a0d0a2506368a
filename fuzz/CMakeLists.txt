# libFuzzer targets (PETUNE_FUZZ=ON, clang only; scripts/sanitize.sh builds and
# runs them). Link-time -fsanitize=fuzzer brings libFuzzer's main; the
# libraries are compiled with -fsanitize=fuzzer-no-link (top level).
add_executable(petune_fuzz_problem fuzz_problem.cpp)
target_link_libraries(petune_fuzz_problem PRIVATE petune::io petune::core petune_warnings)
target_link_options(petune_fuzz_problem PRIVATE -fsanitize=fuzzer)
# The problem comparison shared with the io tests.
target_include_directories(petune_fuzz_problem PRIVATE ${PROJECT_SOURCE_DIR}/tests/io)

# The tuning spec (ReadJsonFile, ParseTuningSpec, the parameter space, the
# pareto section) against the paper's problem.
add_executable(petune_fuzz_spec fuzz_spec.cpp)
target_link_libraries(petune_fuzz_spec PRIVATE petune::tuning petune::io petune::core
                                               petune_warnings)
target_link_options(petune_fuzz_spec PRIVATE -fsanitize=fuzzer)

# The journal reader of --resume on a corrupted run.sqlite.
add_executable(petune_fuzz_journal fuzz_journal.cpp)
target_link_libraries(petune_fuzz_journal PRIVATE petune::tuning petune_warnings)
target_link_options(petune_fuzz_journal PRIVATE -fsanitize=fuzzer)
