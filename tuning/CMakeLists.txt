# petune::tuning — parameter spaces, batch evaluator, optimiser adapters
# (NLopt, Ceres, Ipopt), run journal (SQLite), export, Pareto fronts (pagmo2).
find_package(Pagmo REQUIRED)
add_library(petune_tuning
  src/spec.cpp
  src/space.cpp
  src/problem.cpp
  src/evaluator.cpp
  src/ceres_fit.cpp
  src/ceres_tuning.cpp
  src/journal.cpp
  src/run_lock.cpp
  src/optimizer.cpp
  src/methods.cpp
  src/nlopt_methods.cpp
  src/random_search.cpp
  src/pagmo_single.cpp
  src/tuner.cpp
  src/design.cpp
  src/pareto.cpp
  src/pareto_archive.cpp
  src/pareto_output.cpp
  src/pareto_pagmo.cpp
  src/pareto_epsilon.cpp
  src/pagmo_adapter.cpp
  src/export.cpp
  src/export_c.cpp
  src/export_c_header.cpp
  src/export_c_runtime.cpp
  src/export_c_example.cpp
  src/export_design_header.cpp
)
add_library(petune::tuning ALIAS petune_tuning)
target_include_directories(petune_tuning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(petune_tuning
  PUBLIC petune::objectives petune::io petune::theory petune::core nlohmann_json::nlohmann_json
  PRIVATE Pagmo::pagmo NLopt::nlopt Ceres::ceres PkgConfig::IPOPT SQLite::SQLite3 Threads::Threads
          petune_warnings)
