// A "scenarios" section (as in a tuning spec; petune robustness) read into
// ScenarioOptions.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>

#include "petune/core/model.hpp"
#include "petune/objectives/metrics.hpp"

namespace petune::objectives {

// Validated for `problem`; `seed` is the seed when the section gives none.
// Throws InputError naming the field.
ScenarioOptions ParseScenarioOptions(const nlohmann::json& section, std::uint64_t seed,
                                     const Problem& problem);

}  // namespace petune::objectives
