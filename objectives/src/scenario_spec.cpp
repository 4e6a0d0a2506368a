#include "petune/objectives/scenario_spec.hpp"

#include <string>
#include <utility>

#include "petune/core/errors.hpp"
#include "petune/io/internal/spec_values.hpp"

namespace petune::objectives {
namespace {

using io::spec_json::CheckKeys;
using io::spec_json::Integer;
using io::spec_json::Number;
using io::spec_json::String;
using nlohmann::json;

// A spread: a number (every nonzero entry) or a rectangular matrix.
Eigen::MatrixXd Spread(const json& j, const std::string& path) {
  if (j.is_number()) return Eigen::MatrixXd::Constant(1, 1, Number(j, path));
  if (!j.is_array() || j.empty() || !j[0].is_array() || j[0].empty())
    throw InputError(path, "expected a number or a matrix (nested arrays of numbers)");
  Eigen::MatrixXd m(static_cast<Eigen::Index>(j.size()), static_cast<Eigen::Index>(j[0].size()));
  for (std::size_t r = 0; r < j.size(); ++r) {
    const std::string row = path + "[" + std::to_string(r) + "]";
    if (!j[r].is_array() || j[r].size() != j[0].size())
      throw InputError(row, "expected " + std::to_string(j[0].size()) + " numbers (every row)");
    for (std::size_t c = 0; c < j[r].size(); ++c)
      m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) =
          Number(j[r][c], row + "[" + std::to_string(c) + "]");
  }
  return m;
}

}  // namespace

ScenarioOptions ParseScenarioOptions(const json& j, std::uint64_t seed, const Problem& problem) {
  CheckKeys(j, "scenarios",
            {"count", "include_nominal", "seed", "x0_spread", "v0_spread", "aggregate", "quantile",
             "A_relative_spread", "A_absolute_spread", "B_relative_spread", "B_absolute_spread",
             "S_frequency_spread"});
  ScenarioOptions s;
  s.seed = seed;
  if (j.contains("count"))
    s.count = static_cast<int>(Integer(j["count"], "scenarios.count", 0, 100000));
  if (j.contains("include_nominal")) {
    if (!j["include_nominal"].is_boolean())
      throw InputError("scenarios.include_nominal", "expected a boolean");
    s.include_nominal = j["include_nominal"].get<bool>();
  }
  if (j.contains("seed"))
    s.seed = static_cast<std::uint64_t>(Integer(j["seed"], "scenarios.seed", 0, INT64_MAX));
  if (j.contains("x0_spread")) s.x0_spread = Number(j["x0_spread"], "scenarios.x0_spread");
  if (j.contains("v0_spread")) s.v0_spread = Number(j["v0_spread"], "scenarios.v0_spread");
  for (const auto& [key, target] : {std::pair{"A_relative_spread", &s.A_relative_spread},
                                    std::pair{"A_absolute_spread", &s.A_absolute_spread},
                                    std::pair{"B_relative_spread", &s.B_relative_spread},
                                    std::pair{"B_absolute_spread", &s.B_absolute_spread}})
    if (j.contains(key)) *target = Spread(j[key], std::string("scenarios.") + key);
  if (j.contains("S_frequency_spread"))
    s.S_frequency_spread = Number(j["S_frequency_spread"], "scenarios.S_frequency_spread");
  if (j.contains("aggregate")) {
    const std::string a = String(j["aggregate"], "scenarios.aggregate");
    if (a == "mean") {
      s.aggregate = Aggregate::kMean;
    } else if (a == "quantile") {
      s.aggregate = Aggregate::kQuantile;
    } else if (a != "max") {
      throw InputError("scenarios.aggregate", "expected \"max\", \"mean\" or \"quantile\"");
    }
  }
  if (j.contains("quantile")) {
    if (s.aggregate != Aggregate::kQuantile)
      throw InputError("scenarios.quantile", "needs \"aggregate\": \"quantile\"");
    s.quantile = Number(j["quantile"], "scenarios.quantile");
    if (!(s.quantile >= 0 && s.quantile <= 1))
      throw InputError("scenarios.quantile", "must lie in [0, 1]");
  }
  std::string error;
  if (!s.IsValid(&error)) throw InputError("scenarios", error);
  CheckSpreadShapes(problem, s);
  return s;
}

ScenarioOptions ReadScenarioFile(const json& document, const Problem& problem,
                                 const ScenarioFileOptions& options) {
  if (!document.is_object()) throw InputError(options.file_path, "expected a JSON object");
  const json section = document.contains("scenarios") ? document["scenarios"] : document;
  std::uint64_t seed = 1;
  if (document.contains("seed") && document["seed"].is_number_unsigned())
    seed = document["seed"].get<std::uint64_t>();
  ScenarioOptions scenarios = ParseScenarioOptions(section, seed, problem);
  if (options.count) {
    if (*options.count < 1 || *options.count > 100000)
      throw InputError(options.count_path, "must lie in [1, 100000]");
    scenarios.count = static_cast<int>(*options.count);
  }
  if (options.seed) {
    if (*options.seed < 0) throw InputError(options.seed_path, "must be >= 0");
    scenarios.seed = static_cast<std::uint64_t>(*options.seed);
  }
  return scenarios;
}

}  // namespace petune::objectives
