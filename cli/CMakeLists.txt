# The petune executable (CLI11 subcommands): commands/ (one file a command),
# support/ (options shared by commands, usage errors, the generated shell
# docs, mpirun), plot/ (the figure builders, a library of their own). Only
# this folder prints or chooses exit codes.
add_subdirectory(plot)

add_executable(petune
  main.cpp
  commands/check.cpp
  commands/simulate.cpp
  commands/reproduce.cpp
  commands/export.cpp
  commands/robustness.cpp
  commands/design.cpp
  commands/generate.cpp
  commands/plot.cpp
  commands/report.cpp
  support/common.cpp
  support/run_report.cpp
  support/usage.cpp
  support/shell_docs.cpp
)
target_include_directories(petune PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(petune PRIVATE petune_plot petune::report petune::design petune::codegen petune::objectives
                      petune::io petune::generate petune::theory petune::core CLI11::CLI11
                      petune_warnings)
# The tuning wing, or tune and pareto's unavailable answer.
if(PETUNE_BUILD_TUNING)
  target_sources(petune PRIVATE commands/tune.cpp commands/pareto.cpp support/starting_gains.cpp)
  target_link_libraries(petune PRIVATE petune::tuning petune::search)
  # Evaluations on other ranks under mpirun, or one process.
  if(PETUNE_WITH_MPI)
    target_sources(petune PRIVATE support/mpi_run.cpp)
    target_link_libraries(petune PRIVATE petune::mpi)
  else()
    target_sources(petune PRIVATE support/mpi_run_none.cpp)
  endif()
else()
  target_sources(petune PRIVATE commands/search_unavailable.cpp
                 support/starting_gains_unavailable.cpp)
endif()
petune_unity(petune)
petune_pch(petune <CLI/CLI.hpp> <nlohmann/json.hpp> <Eigen/Core>)
target_compile_definitions(petune PRIVATE PETUNE_VERSION="${PROJECT_VERSION}")
# The bash completion script and the man page, generated from the command
# definitions of the executable just built (`petune --generate KIND`);
# installed by cmake/install.cmake, read by tests/cli/test_cli_usage.cpp.
set(PETUNE_BASH_COMPLETION ${CMAKE_CURRENT_BINARY_DIR}/petune.bash)
set(PETUNE_MAN_PAGE ${CMAKE_CURRENT_BINARY_DIR}/petune.1)
set(PETUNE_BASH_COMPLETION ${PETUNE_BASH_COMPLETION} PARENT_SCOPE)
set(PETUNE_MAN_PAGE ${PETUNE_MAN_PAGE} PARENT_SCOPE)
add_custom_command(
  OUTPUT ${PETUNE_BASH_COMPLETION} ${PETUNE_MAN_PAGE}
  COMMAND ${CMAKE_COMMAND} -DPETUNE_EXE=$<TARGET_FILE:petune> -DKIND=bash-completion
          -DOUTPUT=${PETUNE_BASH_COMPLETION} -P ${CMAKE_CURRENT_SOURCE_DIR}/generate.cmake
  COMMAND ${CMAKE_COMMAND} -DPETUNE_EXE=$<TARGET_FILE:petune> -DKIND=man
          -DOUTPUT=${PETUNE_MAN_PAGE} -P ${CMAKE_CURRENT_SOURCE_DIR}/generate.cmake
  DEPENDS petune ${CMAKE_CURRENT_SOURCE_DIR}/generate.cmake
  COMMENT "Generating petune's bash completion and man page"
  VERBATIM)
add_custom_target(petune_shell_docs ALL DEPENDS ${PETUNE_BASH_COMPLETION} ${PETUNE_MAN_PAGE})
