# petune::objectives — named metrics and objective/constraint definitions on
# simulation results.
add_library(petune_objectives
  src/metrics.cpp
  src/units.cpp
)
petune_unity(petune_objectives)
add_library(petune::objectives ALIAS petune_objectives)
target_include_directories(petune_objectives PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(petune_objectives PROPERTIES EXPORT_NAME objectives)
target_link_libraries(petune_objectives PUBLIC petune::core petune::theory PRIVATE $<BUILD_INTERFACE:petune_warnings>)
