# petune::objectives — named metrics and objective/constraint definitions on
# simulation results.
add_library(petune_objectives
  src/metrics.cpp
)
add_library(petune::objectives ALIAS petune_objectives)
target_include_directories(petune_objectives PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(petune_objectives PUBLIC petune::core petune::theory PRIVATE petune_warnings)
