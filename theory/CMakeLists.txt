# petune::theory — assumption checks, certified bounds, parameterisations.
# Eigen + SLICOT (Lyapunov SB03MD / SB03MY, Riccati SB02OD, pole placement SB01BD),
# Spectra (header-only Lanczos, private) for the norms of large graphs.
add_library(petune_theory
  src/theory.cpp
  src/assumptions.cpp
  src/bounds.cpp
  src/graph_algebra.cpp
  src/lyapunov.cpp
  src/lambert_w.cpp
  src/parameterisation.cpp
)
petune_unity(petune_theory)
petune_room(theory)
target_link_libraries(petune_theory PUBLIC petune::core
                      PRIVATE $<BUILD_INTERFACE:Spectra::Spectra> ${SLICOT_LIBRARY} ${LAPACK_LIBRARIES} gfortran $<BUILD_INTERFACE:petune_warnings>)
