// The simulation result as the `--json` object of `petune simulate`.
#include <cmath>
#include <string>

#include "petune/core/metric_table.hpp"
#include "petune/io/problem_io.hpp"
#include "problem_internal.hpp"

namespace petune::io {
namespace {

using nlohmann::json;

// NaN / infinity have no JSON spelling: null says "not available".
json NumberOrNull(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

}  // namespace

nlohmann::json ResultToJson(const Problem& problem, const SimulationResult& result) {
  const int followers = static_cast<int>(problem.system.followers.size());
  json out = json::object();
  out["status"] = SimulationStatusName(result.status);
  if (!result.message.empty()) out["message"] = result.message;
  // Per channel and follower: the metric table's events_{c}.<i>, so that a
  // channel that is off (PETM-C without petm_c) has zero triggers.
  json events = json::object();
  const MetricDefinition& events_row = MetricRow(MetricId::kEvents);
  for (const ChannelInfo& info : Channels()) {
    json counts = json::array();
    for (int i = 1; i <= followers; ++i)
      counts.push_back(
          static_cast<long long>(events_row.compute(problem, result, info.channel, i)));
    events[std::string(info.file_key)] = std::move(counts);
  }
  out["events"] = std::move(events);
  // Every simulation metric of the table, computed by the table; undefined
  // (not converged, no trigger, channel off) is null. Counts are integers.
  json metrics = json::object();
  for (const MetricName& n : ExpandMetricNames(followers, false)) {
    const MetricDefinition& d = *n.definition;
    if (d.source != MetricSource::kSimulation) continue;
    const double v = d.compute(problem, result, n.channel, n.follower);
    metrics[n.name] =
        d.unit == "count" && std::isfinite(v) ? json(static_cast<long long>(v)) : NumberOrNull(v);
  }
  out["metrics"] = std::move(metrics);
  json warnings = json::array();
  for (const RoundOffWarning& warning : result.warnings) warnings.push_back(warning.Message());
  out["warnings"] = std::move(warnings);
  out["horizon"] = problem.simulation.horizon;
  out["end_time"] = NumberOrNull(result.end_time);
  out["tolerance"] = problem.simulation.convergence_tol;
  return out;
}

}  // namespace petune::io
