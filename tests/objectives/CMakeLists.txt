# tests for objectives: metrics, penalties, scenarios, aggregation, the
# robustness study.
petune_add_test(test_objectives test_metrics.cpp test_uncertain.cpp test_robustness.cpp)
petune_unity(test_objectives)
target_link_libraries(test_objectives PRIVATE petune::objectives petune::io)
