# petune::tuning — parameter spaces, batch evaluator, optimiser adapters
# (NLopt, Ceres, Ipopt), run journal (SQLite), export, Pareto fronts (pagmo2).
if(PETUNE_WITH_PAGMO)
  find_package(Pagmo REQUIRED)
endif()
add_library(petune_tuning
  src/spec.cpp
  src/space.cpp
  src/problem.cpp
  src/evaluator.cpp
  src/journal.cpp
  src/run_lock.cpp
  src/optimizer.cpp
  src/methods.cpp
  src/nlopt_methods.cpp
  src/random_search.cpp
  src/tuner.cpp
  src/design.cpp
  src/robustness.cpp
  src/pareto.cpp
  src/pareto_archive.cpp
  src/pareto_output.cpp
  src/pareto_pagmo.cpp
  src/pareto_epsilon.cpp
  src/export.cpp
  src/export_c.cpp
  src/export_c_header.cpp
  src/export_c_runtime.cpp
  src/export_c_example.cpp
  src/export_design_header.cpp
  src/unavailable.cpp
)
petune_unity(petune_tuning)
petune_pch(petune_tuning <nlohmann/json.hpp> <Eigen/Core>)
add_library(petune::tuning ALIAS petune_tuning)
target_include_directories(petune_tuning PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(petune_tuning PROPERTIES EXPORT_NAME tuning)
target_link_libraries(petune_tuning
  PUBLIC petune::objectives petune::io petune::theory petune::core nlohmann_json::nlohmann_json
  PRIVATE NLopt::nlopt SQLite::SQLite3 Threads::Threads $<BUILD_INTERFACE:petune_warnings>)
# The optional backends (top-level options); when one is off, unavailable.cpp
# and #if guards in design.cpp, pareto_pagmo.cpp and pareto_archive.cpp name it.
if(PETUNE_WITH_CERES)
  target_sources(petune_tuning PRIVATE src/ceres_fit.cpp src/ceres_tuning.cpp)
  target_link_libraries(petune_tuning PRIVATE Ceres::ceres)
endif()
if(PETUNE_WITH_IPOPT)
  target_link_libraries(petune_tuning PRIVATE PkgConfig::IPOPT)
endif()
if(PETUNE_WITH_PAGMO)
  target_sources(petune_tuning PRIVATE src/pagmo_single.cpp src/pagmo_adapter.cpp)
  target_link_libraries(petune_tuning PRIVATE Pagmo::pagmo)
endif()
target_compile_definitions(petune_tuning PRIVATE
  PETUNE_WITH_CERES=$<BOOL:${PETUNE_WITH_CERES}> PETUNE_WITH_IPOPT=$<BOOL:${PETUNE_WITH_IPOPT}>
  PETUNE_WITH_PAGMO=$<BOOL:${PETUNE_WITH_PAGMO}>)
