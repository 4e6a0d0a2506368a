# End-to-end tests of the petune executable. Without the tuning wing
# (PETUNE_BUILD_TUNING=OFF) only the robustness suite and the suite of that
# build (tune's unavailable answer, export --format c) are built.
# petune robustness end to end.
petune_add_test(test_robustness_cli test_robustness_cli.cpp)
target_link_libraries(test_robustness_cli PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(test_robustness_cli PRIVATE PETUNE_EXE="$<TARGET_FILE:petune>")
add_dependencies(test_robustness_cli petune)

if(NOT PETUNE_BUILD_TUNING)
  petune_add_test(test_cli_without_tuning test_cli_without_tuning.cpp)
  target_link_libraries(test_cli_without_tuning PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(test_cli_without_tuning PRIVATE PETUNE_EXE="$<TARGET_FILE:petune>")
  add_dependencies(test_cli_without_tuning petune)
  return()
endif()

petune_add_test(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE petune::io petune::core)
target_compile_definitions(test_cli PRIVATE PETUNE_EXE="$<TARGET_FILE:petune>")
add_dependencies(test_cli petune)

# Issue 14's input edges end to end: missing gains (tune, simulate, design),
# design failures.
petune_add_test(test_cli_edges test_cli_edges.cpp)
target_link_libraries(test_cli_edges PRIVATE petune::io petune::core)
target_compile_definitions(test_cli_edges PRIVATE PETUNE_EXE="$<TARGET_FILE:petune>")
add_dependencies(test_cli_edges petune)

# `petune plot` end to end (simulate, tune and pareto directories).
petune_add_test(test_plot test_plot.cpp)
target_link_libraries(test_plot PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(test_plot PRIVATE PETUNE_EXE="$<TARGET_FILE:petune>")
add_dependencies(test_plot petune)

# Mistyped command lines; the generated bash completion and man page.
petune_add_test(test_cli_usage test_cli_usage.cpp)
target_compile_definitions(test_cli_usage PRIVATE PETUNE_EXE="$<TARGET_FILE:petune>"
                           PETUNE_BASH_COMPLETION="${PETUNE_BASH_COMPLETION}"
                           PETUNE_MAN_PAGE="${PETUNE_MAN_PAGE}")
add_dependencies(test_cli_usage petune petune_shell_docs)

# The run directory under concurrent writers, late errors, damaged journals.
petune_add_test(test_cli_reliability test_cli_reliability.cpp)
target_link_libraries(test_cli_reliability PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_reliability PRIVATE PETUNE_EXE="$<TARGET_FILE:petune>")
add_dependencies(test_cli_reliability petune)

# Reliability, round two (issue 31): nesting, signals, links, output sets,
# full disks and file-size limits end to end.
petune_add_test(test_cli_hostile test_cli_hostile.cpp)
target_link_libraries(test_cli_hostile PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_hostile PRIVATE PETUNE_EXE="$<TARGET_FILE:petune>")
add_dependencies(test_cli_hostile petune)

# The memory limit end to end (issue 31, item 2): large delays and horizons.
petune_add_test(test_cli_memory test_cli_memory.cpp)
target_compile_definitions(test_cli_memory PRIVATE PETUNE_EXE="$<TARGET_FILE:petune>")
add_dependencies(test_cli_memory petune)

# What a new user hits (issue 27): output that reads right end to end.
petune_add_test(test_cli_new_user test_cli_new_user.cpp)
target_link_libraries(test_cli_new_user PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_new_user PRIVATE PETUNE_EXE="$<TARGET_FILE:petune>")
add_dependencies(test_cli_new_user petune)

# After gtest_discover_tests: the asan_slow label (tests/asan_slow.cmake says why).
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${PROJECT_SOURCE_DIR}/tests/asan_slow.cmake)

# `petune generate` end to end (the file through check and simulate, errors).
petune_add_test(test_cli_generate test_cli_generate.cpp)
target_compile_definitions(test_cli_generate PRIVATE PETUNE_EXE="$<TARGET_FILE:petune>")
add_dependencies(test_cli_generate petune)
