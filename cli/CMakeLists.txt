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
  design_command.cpp
  plot_command.cpp
  plots.cpp
)
target_link_libraries(petune PRIVATE petune::tuning petune::objectives petune::io petune::theory petune::core CLI11::CLI11
                      petune_warnings)
target_compile_definitions(petune PRIVATE PETUNE_VERSION="${PROJECT_VERSION}")
