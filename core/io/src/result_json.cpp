// The simulation result as the `--json` object of `petune simulate`.
#include <algorithm>
#include <cmath>
#include <vector>

#include "petune/io/problem_io.hpp"
#include "problem_internal.hpp"

namespace petune::io {
namespace {

using nlohmann::json;

// NaN / infinity have no JSON spelling: null says "not available".
json NumberOrNull(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

}  // namespace

nlohmann::json ResultToJson(const Problem& problem, const SimulationResult& result) {
  const std::size_t follower_count = problem.system.followers.size();
  // Per-follower counts; a channel that is off (PETM-C without petm_c) is all zeros.
  const auto counts = [&](Channel channel) {
    std::vector<int> per_follower(follower_count, 0);
    if (channel == Channel::kC && !problem.design.petm_c) return per_follower;
    const std::vector<int>& recorded = result.channel(channel).counts;
    for (std::size_t i = 0; i < std::min(follower_count, recorded.size()); ++i) {
      per_follower[i] = recorded[i];
    }
    return per_follower;
  };
  const auto sum = [](const std::vector<int>& values) {
    long total = 0;
    for (int value : values) total += value;
    return total;
  };
  const auto min_inter_event = [&](Channel channel) {
    if (channel == Channel::kC && !problem.design.petm_c) return json(nullptr);
    return NumberOrNull(result.channel(channel).min_inter_event);
  };

  const std::vector<int> a = counts(Channel::kA), b = counts(Channel::kB), c = counts(Channel::kC);
  json out = json::object();
  out["status"] = SimulationStatusName(result.status);
  if (!result.message.empty()) out["message"] = result.message;
  out["events"] = {{"petm_a", a}, {"petm_b", b}, {"petm_c", c}};
  out["metrics"] = {
      {"events_a", sum(a)},
      {"events_b", sum(b)},
      {"events_c", sum(c)},
      {"events_total", sum(a) + sum(b) + sum(c)},
      {"messages", result.messages},
      {"convergence_time", NumberOrNull(result.convergence_time)},
      {"final_error", NumberOrNull(result.final_error)},
      {"max_error", NumberOrNull(result.max_error)},
      {"iae", NumberOrNull(result.iae)},
      {"ise", NumberOrNull(result.ise)},
      {"control_effort", NumberOrNull(result.control_effort)},
      {"min_inter_event_a", min_inter_event(Channel::kA)},
      {"min_inter_event_b", min_inter_event(Channel::kB)},
      {"min_inter_event_c", min_inter_event(Channel::kC)},
  };
  json warnings = json::array();
  for (const RoundOffWarning& warning : result.warnings) warnings.push_back(warning.Message());
  out["warnings"] = std::move(warnings);
  out["horizon"] = problem.simulation.horizon;
  out["end_time"] = NumberOrNull(result.end_time);
  out["tolerance"] = problem.simulation.convergence_tol;
  return out;
}

}  // namespace petune::io
