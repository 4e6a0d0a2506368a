// tune's pagmo methods without pagmo2 (PETUNE_WITH_PAGMO=OFF): still
// registered, their runner gives the unavailable answer (core/internal/unavailable.hpp).
#include <string>

#include "petune/core/internal/unavailable.hpp"
#include "registry.hpp"

namespace petune::tuning::internal {

std::string RunPagmoMethod(MethodRun& run) {
  ThrowUnavailable("method.name", "the method \"" + run.method.name + "\"", "pagmo2",
                   "PETUNE_WITH_PAGMO");
}

}  // namespace petune::tuning::internal
