# tests for theory: assumption checks, bounds, φ8 readings, parameterisations.
petune_add_test(test_theory test_theory.cpp)
target_link_libraries(test_theory PRIVATE petune::theory)
# The structured (large-graph) path against the dense one, on generated networks.
petune_add_test(test_graph_algebra test_graph_algebra.cpp)
target_link_libraries(test_graph_algebra PRIVATE petune::theory petune::generate)
# After gtest_discover_tests: the asan_slow label (tests/asan_slow.cmake says why).
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${PROJECT_SOURCE_DIR}/tests/asan_slow.cmake)
