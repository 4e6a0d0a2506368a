# petune::generate — generated networks (graph families, plant families,
# pole-placement designs) as petune::Problem: `petune generate` and the
# network benchmarks.
add_library(petune_generate
  src/network.cpp
)
petune_room(generate)
target_link_libraries(petune_generate PUBLIC petune::core PRIVATE petune::theory
                      $<BUILD_INTERFACE:petune_warnings>)
