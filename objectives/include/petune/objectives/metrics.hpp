// Named metrics of one simulation (docs/design.md §3) and their robust
// aggregation over a scenario set. Every metric has a stable name that specs,
// journals and exports use; a failed run (not converged, diverged, a design
// the theory rejects) yields defined, penalised values and a status with the
// reason, never an exception.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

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
  // Value of convergence_time when the run did not converge: 2 x horizon
  // when NaN (default), so that it is worse than any converged run.
  double not_converged_time = std::numeric_limits<double>::quiet_NaN();
  // Value of every metric of a diverged / uncertified / invalid run
  // (communication, errors, times): far worse than any completed run.
  double failure_value = 1e9;
  // Compute the theory margins (margin_T, margin_Ts, certified, phi8_max).
  bool theory_margins = true;

  bool IsValid(std::string* error) const;
};

// The stable metric names (per-follower counts "events_a.1" ... come on top).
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
};
// A cancelled run (SimulationStatus::kCancelled) throws petune::Cancelled:
// its partial metrics are no evaluation.
Evaluation EvaluateResult(const Problem& problem, const SimulationResult& result,
                          const MetricsOptions& options = {});
// Every metric set to the failure value, with the given status and reason.
Evaluation FailedEvaluation(const Problem& problem, EvaluationStatus status, std::string reason,
                            const MetricsOptions& options = {});

// Theory margins of a design: margin_T = 1 − T/T_max, margin_Ts = min_i
// (1 − 𝒯^i/𝒯^i_max), certified (1 or 0), phi8_max (PETM-C on). A margin is
// −1 when its bound does not exist.
MetricValues TheoryMargins(const Problem& problem);

// ---------------------------------------------------------------------------
// Robust variants: perturbed initial conditions and leader states.

// kMax: the worst case (largest value; smallest for min_inter_event_* and
// decay_rate). kMean: the mean.
enum class Aggregate { kMax, kMean };

struct ScenarioOptions {
  int count = 0;  // perturbed scenarios (0: nominal only)
  bool include_nominal = true;
  std::uint64_t seed = 1;  // scenario k is generated from (seed, k) alone
  double x0_spread = 0.0;  // x_i(0) += x0_spread · U(−1, 1) per component
  double v0_spread = 0.0;  // v(0) += v0_spread · U(−1, 1) per component
  Aggregate aggregate = Aggregate::kMax;

  bool IsValid(std::string* error) const;
};

// The problems of the scenario set (nominal first when included).
std::vector<Problem> MakeScenarios(const Problem& problem, const ScenarioOptions& options);

// Per metric max or mean over the scenarios; the status and reason are the
// worst scenario's (with its index in the reason). Theory margins do not
// depend on the scenario and are taken from the first.
Evaluation AggregateEvaluations(const std::vector<Evaluation>& evaluations, Aggregate aggregate);

}  // namespace petune::objectives
