# petune::design — a certified design from the theory alone (petune design):
# Ipopt over μ and the gains' poles with the paper's bounds as constraints.
# With PETUNE_WITH_IPOPT=OFF, DesignFromTheory gives the unavailable answer.
add_library(petune_design src/design.cpp)
# The backend, or its unavailable answer.
if(PETUNE_WITH_IPOPT)
  target_sources(petune_design PRIVATE src/design_ipopt.cpp)
else()
  target_sources(petune_design PRIVATE src/design_unavailable.cpp)
endif()
petune_unity(petune_design)
petune_room(design)
target_link_libraries(petune_design PUBLIC petune::core nlohmann_json::nlohmann_json
                      PRIVATE petune::theory petune::io $<BUILD_INTERFACE:petune_warnings>)
if(PETUNE_WITH_IPOPT)
  target_link_libraries(petune_design PRIVATE PkgConfig::IPOPT)
endif()
