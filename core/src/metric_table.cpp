#include "petune/core/metric_table.hpp"

#include <array>
#include <cmath>
#include <limits>

#include "petune/core/simulator.hpp"

namespace petune {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool Active(const Problem& p, Channel c) { return Info(c).active(p.design); }

// Triggers of channel c: of follower `follower` (1-based), or of all (0). A
// channel that is off has none.
double Events(const Problem& p, const SimulationResult& r, Channel c, int follower) {
  if (!Active(p, c)) return 0.0;
  const std::vector<int>& counts = r.channel(c).counts;
  if (follower > 0) return follower <= static_cast<int>(counts.size()) ? counts[follower - 1] : 0.0;
  double total = 0.0;
  for (int n : counts) total += n;
  return total;
}

// Messages of channel c lost on their link (SimulationOptions::loss_a, loss_b, loss_c).
double Lost(const Problem& p, const SimulationResult& r, Channel c, int) {
  if (!Active(p, c)) return 0.0;
  double total = 0.0;
  for (int n : r.channel(c).lost) total += n;
  return total;
}

double EventsTotal(const Problem& p, const SimulationResult& r, Channel, int) {
  double total = 0.0;
  for (const ChannelInfo& info : Channels()) total += Events(p, r, info.channel, 0);
  return total;
}

double MinInterEvent(const Problem& p, const SimulationResult& r, Channel c, int) {
  return Active(p, c) ? r.channel(c).min_inter_event : kNaN;
}

// Where a pruned run left its scope (SimulationResult::scope_exit).
double ExitTime(const ScopeExit& x) { return x.time; }
double ExitMessages(const ScopeExit& x) { return x.messages; }
double ExitError(const ScopeExit& x) { return x.max_error; }
double ExitConvergence(const ScopeExit& x) { return x.convergence_so_far; }

constexpr MetricBetter kLower = MetricBetter::kLower;
constexpr MetricBetter kHigher = MetricBetter::kHigher;
constexpr MetricSource kSim = MetricSource::kSimulation;

#define PETUNE_RESULT_FIELD(field)                              \
  [](const Problem&, const SimulationResult& r, Channel, int) { \
    return static_cast<double>(r.field);                        \
  }

const std::array<MetricDefinition, 21> kMetrics{{
    {MetricId::kEvents, "events_{c}", "count", "{C} triggers", kLower, kSim,
     MetricUndefined::kNever, true, true, false,
     "triggers of the channel at 0 < t <= horizon (t = 0 is an event, not a trigger)", &Events},
    {MetricId::kEventsTotal, "events_total", "count", "triggers (all channels)", kLower, kSim,
     MetricUndefined::kNever, false, false, false, "sum of events_{c} over the channels",
     &EventsTotal},
    {MetricId::kMessages, "messages", "count", "messages", kLower, kSim, MetricUndefined::kNever,
     false, false, false,
     "PETM-A broadcasts x out-degree + PETM-B + PETM-C triggers (the paper's Table 1 count)",
     PETUNE_RESULT_FIELD(messages), nullptr, nullptr, MetricScopeLimit::kMessageLimit},
    {MetricId::kLost, "lost_{c}", "count", "{C} messages lost", kLower, kSim,
     MetricUndefined::kNever, true, false, false,
     "messages of the channel lost on their link (simulation.loss_a / loss_b / loss_c; a "
     "PETM-A broadcast is one message per receiver; 0 when off)",
     &Lost},
    {MetricId::kConvergenceTime, "convergence_time", "s", "convergence time", kLower, kSim,
     MetricUndefined::kNotConverged, false, false, false,
     "last downward crossing of simulation.convergence_tol by max_i |e_i|, interpolated "
     "between RK4 steps; undefined when max_i |e_i| is not below the tolerance at the horizon",
     [](const Problem&, const SimulationResult& r, Channel, int) {
       return r.converged() ? r.convergence_time : kNaN;
     },
     nullptr, nullptr, MetricScopeLimit::kConvergenceDeadline},
    {MetricId::kIae, "iae", "output*s", "IAE", kLower, kSim, MetricUndefined::kNever, false, false,
     false, "sum_i integral of |e_i| dt (trapezoidal on the RK4 steps)", PETUNE_RESULT_FIELD(iae)},
    {MetricId::kIse, "ise", "output^2*s", "ISE", kLower, kSim, MetricUndefined::kNever, false,
     false, false, "sum_i integral of |e_i|^2 dt", PETUNE_RESULT_FIELD(ise)},
    {MetricId::kFinalError, "final_error", "output", "final error max_i |e_i|", kLower, kSim,
     MetricUndefined::kNever, false, false, false,
     "max_i |e_i| over [horizon - final_window, horizon]", PETUNE_RESULT_FIELD(final_error)},
    {MetricId::kMaxError, "max_error", "output", "largest error", kLower, kSim,
     MetricUndefined::kNever, false, false, false, "max_i |e_i| over the whole run",
     PETUNE_RESULT_FIELD(max_error)},
    {MetricId::kControlEffort, "control_effort", "input^2*s", "control effort", kLower, kSim,
     MetricUndefined::kNever, false, false, false,
     "sum_i integral of |u_i|^2 dt (the applied input)", PETUNE_RESULT_FIELD(control_effort)},
    {MetricId::kMinInterEvent, "min_inter_event_{c}", "s", "{C} shortest inter-event time", kHigher,
     kSim, MetricUndefined::kNoTrigger, true, false, false,
     "smallest interval between consecutive events of one follower, t = 0 included; "
     "undefined without a trigger (or with the channel off)",
     &MinInterEvent},
    {MetricId::kMarginT, "margin_T", "1", "margin of T", kHigher, MetricSource::kTheory,
     MetricUndefined::kNoBound, false, false, true,
     "1 - T / T_max (eq:10-1); -1 when T_max does not exist", nullptr,
     &CertificateValues::margin_T},
    {MetricId::kMarginTs, "margin_Ts", "1", "margin of Ts", kHigher, MetricSource::kTheory,
     MetricUndefined::kNoBound, false, false, true,
     "min_i (1 - Ts_i / Ts_i,max) (eq:16-1, eq:16-1-2-1 with PETM-C); -1 when a bound does not "
     "exist",
     nullptr, &CertificateValues::margin_Ts},
    {MetricId::kCertified, "certified", "1", "certified", kHigher, MetricSource::kTheory,
     MetricUndefined::kNever, false, false, true,
     "1 when every required check of the theory passes, else 0", nullptr,
     &CertificateValues::certified},
    {MetricId::kPhi8Max, "phi8_max", "output", "ultimate bound phi_8", kLower,
     MetricSource::kTheory, MetricUndefined::kNoBound, false, false, true,
     "max_i phi_i8, the certified ultimate bound with PETM-C; -1 without PETM-C", nullptr,
     &CertificateValues::phi8_max},
    {MetricId::kDecayRate, "decay_rate", "1/s", "fitted decay rate", kHigher, MetricSource::kFit,
     MetricUndefined::kNever, false, false, false,
     "lambda of the fit a e^(-lambda t) + b to the error envelope (Ceres)", nullptr},
    {MetricId::kUltimateBound, "ultimate_bound", "output", "fitted ultimate bound", kLower,
     MetricSource::kFit, MetricUndefined::kNever, false, false, false,
     "b of the fit a e^(-lambda t) + b to the error envelope (Ceres)", nullptr},
    {MetricId::kScopeExitTime, "scope_exit_time", "s", "scope exit time", kLower,
     MetricSource::kScope, MetricUndefined::kNever, false, false, false,
     "when a pruned tuning run left its scope (out-of-scope evaluations only)", nullptr, nullptr,
     &ExitTime},
    {MetricId::kScopeExitMessages, "scope_exit_messages", "count", "messages at the scope exit",
     kLower, MetricSource::kScope, MetricUndefined::kNever, false, false, false,
     "messages sent up to the scope exit", nullptr, nullptr, &ExitMessages},
    {MetricId::kScopeExitError, "scope_exit_error", "output", "error at the scope exit", kLower,
     MetricSource::kScope, MetricUndefined::kNever, false, false, false,
     "max_i |e_i| at the scope exit", nullptr, nullptr, &ExitError},
    {MetricId::kScopeExitConvergence, "scope_exit_convergence", "s",
     "convergence so far at the scope exit", kLower, MetricSource::kScope,
     MetricUndefined::kNotConverged, false, false, false,
     "the convergence time the run would have if the error stayed below the tolerance", nullptr,
     nullptr, &ExitConvergence},
}};

#undef PETUNE_RESULT_FIELD

bool AllDigits(std::string_view s) {
  if (s.empty() || s.size() > 6) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  return true;
}

std::string Substitute(std::string_view pattern, std::string_view what, std::string_view by) {
  std::string out(pattern);
  if (const auto at = out.find(what); at != std::string::npos) out.replace(at, what.size(), by);
  return out;
}

}  // namespace

std::span<const MetricDefinition> MetricTable() { return kMetrics; }

const MetricDefinition& MetricRow(MetricId id) { return kMetrics[static_cast<std::size_t>(id)]; }

std::string MetricKey(MetricId id) { return std::string(MetricRow(id).name); }

std::vector<MetricName> ExpandMetricNames(int followers, bool with_followers) {
  std::vector<MetricName> out;
  for (const MetricDefinition& d : MetricTable()) {
    if (!d.per_channel) {
      out.push_back({&d, Channel::kA, 0, std::string(d.name)});
      continue;
    }
    for (const ChannelInfo& info : Channels()) {
      const std::string name = Substitute(d.name, "{c}", info.key);
      out.push_back({&d, info.channel, 0, name});
      if (d.per_follower && with_followers)
        for (int i = 1; i <= followers; ++i)
          out.push_back({&d, info.channel, i, name + "." + std::to_string(i)});
    }
  }
  return out;
}

MetricName ParseMetricName(std::string_view name, int followers) {
  for (const MetricDefinition& d : MetricTable()) {
    if (!d.per_channel) {
      if (name == d.name) return {&d, Channel::kA, 0, std::string(name)};
      continue;
    }
    const std::size_t brace = d.name.find("{c}");
    const std::string_view prefix = d.name.substr(0, brace);
    const std::string_view suffix = d.name.substr(brace + 3);
    for (const ChannelInfo& info : Channels()) {
      const std::string base = std::string(prefix) + std::string(info.key) + std::string(suffix);
      if (name == base) return {&d, info.channel, 0, std::string(name)};
      if (!d.per_follower || name.size() <= base.size() + 1 ||
          name.substr(0, base.size()) != base || name[base.size()] != '.')
        continue;
      const std::string_view digits = name.substr(base.size() + 1);
      if (!AllDigits(digits)) return {};
      const int i = std::stoi(std::string(digits));
      if (i < 1 || (followers >= 0 && i > followers)) return {};
      return {&d, info.channel, i, std::string(name)};
    }
  }
  return {};
}

std::string MetricLabel(const MetricName& name) {
  if (name.definition == nullptr) return name.name;
  std::string label = Substitute(name.definition->label, "{C}", Info(name.channel).name);
  if (name.follower > 0) label += ", follower " + std::to_string(name.follower);
  return label;
}

}  // namespace petune
