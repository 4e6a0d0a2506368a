// The one instantiation of the complex Eigen decompositions declared extern in
// petune/core/internal/eigen_solvers.hpp (build time only; the real and the complex
// ones are two files that build in parallel).
#define PETUNE_EIGEN_SOLVERS_INSTANTIATE
#include "petune/core/internal/eigen_solvers.hpp"

PETUNE_EIGEN_SOLVERS_COMPLEX()
