# petune::tuning — the PET tuning problem on petune::search: the spec, the
# parameter space, the simulation problem, `tune` and `pareto` (pagmo2
# stage, NLopt ε sweep, outputs).
add_library(petune_tuning
  src/spec.cpp
  src/space.cpp
  src/simulation_problem.cpp
  src/tuner.cpp
  src/tune_front.cpp
  src/pareto.cpp
  src/pareto_output.cpp
  src/pareto_random.cpp
  src/pareto_epsilon.cpp
  src/pareto_refine.cpp
)
# pagmo2's algorithms with their tied stage, or their unavailable answer.
if(PETUNE_WITH_PAGMO)
  target_sources(petune_tuning PRIVATE src/pareto_pagmo.cpp src/tied_space.cpp)
  target_link_libraries(petune_tuning PRIVATE Pagmo::pagmo)
else()
  target_sources(petune_tuning PRIVATE src/pareto_pagmo_unavailable.cpp)
endif()
petune_unity(petune_tuning)
petune_pch(petune_tuning <nlohmann/json.hpp> <Eigen/Core>)
petune_room(tuning)
target_link_libraries(petune_tuning
  PUBLIC petune::search petune::objectives petune::io petune::theory petune::core
         nlohmann_json::nlohmann_json
  PRIVATE NLopt::nlopt Threads::Threads $<BUILD_INTERFACE:petune_warnings>)
