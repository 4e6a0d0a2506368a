// Named metrics of one simulation (docs/design.md §3; the names, units and
// rules are the rows of petune/core/metric_table.hpp) and their robust
// aggregation over a scenario set. A metric is what it measures, or NaN when
// it is undefined (not converged, no trigger, a failed run); a failed run
// (diverged, a design the theory rejects) yields a status with the reason,
// never an exception. What a search uses for an undefined metric is a
// penalty, ObjectiveValue below.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "petune/core/metric_table.hpp"
#include "petune/core/model.hpp"
#include "petune/core/simulator.hpp"

namespace petune::objectives {

// name -> value; std::map so that iteration (journal, CSV) is deterministic.
using MetricValues = std::map<std::string, double>;

enum class EvaluationStatus {
  kOk,            // simulated to the horizon and converged
  kNotConverged,  // completed, but max_i ‖e_i‖ did not stay below the tolerance
  kOutOfScope,    // left the run's scope (RunOptions: too many messages, or not converged
                  // by the deadline); pruned when the simulation stopped there
  kDiverged,      // non-finite or exploding state
  kUncertified,   // the design fails the theory's checks (required certificate)
  kInvalid,       // the design could not be built (e.g. unassignable poles)
};
const char* EvaluationStatusName(EvaluationStatus status);  // "ok", "not_converged", ...
// Worst first: the aggregated status of a scenario set is the worst one.
int Severity(EvaluationStatus status);

struct MetricsOptions {
  // The penalty a search uses for convergence_time when the run did not
  // converge (the metric itself is undefined): 2 x horizon when NaN
  // (default), so that it is worse than any converged run.
  double not_converged_penalty = std::numeric_limits<double>::quiet_NaN();
  // The penalty a search uses for every undefined metric of a diverged /
  // uncertified / invalid run: far worse than any completed run (its
  // negative where higher is better).
  double failure_value = 1e9;
  // Compute the theory margins (margin_T, margin_Ts, certified, phi8_max).
  bool theory_margins = true;

  bool IsValid(std::string* error) const;
};

// The stable metric names a spec may use (per-follower counts "events_a.1"
// ... come on top), from the metric table.
const std::vector<std::string>& MetricNames();
bool IsMetricName(const std::string& name, int followers);

// Metrics of one completed, stopped or diverged simulation of `problem`. A run
// that left its scope (SimulationResult::scope_exit) is kOutOfScope with the
// metric "scope_exit_time" (s) besides the others (those of a stopped run
// count up to the stop).
struct Evaluation {
  EvaluationStatus status = EvaluationStatus::kInvalid;
  std::string reason;  // why it is not "ok" ("" when ok)
  MetricValues metrics;

  // Typed reads of the network-level metrics, by their rows of the metric
  // table (core/metric_table.hpp), so that code does not spell their names:
  // NaN when undefined or not computed.
  double messages() const { return Value(MetricId::kMessages); }
  double convergence_time() const { return Value(MetricId::kConvergenceTime); }
  double iae() const { return Value(MetricId::kIae); }
  double ise() const { return Value(MetricId::kIse); }
  double final_error() const { return Value(MetricId::kFinalError); }
  double max_error() const { return Value(MetricId::kMaxError); }
  double control_effort() const { return Value(MetricId::kControlEffort); }
  bool certified() const { return Value(MetricId::kCertified) == 1.0; }
  // A row that is not per channel.
  double Value(MetricId id) const { return Value(MetricKey(id)); }
  // Any metric by its table name (NaN when absent).
  double Value(const std::string& name) const {
    const auto it = metrics.find(name);
    return it == metrics.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
  }
};
// A cancelled run (SimulationStatus::kCancelled) throws petune::Cancelled:
// its partial metrics are no evaluation.
Evaluation EvaluateResult(const Problem& problem, const SimulationResult& result,
                          const MetricsOptions& options = {});
// A failed evaluation: every metric undefined (NaN), certified 0 and the
// margins −1, with the given status and reason.
Evaluation FailedEvaluation(const Problem& problem, EvaluationStatus status, std::string reason,
                            const MetricsOptions& options = {});

// The value a search uses for metric `name` of `evaluation`: the metric when
// it is defined; else, for a failed run (diverged, uncertified, invalid) the
// penalty options.failure_value (−failure_value where higher is better); for
// a run that did not converge the not_converged_penalty (convergence_time);
// without any trigger the horizon (min_inter_event_*: no two events in it).
double ObjectiveValue(const Evaluation& evaluation, const std::string& name, const Problem& problem,
                      const MetricsOptions& options);

// Theory margins of a design: margin_T = 1 − T/T_max, margin_Ts = min_i
// (1 − 𝒯^i/𝒯^i_max), certified (1 or 0), phi8_max (PETM-C on). A margin is
// −1 when its bound does not exist.
MetricValues TheoryMargins(const Problem& problem);

// A scenario's simulated plant as the model (A_plant, B_plant as A, B): what
// the theory certifies for that scenario. The paper's theory assumes the
// controller knows the plant, so this certifies the design as if it did.
Problem PlantAsModel(Problem scenario);
// The worse of two TheoryMargins: the smaller margins and certificate, the
// larger phi8_max.
MetricValues WorseMargins(const MetricValues& a, const MetricValues& b);

// ---------------------------------------------------------------------------
// Robust variants: perturbed initial conditions and leader states.

// kMax: the worst case (largest value; smallest where higher is better, by
// the metric table; "not converged" in any scenario is not converged).
// kMean: the mean (undefined when a scenario's value is).
// kQuantile: the q-quantile on the worst side (the q-quantile where lower is
// better, the (1 − q)-quantile where higher is better), linearly
// interpolated between order statistics (numpy's default); an undefined
// "not converged" value ranks as the worst, so the quantile is undefined
// when it falls among them. q = 1 is kMax.
enum class Aggregate { kMax, kMean, kQuantile };

struct ScenarioOptions {
  int count = 0;  // perturbed scenarios (0: nominal only)
  bool include_nominal = true;
  std::uint64_t seed = 1;  // scenario k is generated from (seed, k) alone
  double x0_spread = 0.0;  // x_i(0) += x0_spread · U(−1, 1) per component
  double v0_spread = 0.0;  // v(0) += v0_spread · U(−1, 1) per component
  // Uncertain plants: in each perturbed scenario follower i's simulated
  // plant (FollowerModel::A_plant, B_plant; the controller keeps the model's
  // A_i, B_i) has entries a·(1 + relative·U) + absolute·U', U and U' drawn
  // from U(−1, 1) per entry and scenario. A 1×1 spread applies to every
  // entry that is not zero in the model (its structure is known); a matrix
  // of the plant's shape gives each entry's spread (zeros included). Empty:
  // no perturbation.
  Eigen::MatrixXd A_relative_spread, A_absolute_spread, B_relative_spread, B_absolute_spread;
  // The leader's S scaled by 1 + S_frequency_spread·U: its frequencies scale
  // with it (followers learn S through PETM-A, eq:5-1-1).
  double S_frequency_spread = 0.0;
  // Every perturbed scenario also gets its own simulation.noise_seed,
  // loss_seed and delay_seed from (seed, k): noise, losses and delays differ
  // between scenarios (the nominal scenario keeps the problem's).
  Aggregate aggregate = Aggregate::kMax;
  double quantile = 0.9;  // kQuantile's q, in [0, 1]

  bool IsValid(std::string* error) const;
  // A perturbed scenario's plants differ from the model (A, B spreads).
  bool PerturbsPlants() const;
  // A perturbed scenario's system differs from the model's (plants or S):
  // the theory must certify each scenario, not only the model.
  bool PerturbsSystem() const { return PerturbsPlants() || S_frequency_spread > 0; }
};

// The q-quantile of `values`, type 7 of Hyndman and Fan (numpy's default):
// position q (n − 1) between the order statistics, linearly interpolated.
// +inf stands for an undefined worst value: a quantile that touches one is
// NaN, as is the quantile of no values.
double Quantile(std::vector<double> values, double q);

// The problems of the scenario set (nominal first when included). Throws
// InputError ("scenarios.A_relative_spread", ...) when a spread matrix does
// not have a follower's plant shape.
std::vector<Problem> MakeScenarios(const Problem& problem, const ScenarioOptions& options);
// The spread matrices' shapes against every follower's A and B (the check
// MakeScenarios makes first; InputError naming the spread and follower).
void CheckSpreadShapes(const Problem& problem, const ScenarioOptions& options);

// Per metric max or mean over the scenarios; the status and reason are the
// worst scenario's (with its index in the reason). Theory margins do not
// depend on the scenario and are taken from the first.
Evaluation AggregateEvaluations(const std::vector<Evaluation>& evaluations, Aggregate aggregate,
                                double quantile = 0.9);

}  // namespace petune::objectives
