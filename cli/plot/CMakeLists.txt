# petune_plot — the figure builders of `petune plot` (gnuplot scripts and
# their data from simulate, tune, pareto and robustness directories). A
# library of its own so that tests call it directly; internal to the
# executable (not installed), no CLI11.
add_library(petune_plot STATIC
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
)
petune_unity(petune_plot)
target_include_directories(petune_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(petune_plot PUBLIC petune::io petune::core nlohmann_json::nlohmann_json
                      PRIVATE petune_warnings)
