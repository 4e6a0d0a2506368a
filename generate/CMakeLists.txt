# petune::generate — generated networks (graph families, plant families,
# pole-placement designs) as petune::Problem: `petune generate` and the
# network benchmarks.
add_library(petune_generate
  src/network.cpp
)
add_library(petune::generate ALIAS petune_generate)
target_include_directories(petune_generate PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(petune_generate PROPERTIES EXPORT_NAME generate)
target_link_libraries(petune_generate PUBLIC petune::core PRIVATE petune::theory
                      $<BUILD_INTERFACE:petune_warnings>)
