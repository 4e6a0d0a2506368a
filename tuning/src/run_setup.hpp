// Private to petune::tuning: what Tune and RunPareto both do before they
// search (their options' shared checks, the --seed override).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "petune/tuning/spec.hpp"

namespace petune::tuning::internal {

// The checks TuneOptions::IsValid and ParetoOptions::IsValid share.
inline bool ValidRunOptions(double constraint_tolerance, bool resume,
                            const std::string& journal_path, std::string* error) {
  if (!(constraint_tolerance >= 0)) {
    *error = "constraint_tolerance must be >= 0";
    return false;
  }
  if (resume && journal_path.empty()) {
    *error = "resume needs a journal path";
    return false;
  }
  return true;
}

// The spec with `seed` (when given) as its seed; the scenario seed follows it
// when the spec left the two equal.
inline TuningSpec WithSeed(TuningSpec spec, const std::optional<std::uint64_t>& seed) {
  if (seed) {
    if (spec.scenarios.seed == spec.seed) spec.scenarios.seed = *seed;
    spec.seed = *seed;
  }
  return spec;
}

// The spec with `budget` (when given) as its budget (--budget).
inline TuningSpec WithBudget(TuningSpec spec, const std::optional<std::int64_t>& budget) {
  if (budget) spec.budget = *budget;
  return spec;
}

}  // namespace petune::tuning::internal
