#include "petune/objectives/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <random>

#include "petune/core/errors.hpp"
#include "petune/core/metric_table.hpp"
#include "petune/theory/theory.hpp"

namespace petune::objectives {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double NotConvergedPenalty(const Problem& problem, const MetricsOptions& options) {
  return std::isnan(options.not_converged_penalty) ? 2.0 * problem.simulation.horizon
                                                   : options.not_converged_penalty;
}

// U(−1, 1) from a 64-bit engine without std::uniform_real_distribution, whose
// output is implementation-defined: scenarios must not change with the libc++.
double Symmetric(std::mt19937_64& engine) {
  return 2.0 * (static_cast<double>(engine() >> 11) * 0x1.0p-53) - 1.0;
}

}  // namespace

const char* EvaluationStatusName(EvaluationStatus status) {
  switch (status) {
    case EvaluationStatus::kOk:
      return "ok";
    case EvaluationStatus::kNotConverged:
      return "not_converged";
    case EvaluationStatus::kOutOfScope:
      return "out_of_scope";
    case EvaluationStatus::kDiverged:
      return "diverged";
    case EvaluationStatus::kUncertified:
      return "uncertified";
    case EvaluationStatus::kInvalid:
      return "invalid";
  }
  return "invalid";
}

int Severity(EvaluationStatus status) { return static_cast<int>(status); }

bool MetricsOptions::IsValid(std::string* error) const {
  if (!(std::isnan(not_converged_penalty) ||
        (std::isfinite(not_converged_penalty) && not_converged_penalty > 0.0))) {
    *error = "not_converged_penalty must be NaN (2 x horizon) or a positive number";
    return false;
  }
  if (!(std::isfinite(failure_value) && failure_value > 0.0)) {
    *error = "failure_value must be a positive finite number";
    return false;
  }
  return true;
}

const std::vector<std::string>& MetricNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const MetricName& n : ExpandMetricNames(0, false))
      if (n.definition->source != MetricSource::kScope) out.push_back(n.name);
    return out;
  }();
  return names;
}

bool IsMetricName(const std::string& name, int followers) {
  const MetricName n = ParseMetricName(name, followers);
  return n.definition != nullptr && n.definition->source != MetricSource::kScope;
}

double ObjectiveValue(const Evaluation& evaluation, const std::string& name,
                      const Problem& problem, const MetricsOptions& options) {
  const auto it = evaluation.metrics.find(name);
  const double value = it == evaluation.metrics.end() ? kNaN : it->second;
  if (!std::isnan(value)) return value;
  const MetricDefinition* d = ParseMetricName(name).definition;
  const bool higher_is_better = d != nullptr && d->better == MetricBetter::kHigher;
  const double worst = higher_is_better ? -options.failure_value : options.failure_value;
  if (Severity(evaluation.status) >= Severity(EvaluationStatus::kDiverged) || d == nullptr)
    return worst;
  switch (d->undefined) {
    case MetricUndefined::kNotConverged:
      return NotConvergedPenalty(problem, options);
    case MetricUndefined::kNoTrigger:
      return problem.simulation.horizon;  // no two events within the horizon
    case MetricUndefined::kNever:
    case MetricUndefined::kNoBound:
      break;
  }
  return worst;
}

MetricValues TheoryMargins(const Problem& problem) {
  MetricValues m;
  m["margin_T"] = -1.0;
  m["margin_Ts"] = -1.0;
  m["certified"] = 0.0;
  m["phi8_max"] = -1.0;
  try {
    const theory::CertificationReport report = theory::Certify(problem);
    m["certified"] = report.certified ? 1.0 : 0.0;
    const theory::BoundsReport& b = report.bounds;
    if (std::isfinite(b.T_max) && b.T_max > 0) m["margin_T"] = 1.0 - b.T / b.T_max;
    double ts = std::numeric_limits<double>::infinity();
    for (const theory::FollowerBounds& f : b.followers) {
      const double bound = problem.design.petm_c ? f.Ts_max_petm_c : f.Ts_max;
      ts = std::min(ts, std::isfinite(bound) && bound > 0 ? 1.0 - f.Ts / bound : -1.0);
    }
    if (std::isfinite(ts)) m["margin_Ts"] = ts;
    if (problem.design.petm_c && std::isfinite(b.phi8_max)) m["phi8_max"] = b.phi8_max;
  } catch (const std::exception&) {
    // A bound that cannot be computed leaves the pessimistic defaults.
  }
  return m;
}

Evaluation FailedEvaluation(const Problem& problem, EvaluationStatus status, std::string reason,
                            const MetricsOptions&) {
  // A failed run measured nothing: every metric is undefined (the search's
  // penalty is ObjectiveValue's), the certificate entries say "no".
  Evaluation e;
  e.status = status;
  e.reason = std::move(reason);
  for (const MetricName& n : ExpandMetricNames(problem.system.N(), true))
    if (n.definition->source != MetricSource::kScope) e.metrics[n.name] = kNaN;
  e.metrics["certified"] = 0.0;
  e.metrics["margin_T"] = e.metrics["margin_Ts"] = e.metrics["phi8_max"] = -1.0;
  return e;
}

Evaluation EvaluateResult(const Problem& problem, const SimulationResult& result,
                          const MetricsOptions& options) {
  // A partial run is no evaluation (RunOptions::cancel).
  if (result.status == SimulationStatus::kCancelled) throw Cancelled(result.message);
  // A run stopped by the wall-clock deadline (a tuning run's
  // evaluation_time_limit) is a failed evaluation.
  if (result.status == SimulationStatus::kTimeLimit)
    return FailedEvaluation(problem, EvaluationStatus::kInvalid,
                            "evaluation time limit: " + result.message, options);
  if (result.status == SimulationStatus::kDiverged || result.status == SimulationStatus::kNotRun) {
    return FailedEvaluation(problem, EvaluationStatus::kDiverged,
                            result.message.empty() ? "diverged" : result.message, options);
  }
  Evaluation e;
  MetricValues& m = e.metrics;
  bool finite = true;  // a metric that is always defined is finite, or the run diverged
  for (const MetricName& n : ExpandMetricNames(problem.system.N(), true)) {
    const MetricDefinition& d = *n.definition;
    if (d.source != MetricSource::kSimulation) continue;
    const double v = d.compute(problem, result, n.channel, n.follower);
    m[n.name] = std::isfinite(v) ? v : kNaN;
    finite = finite && (std::isfinite(v) || d.undefined != MetricUndefined::kNever);
  }
  if (options.theory_margins) {
    for (const auto& [k, v] : TheoryMargins(problem)) m[k] = v;
  }
  if (!finite) {
    return FailedEvaluation(problem, EvaluationStatus::kDiverged, "non-finite metric", options);
  }
  if (result.scope_exit.out()) {
    e.status = EvaluationStatus::kOutOfScope;
    const ScopeExit& x = result.scope_exit;
    m["scope_exit_time"] = x.time;
    m["scope_exit_messages"] = x.messages;
    m["scope_exit_error"] = x.max_error;
    if (std::isfinite(x.convergence_so_far)) m["scope_exit_convergence"] = x.convergence_so_far;
    e.reason = result.scope_exit.reason == ScopeExitReason::kMessages
                   ? "out of scope: over the message limit at t = "
                   : "out of scope: not converged by the deadline (max_i |e_i| >= tol at t = ";
    e.reason += std::to_string(result.scope_exit.time) +
                (result.scope_exit.reason == ScopeExitReason::kMessages ? " s" : " s)");
    if (result.status == SimulationStatus::kStopped) e.reason += "; pruned there";
  } else if (!result.converged()) {
    e.status = EvaluationStatus::kNotConverged;
    e.reason = "max_i |e_i| not below " + std::to_string(problem.simulation.convergence_tol) +
               " at the horizon";
  } else {
    e.status = EvaluationStatus::kOk;
  }
  return e;
}

bool ScenarioOptions::IsValid(std::string* error) const {
  if (count < 0 || count > 100000) {
    *error = "count must lie in [0, 100000]";
    return false;
  }
  if (!(std::isfinite(x0_spread) && x0_spread >= 0) ||
      !(std::isfinite(v0_spread) && v0_spread >= 0)) {
    *error = "spreads must be finite and >= 0";
    return false;
  }
  if (count == 0 && !include_nominal) {
    *error = "no scenario: count is 0 and the nominal scenario is excluded";
    return false;
  }
  return true;
}

std::vector<Problem> MakeScenarios(const Problem& problem, const ScenarioOptions& options) {
  std::vector<Problem> out;
  if (options.include_nominal) out.push_back(problem);
  for (int k = 0; k < options.count; ++k) {
    // One engine per scenario, seeded from (seed, k): scenario k does not
    // depend on how many scenarios there are.
    std::seed_seq seq{static_cast<std::uint32_t>(options.seed),
                      static_cast<std::uint32_t>(options.seed >> 32),
                      static_cast<std::uint32_t>(k)};
    std::mt19937_64 engine(seq);
    Problem p = problem;
    for (Eigen::Index j = 0; j < p.system.leader.v0.size(); ++j)
      p.system.leader.v0[j] += options.v0_spread * Symmetric(engine);
    for (FollowerModel& f : p.system.followers)
      for (Eigen::Index j = 0; j < f.x0.size(); ++j)
        f.x0[j] += options.x0_spread * Symmetric(engine);
    out.push_back(std::move(p));
  }
  return out;
}

Evaluation AggregateEvaluations(const std::vector<Evaluation>& evaluations, Aggregate aggregate) {
  if (evaluations.empty()) return {};
  if (evaluations.size() == 1) return evaluations.front();
  Evaluation out;
  out.status = EvaluationStatus::kOk;
  for (std::size_t k = 0; k < evaluations.size(); ++k) {
    const Evaluation& e = evaluations[k];
    if (Severity(e.status) > Severity(out.status)) {
      out.status = e.status;
      out.reason = "scenario " + std::to_string(k) + ": " + e.reason;
    }
  }
  for (const auto& [name, first] : evaluations.front().metrics) {
    const MetricDefinition* d = ParseMetricName(name).definition;
    // The certificate does not depend on the scenario.
    if (d == nullptr || d->source == MetricSource::kTheory) {
      out.metrics[name] = first;
      continue;
    }
    // "max" is the worst case: the largest value, or the smallest where
    // higher is better. An undefined value is the worst case when it means
    // "not converged" and no information when it means "no trigger".
    const bool higher_is_better = d->better == MetricBetter::kHigher;
    const bool undefined_is_worst = d->undefined != MetricUndefined::kNoTrigger;
    double acc = aggregate == Aggregate::kMax
                     ? (higher_is_better ? 1.0 : -1.0) * std::numeric_limits<double>::infinity()
                     : 0.0;
    bool any_defined = false, any_undefined = false;
    for (const Evaluation& e : evaluations) {
      const auto it = e.metrics.find(name);
      const double v = it == e.metrics.end() ? first : it->second;
      if (std::isnan(v)) {
        any_undefined = true;
        continue;
      }
      any_defined = true;
      if (aggregate == Aggregate::kMean) {
        acc += v;
      } else {
        acc = higher_is_better ? std::min(acc, v) : std::max(acc, v);
      }
    }
    double value = aggregate == Aggregate::kMax ? acc : acc / evaluations.size();
    // The mean of a set with an undefined member is undefined.
    if (!any_defined || (any_undefined && (undefined_is_worst || aggregate == Aggregate::kMean)))
      value = kNaN;
    out.metrics[name] = value;
  }
  return out;
}

}  // namespace petune::objectives
