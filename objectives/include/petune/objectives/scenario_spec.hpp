// A "scenarios" section (as in a tuning spec; petune robustness) read into
// ScenarioOptions.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "petune/core/model.hpp"
#include "petune/objectives/metrics.hpp"

namespace petune::objectives {

// Validated for `problem`; `seed` is the seed when the section gives none.
// Throws InputError naming the field.
ScenarioOptions ParseScenarioOptions(const nlohmann::json& section, std::uint64_t seed,
                                     const Problem& problem);

// A scenario file as `petune robustness --scenarios` and petune.robustness
// read it: a tuning spec (its "scenarios" section, its "seed" the default
// scenario seed) or the section alone; `count` and `seed`, when given,
// replace the file's. The paths name the fields in errors (the CLI's
// options, Python's arguments).
struct ScenarioFileOptions {
  std::optional<long long> count;  // in [1, 100000]
  std::optional<long long> seed;   // >= 0
  std::string file_path = "--scenarios";
  std::string count_path = "--count";
  std::string seed_path = "--seed";
};
ScenarioOptions ReadScenarioFile(const nlohmann::json& document, const Problem& problem,
                                 const ScenarioFileOptions& options = {});

}  // namespace petune::objectives
