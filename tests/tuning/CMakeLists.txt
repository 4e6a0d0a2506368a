# tests for tuning: every method on analytic problems (one harness), the
# spec's validation, determinism across thread counts, kill-and-resume.
petune_add_test(test_tuning
  test_harness.cpp
  test_spec.cpp
  test_run.cpp
  test_design_ceres.cpp
  test_pareto.cpp
  test_thread_pool.cpp
)
target_link_libraries(test_tuning PRIVATE petune::tuning)

# The deployable C controller, built with cc and compared with the simulator.
petune_add_test(test_export_c test_export_c.cpp)
target_link_libraries(test_export_c PRIVATE petune::tuning)
