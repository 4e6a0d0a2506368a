// Starting gains from a tuning spec without the tuning wing
// (PETUNE_BUILD_TUNING=OFF): only tune and pareto ask for them.
#include <string>

#include "common.hpp"
#include "petune/core/internal/unavailable.hpp"

namespace petune::cli {

Problem WithSpecStartingGains(Problem, const std::string&, const nlohmann::json&) {
  ThrowUnavailable("--spec", "starting gains from a tuning spec", "the tuning wing",
                   "PETUNE_BUILD_TUNING");
}

}  // namespace petune::cli
