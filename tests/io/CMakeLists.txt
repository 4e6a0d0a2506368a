# tests for io: the problem file, overrides, the parameter table, Validate.
petune_add_test(test_io
  test_problem_io.cpp
  test_overrides.cpp
  test_parameters.cpp
  test_validate.cpp
  test_result_json.cpp
  test_files.cpp
  test_problem_edges.cpp
)
petune_unity(test_io)
target_link_libraries(test_io PRIVATE petune::io)
