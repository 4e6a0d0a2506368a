# tests for generate: graph families, plants, gains, the problem-file round trip.
petune_add_test(test_generate test_generate.cpp)
target_link_libraries(test_generate PRIVATE petune::generate petune::io petune::theory)
