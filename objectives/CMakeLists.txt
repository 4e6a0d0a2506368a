# petune::objectives — what a simulation is worth: named metrics and
# objective/constraint definitions on results, scenario sets (and their
# spec section), units, the decay fit (Ceres), the robustness study and the
# certificate's JSON.
add_library(petune_objectives
  src/metrics.cpp
  src/units.cpp
  src/scenario_spec.cpp
  src/robustness.cpp
  src/certificate.cpp
  src/design_quantities.cpp
)
if(PETUNE_WITH_CERES)
  target_sources(petune_objectives PRIVATE src/decay_fit.cpp)
  target_link_libraries(petune_objectives PRIVATE Ceres::ceres)
else()
  target_sources(petune_objectives PRIVATE src/decay_fit_unavailable.cpp)
endif()
petune_unity(petune_objectives)
petune_room(objectives)
target_link_libraries(petune_objectives PUBLIC petune::core petune::theory nlohmann_json::nlohmann_json
                      PRIVATE petune::io Threads::Threads $<BUILD_INTERFACE:petune_warnings>)
