# petune::search — the generic half of the tuning wing: the problem interface
# (any type with fitness() and get_bounds()), the batch evaluator, the run
# journal (SQLite) and run lock, the optimiser with its method registry
# (methods/: NLopt, random search, Ceres, pagmo2) and the Pareto archive.
# Knows nothing of simulations: tests/search drives it on analytic problems.
add_library(petune_search
  src/problem.cpp
  src/evaluator.cpp
  src/journal.cpp
  src/run_lock.cpp
  src/optimizer.cpp
  src/method_spec.cpp
  src/pareto_archive.cpp
  src/methods/registry.cpp
  src/methods/nlopt.cpp
  src/methods/random.cpp
  src/methods/memetic.cpp
)
# Optional backends: a file per backend, or its unavailable answer
# (core/internal/unavailable.hpp) when the option is off.
if(PETUNE_WITH_CERES)
  target_sources(petune_search PRIVATE src/methods/ceres.cpp)
  target_link_libraries(petune_search PRIVATE Ceres::ceres)
else()
  target_sources(petune_search PRIVATE src/methods/ceres_unavailable.cpp)
endif()
if(PETUNE_WITH_PAGMO)
  target_sources(petune_search PRIVATE src/methods/pagmo.cpp src/methods/pagmo_udp.cpp
                 src/hypervolume_pagmo.cpp)
  target_link_libraries(petune_search PRIVATE Pagmo::pagmo)
else()
  # Without pagmo2 the archive's hypervolume is computed by slicing.
  target_sources(petune_search PRIVATE src/methods/pagmo_unavailable.cpp src/hypervolume_sliced.cpp)
endif()
petune_unity(petune_search)
petune_pch(petune_search <nlohmann/json.hpp> <Eigen/Core>)
petune_room(search)
target_link_libraries(petune_search
  PUBLIC petune::objectives petune::core nlohmann_json::nlohmann_json
  PRIVATE petune::io NLopt::nlopt SQLite::SQLite3 Threads::Threads $<BUILD_INTERFACE:petune_warnings>)
