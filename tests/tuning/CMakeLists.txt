# tests for tuning: the spec's validation, determinism across thread counts,
# kill-and-resume, the Pareto runs, the design from the theory.
petune_add_test(test_tuning
  test_spec.cpp
  test_run.cpp
  test_design_ceres.cpp
  test_pareto.cpp
  test_reliability.cpp
  test_starting_gains.cpp
  test_tune_front.cpp
  test_pareto_steady.cpp
)
petune_unity(test_tuning)
target_link_libraries(test_tuning PRIVATE petune::tuning petune::design petune::codegen)

# tuning::BatchBackend (the MPI evaluator's seam) without MPI.
petune_add_test(test_batch_backend test_batch_backend.cpp)
target_link_libraries(test_batch_backend PRIVATE petune::tuning)

# After gtest_discover_tests: the asan_slow label (tests/asan_slow.cmake says why).
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${PROJECT_SOURCE_DIR}/tests/asan_slow.cmake)
