// The ceres method without Ceres (PETUNE_WITH_CERES=OFF): still registered,
// its runner gives the unavailable answer (core/internal/unavailable.hpp).
#include <string>

#include "petune/core/internal/unavailable.hpp"
#include "registry.hpp"

namespace petune::tuning::internal {

std::string RunCeresMethod(MethodRun&) {
  ThrowUnavailable("method.name", "the method \"ceres\"", "Ceres", "PETUNE_WITH_CERES");
}

}  // namespace petune::tuning::internal
