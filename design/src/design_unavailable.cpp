// petune design without Ipopt (PETUNE_WITH_IPOPT=OFF): the options are
// still checked, then the unavailable answer (core/internal/unavailable.hpp).
#include <string>

#include "petune/core/errors.hpp"
#include "petune/core/internal/unavailable.hpp"
#include "petune/design/design.hpp"

namespace petune::design {

DesignSummary DesignFromTheory(const Problem&, const DesignOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("design", error);
  ThrowUnavailable("design", "petune design", "Ipopt", "PETUNE_WITH_IPOPT");
}

}  // namespace petune::design
