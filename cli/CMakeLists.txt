# The petune executable (CLI11 subcommands). Only this target prints or
# chooses exit codes.
add_executable(petune
  main.cpp
  common.cpp
  simulate_command.cpp
  check_command.cpp
  reproduce_command.cpp
  tune_command.cpp
  pareto_command.cpp
  export_command.cpp
  robustness_command.cpp
  design_command.cpp
  generate_command.cpp
  plot_command.cpp
  plots.cpp
  plot_files.cpp
  plot_gnuplot.cpp
  plot_labels.cpp
  plot_simulation_data.cpp
  plot_signals.cpp
  plot_events.cpp
  plot_pareto.cpp
  plot_tune.cpp
  plot_robustness.cpp
  usage.cpp
  shell_docs.cpp
  mpi_run.cpp
)
petune_unity(petune)
petune_pch(petune <CLI/CLI.hpp> <nlohmann/json.hpp> <Eigen/Core>)
target_link_libraries(petune PRIVATE petune::tuning petune::objectives petune::io petune::generate petune::theory petune::core CLI11::CLI11
                      petune_warnings)
target_compile_definitions(petune PRIVATE PETUNE_VERSION="${PROJECT_VERSION}"
                           PETUNE_WITH_MPI=$<BOOL:${PETUNE_WITH_MPI}>)
if(PETUNE_WITH_MPI)
  target_link_libraries(petune PRIVATE petune::mpi)
endif()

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
