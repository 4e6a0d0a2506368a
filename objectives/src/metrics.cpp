#include "petune/objectives/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <random>

#include "petune/core/errors.hpp"
#include "petune/core/metric_table.hpp"
#include "petune/objectives/internal/format.hpp"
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

double ObjectiveValue(const Evaluation& evaluation, const std::string& name, const Problem& problem,
                      const MetricsOptions& options) {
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

namespace {

// The certificate's rows of the metric table, written from `values`.
void WriteCertificate(const CertificateValues& values, MetricValues& m) {
  for (const MetricDefinition& d : MetricTable())
    if (d.source == MetricSource::kTheory) m[std::string(d.name)] = values.*d.certificate_value;
}

}  // namespace

MetricValues TheoryMargins(const Problem& problem) {
  CertificateValues c;  // a bound that cannot be computed leaves the pessimistic defaults
  try {
    const theory::CertificationReport report = theory::Certify(problem);
    c.certified = report.certified ? 1.0 : 0.0;
    const theory::BoundsReport& b = report.bounds;
    if (std::isfinite(b.T_max) && b.T_max > 0) c.margin_T = 1.0 - b.T / b.T_max;
    double ts = std::numeric_limits<double>::infinity();
    for (const theory::FollowerBounds& f : b.followers) {
      const double bound = problem.design.petm_c ? f.Ts_max_petm_c : f.Ts_max;
      ts = std::min(ts, std::isfinite(bound) && bound > 0 ? 1.0 - f.Ts / bound : -1.0);
    }
    if (std::isfinite(ts)) c.margin_Ts = ts;
    if (problem.design.petm_c && std::isfinite(b.phi8_max)) c.phi8_max = b.phi8_max;
  } catch (const std::exception&) {
  }
  MetricValues m;
  WriteCertificate(c, m);
  return m;
}

Problem PlantAsModel(Problem scenario) {
  for (FollowerModel& f : scenario.system.followers) {
    if (f.A_plant.size() > 0) f.A = std::move(f.A_plant);
    if (f.B_plant.size() > 0) f.B = std::move(f.B_plant);
    f.A_plant.resize(0, 0);
    f.B_plant.resize(0, 0);
  }
  return scenario;
}

MetricValues WorseMargins(const MetricValues& a, const MetricValues& b) {
  MetricValues out = a;
  for (const auto& [name, v] : b) {
    auto it = out.find(name);
    if (it == out.end()) {
      out[name] = v;
    } else {
      // The worse by the row's direction (smaller where higher is better).
      const MetricDefinition* d = ParseMetricName(name).definition;
      const bool lower_is_better = d != nullptr && d->better == MetricBetter::kLower;
      it->second = lower_is_better ? std::max(it->second, v) : std::min(it->second, v);
    }
  }
  return out;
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
  WriteCertificate(CertificateValues{}, e.metrics);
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
    // The scope rows, but those that may be undefined only when defined.
    for (const MetricDefinition& d : MetricTable()) {
      if (d.source != MetricSource::kScope) continue;
      const double v = d.at_scope_exit(result.scope_exit);
      if (d.undefined == MetricUndefined::kNever || std::isfinite(v)) m[std::string(d.name)] = v;
    }
    e.reason = result.scope_exit.reason == ScopeExitReason::kMessages
                   ? "out of scope: over the message limit at t = "
                   : "out of scope: not converged by the deadline (max_i |e_i| >= tol at t = ";
    e.reason += internal::Fmt(result.scope_exit.time, "%g") +
                (result.scope_exit.reason == ScopeExitReason::kMessages ? " s" : " s)");
    if (result.status == SimulationStatus::kStopped) e.reason += "; pruned there";
  } else if (!result.converged()) {
    e.status = EvaluationStatus::kNotConverged;
    // "%g": "0.02", not std::to_string's "0.020000" (issue 27, item 6).
    e.reason = "max_i |e_i| not below " + internal::Fmt(problem.simulation.convergence_tol, "%g") +
               " at the " + internal::Fmt(problem.simulation.horizon, "%g") + " s horizon";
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
  const auto bad_spread = [](const Eigen::MatrixXd& m) {
    return !(m.array().isFinite().all() && (m.array() >= 0).all());
  };
  if (bad_spread(A_relative_spread) || bad_spread(A_absolute_spread) ||
      bad_spread(B_relative_spread) || bad_spread(B_absolute_spread) ||
      !(std::isfinite(S_frequency_spread) && S_frequency_spread >= 0)) {
    *error = "plant spreads must be finite and >= 0";
    return false;
  }
  if (!(quantile >= 0 && quantile <= 1)) {
    *error = "quantile must lie in [0, 1]";
    return false;
  }
  if (count == 0 && !include_nominal) {
    *error = "no scenario: count is 0 and the nominal scenario is excluded";
    return false;
  }
  return true;
}

bool ScenarioOptions::PerturbsPlants() const {
  return A_relative_spread.size() + A_absolute_spread.size() + B_relative_spread.size() +
             B_absolute_spread.size() >
         0;
}

namespace {

// One entry's spread: a 1×1 spread applies to the model's nonzero entries.
double SpreadAt(const Eigen::MatrixXd& spread, const Eigen::MatrixXd& model, Eigen::Index r,
                Eigen::Index c) {
  if (spread.size() == 0) return 0.0;
  if (spread.rows() == 1 && spread.cols() == 1 && (model.rows() != 1 || model.cols() != 1))
    return model(r, c) != 0.0 ? spread(0, 0) : 0.0;
  return spread(r, c);
}

void CheckSpreadShape(const Eigen::MatrixXd& spread, const Eigen::MatrixXd& model,
                      const std::string& name, std::size_t follower) {
  if (spread.size() == 0 || (spread.rows() == 1 && spread.cols() == 1)) return;
  if (spread.rows() != model.rows() || spread.cols() != model.cols())
    throw InputError("scenarios." + name, "expected a number or a " + std::to_string(model.rows()) +
                                              "x" + std::to_string(model.cols()) +
                                              " matrix (follower " + std::to_string(follower + 1) +
                                              "), got " + std::to_string(spread.rows()) + "x" +
                                              std::to_string(spread.cols()));
}

// The model's matrix with every entry perturbed; two draws per entry, always
// (so that one matrix's draws do not depend on another's spreads).
Eigen::MatrixXd Perturbed(const Eigen::MatrixXd& model, const Eigen::MatrixXd& relative,
                          const Eigen::MatrixXd& absolute, std::mt19937_64& engine) {
  Eigen::MatrixXd out = model;
  for (Eigen::Index c = 0; c < model.cols(); ++c) {
    for (Eigen::Index r = 0; r < model.rows(); ++r) {
      const double u = Symmetric(engine), w = Symmetric(engine);
      out(r, c) = model(r, c) * (1.0 + SpreadAt(relative, model, r, c) * u) +
                  SpreadAt(absolute, model, r, c) * w;
    }
  }
  return out;
}

}  // namespace

void CheckSpreadShapes(const Problem& problem, const ScenarioOptions& options) {
  for (std::size_t i = 0; i < problem.system.followers.size(); ++i) {
    const FollowerModel& f = problem.system.followers[i];
    CheckSpreadShape(options.A_relative_spread, f.A, "A_relative_spread", i);
    CheckSpreadShape(options.A_absolute_spread, f.A, "A_absolute_spread", i);
    CheckSpreadShape(options.B_relative_spread, f.B, "B_relative_spread", i);
    CheckSpreadShape(options.B_absolute_spread, f.B, "B_absolute_spread", i);
  }
}

std::vector<Problem> MakeScenarios(const Problem& problem, const ScenarioOptions& options) {
  CheckSpreadShapes(problem, options);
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
    // Drawn after x0 and v0, so that those stay what they were without.
    if (options.PerturbsPlants()) {
      for (FollowerModel& f : p.system.followers) {
        f.A_plant = Perturbed(f.A, options.A_relative_spread, options.A_absolute_spread, engine);
        f.B_plant = Perturbed(f.B, options.B_relative_spread, options.B_absolute_spread, engine);
      }
    }
    if (options.S_frequency_spread > 0)
      p.system.leader.S *= 1.0 + options.S_frequency_spread * Symmetric(engine);
    // Each perturbed scenario draws its own noise, losses and delays (nothing
    // changes when they are off): 53-bit seeds, exact in the table's doubles.
    p.simulation.noise_seed = static_cast<double>(engine() >> 11);
    p.simulation.loss_seed = static_cast<double>(engine() >> 11);
    p.simulation.delay_seed = static_cast<double>(engine() >> 11);  // last: the others stay
    out.push_back(std::move(p));
  }
  return out;
}

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const double position = q * static_cast<double>(values.size() - 1);
  const std::size_t below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  const double fraction = position - static_cast<double>(below);
  const double lo = values[below], hi = values[above];
  if (std::isinf(lo) || (fraction > 0 && std::isinf(hi))) return kNaN;
  return fraction > 0 ? lo + fraction * (hi - lo) : lo;
}

Evaluation AggregateEvaluations(const std::vector<Evaluation>& evaluations, Aggregate aggregate,
                                double quantile) {
  if (evaluations.empty()) return {};
  if (evaluations.size() == 1) return evaluations.front();
  Evaluation out;
  out.status = EvaluationStatus::kOk;
  if (aggregate == Aggregate::kQuantile) {
    // The status at the quantile's upper order statistic, ranked by
    // severity: a share 1 − q of failing scenarios is tolerated, as it is
    // in the metrics.
    std::vector<std::size_t> order(evaluations.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return Severity(evaluations[a].status) < Severity(evaluations[b].status);
    });
    const std::size_t at =
        static_cast<std::size_t>(std::ceil(quantile * static_cast<double>(evaluations.size() - 1)));
    const std::size_t k = order[std::min(at, order.size() - 1)];
    if (evaluations[k].status != EvaluationStatus::kOk) {
      out.status = evaluations[k].status;
      out.reason = "scenario " + std::to_string(k) + ": " + evaluations[k].reason;
    }
  } else {
    for (std::size_t k = 0; k < evaluations.size(); ++k) {
      const Evaluation& e = evaluations[k];
      if (Severity(e.status) > Severity(out.status)) {
        out.status = e.status;
        out.reason = "scenario " + std::to_string(k) + ": " + e.reason;
      }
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
    // kQuantile: the values oriented so that larger is worse.
    std::vector<double> worse_up;
    for (const Evaluation& e : evaluations) {
      const auto it = e.metrics.find(name);
      const double v = it == e.metrics.end() ? first : it->second;
      if (std::isnan(v)) {
        any_undefined = true;
        if (undefined_is_worst) worse_up.push_back(std::numeric_limits<double>::infinity());
        continue;
      }
      any_defined = true;
      worse_up.push_back(higher_is_better ? -v : v);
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
    if (aggregate == Aggregate::kQuantile) {
      value = any_defined ? Quantile(worse_up, quantile) : kNaN;
      if (higher_is_better) value = -value;
    }
    out.metrics[name] = value;
  }
  return out;
}

}  // namespace petune::objectives
