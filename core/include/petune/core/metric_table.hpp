// The named metrics of petune, one table (docs/design.md §3,
// docs/extending.md "Adding a metric"): simulate's JSON, the tuner's
// objectives and constraints, the journal, report.md, the CSV headers, the
// units sidecars and the figures' axis labels all read their names, units,
// directions and rules here. A metric's value is what it measures or NaN
// when it is undefined (written as null in JSON, "nan" in CSV); what a
// search uses instead of an undefined value is a penalty of the tuning layer
// (objectives::ObjectiveValue), never a second meaning of the metric.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "petune/core/channels.hpp"
#include "petune/core/model.hpp"

namespace petune {

struct SimulationResult;
struct ScopeExit;

// Every row of the table, in its order (MetricTable()[k].id == MetricId(k)):
// code that writes or reads one particular metric names it by id, never by
// a string of its own.
enum class MetricId {
  kEvents,
  kEventsTotal,
  kMessages,
  kLost,
  kConvergenceTime,
  kIae,
  kIse,
  kFinalError,
  kMaxError,
  kControlEffort,
  kMinInterEvent,
  kMarginT,
  kMarginTs,
  kCertified,
  kPhi8Max,
  kDecayRate,
  kUltimateBound,
  kScopeExitTime,
  kScopeExitMessages,
  kScopeExitError,
  kScopeExitConvergence,
};

enum class MetricBetter { kLower, kHigher };

// A design's certificate as numbers (objectives::TheoryMargins fills it);
// the defaults are what a design gets when a bound does not exist or cannot
// be computed: not certified, margins and phi8_max −1.
struct CertificateValues {
  double margin_T = -1.0;
  double margin_Ts = -1.0;
  double certified = 0.0;
  double phi8_max = -1.0;
};

// What a scope's limit on this metric does to a simulation (an objective of
// petune pareto with a reference point): the run leaves its scope as soon as
// it is over the message limit, or not converged by the deadline.
enum class MetricScopeLimit { kNone, kMessageLimit, kConvergenceDeadline };

// Where a metric's value comes from.
enum class MetricSource {
  kSimulation,  // one run: MetricDefinition::compute
  kTheory,      // the design's certificate (objectives::TheoryMargins): same in every scenario
  kFit,         // a fit to the recorded error envelope (tuning, with Ceres): needs trajectories
  kScope,       // where a pruned tuning run left its scope (only on out-of-scope evaluations)
};

// What an undefined (NaN) value means.
enum class MetricUndefined {
  kNever,         // always defined for a run that did not fail
  kNotConverged,  // the run did not converge by the horizon: the worst case
  kNoTrigger,     // no trigger of the channel (or the channel is off): at least the horizon
  kNoBound,       // the bound does not exist for this design (theory margins: −1 instead)
};

struct MetricDefinition {
  MetricId id;
  std::string_view name;   // stable: specs, journals, CSV headers; "{c}" = channel key
  std::string_view unit;   // objectives::UnitOf, docs/library.md "Units"
  std::string_view label;  // axis label and report text ("{C}" = channel name)
  MetricBetter better;
  MetricSource source;
  MetricUndefined undefined;
  bool per_channel;              // one metric per channel of petune/core/channels.hpp
  bool per_follower;             // also NAME.<i>, i = 1..N (per-follower counts)
  bool certificate;              // a certificate entry (summary's "certificate_margins")
  std::string_view description;  // how it is computed (docs, --help)
  // kSimulation: the value of one run (NaN when undefined); nullptr otherwise.
  double (*compute)(const Problem& problem, const SimulationResult& result, Channel channel,
                    int follower);
  // kTheory: its entry of the certificate; nullptr otherwise.
  double CertificateValues::*certificate_value = nullptr;
  // kScope: its value where the run left its scope (NaN when undefined);
  // nullptr otherwise.
  double (*at_scope_exit)(const ScopeExit& exit) = nullptr;
  MetricScopeLimit scope_limit = MetricScopeLimit::kNone;
};

// Every metric, in the order summaries and reports list them.
std::span<const MetricDefinition> MetricTable();
const MetricDefinition& MetricRow(MetricId id);
// The name of a row that is not per channel ("margin_T").
std::string MetricKey(MetricId id);

// A concrete metric name: a row, and its channel / follower when the row is
// per channel / per follower.
struct MetricName {
  const MetricDefinition* definition = nullptr;
  Channel channel = Channel::kA;
  int follower = 0;  // 1-based, 0 for the row itself
  std::string name;
};

// Every concrete name of the table for a problem of `followers` followers
// (per-follower names only when with_followers), in table order.
std::vector<MetricName> ExpandMetricNames(int followers, bool with_followers);
// The row and channel of a concrete name ("min_inter_event_b", "events_a.3");
// nullptr definition when the name is not a metric (or i is out of 1..followers;
// followers < 0 accepts any i).
MetricName ParseMetricName(std::string_view name, int followers = -1);
// The label with the channel substituted.
std::string MetricLabel(const MetricName& name);

}  // namespace petune
