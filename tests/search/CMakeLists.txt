# tests for search, without a simulation problem: every registered method on
# analytic problems with known optima (one harness), the thread pool and the
# batch evaluator.
petune_add_test(test_search test_harness.cpp test_thread_pool.cpp test_steady.cpp)
petune_unity(test_search)
target_link_libraries(test_search PRIVATE petune::search)
