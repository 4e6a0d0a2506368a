#include "petune/tuning/simulation_problem.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <new>

#include "petune/core/errors.hpp"
#include "petune/core/metric_table.hpp"
#include "petune/core/simulator.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/objectives/decay_fit.hpp"
#include "petune/theory/theory.hpp"

namespace petune::tuning {
namespace {

using objectives::Evaluation;
using objectives::EvaluationStatus;

// Resampling grid of the ISE residuals: fixed, so that a change of the
// sampling periods (T_fraction) does not change the residual count.
constexpr std::size_t kResidualSamples = 400;

// r_k = √(h Σ_i ‖e_i(t_k)‖²) on a uniform grid: Σ r_k² ≈ ISE.
Vector IseResiduals(const SimulationResult& r, double horizon) {
  Vector out(kResidualSamples, 0.0);
  const Trajectories& tr = r.trajectories;
  if (!r.has_trajectories || tr.t.size() < 2) return out;
  const double h = horizon / kResidualSamples;
  std::size_t j = 0;
  for (std::size_t k = 0; k < kResidualSamples; ++k) {
    const double t = (k + 0.5) * h;
    while (j + 2 < tr.t.size() && tr.t[j + 1] < t) ++j;
    const double t0 = tr.t[j], t1 = tr.t[j + 1];
    const double w = t1 > t0 ? std::clamp((t - t0) / (t1 - t0), 0.0, 1.0) : 0.0;
    double sq = 0.0;
    for (const Eigen::VectorXd& en : tr.e_norm) {
      const double e = (1 - w) * en[j] + w * en[j + 1];
      sq += e * e;
    }
    out[k] = std::sqrt(h * sq);
  }
  return out;
}

}  // namespace

SimulationProblem::SimulationProblem(const Problem& base, const TuningSpec& spec,
                                     const objectives::MetricValues& baseline, SearchScope scope)
    : scope_(std::move(scope)), space_(base, spec.parameters), spec_(spec) {
  for (const Constraint& c : spec_.objective.constraints) {
    const objectives::DesignQuantityName q =
        objectives::ParseDesignQuantityName(c.metric, base.system.N());
    if (q.definition != nullptr) {
      // Not simulated: read off each decoded design (issue 27, item 5).
      const bool upper = c.op == ConstraintOp::kLessEqual;
      quantities_.push_back({limits_.size(), q, objectives::DesignQuantityKey(c.metric, q, upper)});
      limits_.push_back(c.baseline ? objectives::DesignQuantityValue(q, base, upper) : c.limit);
      continue;
    }
    if (c.baseline) {
      if (baseline.find(c.metric) == baseline.end())
        throw InputError("objective.constraints", "no baseline value of '" + c.metric + "'");
      // The baseline's value as the search sees it (an undefined
      // min_inter_event of a start without triggers is the horizon).
      Evaluation start;
      start.status = EvaluationStatus::kOk;
      start.metrics = baseline;
      limits_.push_back(objectives::ObjectiveValue(start, c.metric, base, spec.metrics));
    } else {
      limits_.push_back(c.limit);
    }
  }
  trajectories_ = spec_.NeedsTrajectories();
  // The first point of every search is the starting design itself. When the
  // space cannot express it exactly (complex closed-loop poles, gains that
  // are not LQR gains), decoding the initial point would give another
  // design: that point then evaluates the base problem's own design.
  initial_ = space_.Initial();
  try {
    start_exact_ =
        io::ProblemToJson(space_.Decode(initial_))["design"] == io::ProblemToJson(base)["design"];
  } catch (const std::exception&) {
    start_exact_ = false;
  }
  if (spec_.method.name == "ceres") {
    const std::size_t scenarios =
        static_cast<std::size_t>(spec_.scenarios.count) + (spec_.scenarios.include_nominal ? 1 : 0);
    residual_count_ = kResidualSamples * scenarios;
  }
}

std::pair<Vector, Vector> SimulationProblem::get_bounds() const {
  return {space_.lower(), space_.upper()};
}

double SimulationProblem::Metric(const Evaluation& e, const std::string& name) const {
  return objectives::ObjectiveValue(e, name, space_.base(), spec_.metrics);
}

Vector SimulationProblem::Fitness(const Evaluation& m) const {
  Vector f;
  if (spec_.objective.objectives.empty()) {
    double objective = 0.0;
    for (const auto& [name, w] : spec_.objective.weights) objective += w * Metric(m, name);
    f.push_back(objective);
  } else {
    for (const std::string& name : spec_.objective.objectives) f.push_back(Metric(m, name));
  }
  for (std::size_t k = 0; k < limits_.size(); ++k) {
    const Constraint& c = spec_.objective.constraints[k];
    const double scale = std::abs(limits_[k]) > 0 ? std::abs(limits_[k]) : 1.0;
    double value = Metric(m, c.metric);
    for (const QuantityConstraint& q : quantities_) {
      if (q.constraint != k) continue;
      // A design that was never decoded has no value: violated.
      const auto it = m.metrics.find(q.key);
      value = it != m.metrics.end() && !std::isnan(it->second) ? it->second
              : c.op == ConstraintOp::kLessEqual               ? spec_.metrics.failure_value
                                                               : -spec_.metrics.failure_value;
    }
    f.push_back((c.op == ConstraintOp::kLessEqual ? value - limits_[k] : limits_[k] - value) /
                scale);
  }
  return f;
}

objectives::Evaluation SimulationProblem::EvaluateProblem(const Problem& problem,
                                                          Vector* residuals) const {
  objectives::MetricsOptions options = spec_.metrics;
  options.theory_margins = false;  // once per design, below
  // A failed evaluation: the failure value in every metric and residual.
  const auto fail = [&](EvaluationStatus status, std::string why) {
    if (residuals != nullptr)
      residuals->assign(residual_count_, std::sqrt(options.failure_value /
                                                   std::max<std::size_t>(1, residual_count_)));
    return objectives::FailedEvaluation(problem, status, std::move(why), options);
  };
  // A theory computation that fails on this design (a Lyapunov or
  // pole-placement solve) fails this evaluation, not the run.
  objectives::MetricValues margins;
  std::vector<Problem> scenarios;
  try {
    margins = objectives::TheoryMargins(problem);
  } catch (const std::exception& e) {
    return fail(EvaluationStatus::kInvalid, std::string("theory: ") + e.what());
  }
  try {
    scenarios = objectives::MakeScenarios(problem, spec_.scenarios);
  } catch (const std::exception& e) {
    return fail(EvaluationStatus::kInvalid, e.what());
  }
  // Certified means certified for the model and for every perturbed plant
  // of the scenario set (each certified as if the controller knew it).
  const auto not_certified = [&](const Problem& p, const std::string& which) {
    std::string why = "not certified";
    try {
      why = theory::Certify(p).BriefReport();
    } catch (const std::exception& e) {
      why = std::string("not certified: ") + e.what();
    }
    return fail(EvaluationStatus::kUncertified, which + why);
  };
  if (spec_.require_certified && margins.at(MetricKey(MetricId::kCertified)) != 1.0)
    return not_certified(problem, "");
  const std::size_t first_perturbed = spec_.scenarios.include_nominal ? 1 : 0;
  for (std::size_t k = first_perturbed; spec_.scenarios.PerturbsSystem() && k < scenarios.size();
       ++k) {
    const Problem plant = objectives::PlantAsModel(scenarios[k]);
    objectives::MetricValues m;
    try {
      m = objectives::TheoryMargins(plant);
    } catch (const std::exception& e) {
      return fail(EvaluationStatus::kInvalid,
                  "theory, scenario " + std::to_string(k) + ": " + e.what());
    }
    if (spec_.require_certified && m.at(MetricKey(MetricId::kCertified)) != 1.0)
      return not_certified(plant, "scenario " + std::to_string(k) + " (perturbed plant): ");
    margins = objectives::WorseMargins(margins, m);
  }
  std::vector<Evaluation> evaluations;
  if (residuals != nullptr) residuals->clear();
  // A limit beyond what the clock can represent from now is no limit (1e10 s
  // would overflow its nanoseconds into a deadline in the past).
  const auto now = std::chrono::steady_clock::now();
  const double room =
      std::chrono::duration<double>(std::chrono::steady_clock::time_point::max() - now).count();
  const double limit = spec_.evaluation_time_limit;
  const auto deadline = limit > 0 && limit < 0.5 * room
                            ? now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                        std::chrono::duration<double>(limit))
                            : std::chrono::steady_clock::time_point::max();
  try {
    for (const Problem& scenario : scenarios) {
      const Simulator simulator(scenario);
      RunOptions run;
      run.record_trajectories = trajectories_;
      run.record_event_times = false;
      run.message_limit = scope_.message_limit;
      run.convergence_deadline = scope_.convergence_deadline;
      run.stop_out_of_scope = scope_.prune;
      run.cancel = cancel_;
      run.deadline = deadline;
      const SimulationResult result = simulator.Simulate(run);
      Evaluation e = objectives::EvaluateResult(scenario, result, options);
      MarkOutOfScope(e, scenario.simulation.horizon);
      if (trajectories_ && e.status != EvaluationStatus::kDiverged) {
        objectives::AddDecayMetrics(result, &e.metrics);
      }
      if (residuals != nullptr) {
        Vector r = IseResiduals(result, scenario.simulation.horizon);
        if (e.status == EvaluationStatus::kDiverged)
          std::fill(r.begin(), r.end(), std::sqrt(options.failure_value / kResidualSamples));
        residuals->insert(residuals->end(), r.begin(), r.end());
      }
      evaluations.push_back(std::move(e));
    }
  } catch (const std::bad_alloc&) {
    throw;  // the machine's limit, not this design's: the run must say so
  } catch (const Cancelled&) {
    throw;  // no evaluation: the EvaluationLog drops the batch and stops
  } catch (const std::exception& e) {
    return fail(EvaluationStatus::kInvalid, e.what());
  }
  Evaluation out = objectives::AggregateEvaluations(evaluations, spec_.scenarios.aggregate,
                                                    spec_.scenarios.quantile);
  for (const auto& [k, v] : margins) out.metrics[k] = v;
  return out;
}

void SimulationProblem::MarkOutOfScope(objectives::Evaluation& e, double horizon) const {
  // Objectives without a simulation-time limit are checked at the end.
  if (e.status != EvaluationStatus::kOk || scope_.objective_limits.empty()) return;
  for (std::size_t k = 0; k < scope_.objective_limits.size(); ++k) {
    const std::string& name = spec_.objective.objectives.at(k);
    if (Metric(e, name) > scope_.objective_limits[k]) {
      e.status = EvaluationStatus::kOutOfScope;
      char limit[32];
      std::snprintf(limit, sizeof limit, "%g", scope_.objective_limits[k]);
      e.reason = "out of scope: " + name + " above " + limit;
      e.metrics[MetricKey(MetricId::kScopeExitTime)] = horizon;
      return;
    }
  }
}

void SimulationProblem::PlaceOutOfScope(EvaluationDetail& d) const {
  const objectives::MetricValues& m = d.evaluation.metrics;
  if (d.evaluation.status != EvaluationStatus::kOutOfScope ||
      m.count(MetricKey(MetricId::kScopeExitMessages)) == 0)
    return;
  const Problem& base = space_.base();
  const double horizon = base.simulation.horizon, tol = base.simulation.convergence_tol;
  const double exit = std::max(m.at(MetricKey(MetricId::kScopeExitTime)), 1e-9);
  const double early = std::clamp(1.0 - exit / horizon, 0.0, 1.0);
  const double error = m.at(MetricKey(MetricId::kScopeExitError));
  const auto so_far = m.find(MetricKey(MetricId::kScopeExitConvergence));
  const std::size_t nobj = get_nobj();
  for (std::size_t k = 0; k < nobj && k < d.fitness.size(); ++k) {
    const std::string name =
        spec_.objective.objectives.empty() ? std::string() : spec_.objective.objectives[k];
    const double limit = k < scope_.objective_limits.size() ? scope_.objective_limits[k] : 0.0;
    double v = limit + std::max(std::abs(limit), 1.0) * early;
    // The objectives that stop the run: extrapolated from where it stopped.
    const MetricDefinition* row = ParseMetricName(name).definition;
    const MetricScopeLimit stops = row != nullptr ? row->scope_limit : MetricScopeLimit::kNone;
    if (stops == MetricScopeLimit::kMessageLimit) {
      v = m.at(MetricKey(MetricId::kScopeExitMessages)) * std::max(1.0, horizon / exit);
    } else if (stops == MetricScopeLimit::kConvergenceDeadline) {
      v = so_far != m.end() && error < tol
              ? so_far->second
              : exit * (1.0 + std::clamp(std::log10(std::max(error, tol) / tol), 0.0, 3.0));
    }
    d.fitness[k] = std::min(v, spec_.metrics.failure_value);
  }
  // The constraints' metrics are known only up to the stop; the status alone
  // makes the design infeasible.
  for (std::size_t k = nobj; k < d.fitness.size(); ++k) d.fitness[k] = 0.0;
}

void SimulationProblem::AddDesignQuantities(const Problem& problem,
                                            objectives::MetricValues* metrics) const {
  for (const QuantityConstraint& q : quantities_) {
    const bool upper = spec_.objective.constraints[q.constraint].op == ConstraintOp::kLessEqual;
    try {
      (*metrics)[q.key] = objectives::DesignQuantityValue(q.quantity, problem, upper);
    } catch (const std::exception&) {
      // An eigenvalue solve that fails leaves it undefined: violated.
    }
  }
}

Problem SimulationProblem::DesignAt(const Vector& x) const {
  return !start_exact_ && x == initial_ ? space_.base() : space_.Decode(x);
}

EvaluationDetail SimulationProblem::Evaluate(const Vector& x) const {
  EvaluationDetail d;
  Problem problem;
  try {
    problem = DesignAt(x);
  } catch (const std::exception& e) {
    d.evaluation = objectives::FailedEvaluation(space_.base(), EvaluationStatus::kInvalid, e.what(),
                                                spec_.metrics);
    d.fitness = Fitness(d.evaluation);
    if (residual_count_ > 0)
      d.residuals.assign(residual_count_, std::sqrt(spec_.metrics.failure_value / residual_count_));
    if (residual_count_ > 0) d.fitness[0] = 0.5 * spec_.metrics.failure_value;
    return d;
  }
  d.evaluation = EvaluateProblem(problem, residual_count_ > 0 ? &d.residuals : nullptr);
  AddDesignQuantities(problem, &d.evaluation.metrics);
  d.fitness = Fitness(d.evaluation);
  PlaceOutOfScope(d);
  if (residual_count_ > 0) {
    double s = 0.0;
    for (double r : d.residuals) s += r * r;
    d.fitness[0] = 0.5 * s;
  }
  d.parameters = io::ProblemToJson(problem)["design"];
  return d;
}

objectives::Evaluation EvaluateBaseline(const Problem& problem, const TuningSpec& spec,
                                        const std::atomic<bool>* cancel) {
  // A space-free problem: the same pipeline on the problem's own design.
  TuningSpec s = spec;
  s.objective.constraints.clear();
  SimulationProblem sp(problem, s, {});
  sp.set_cancel(cancel);
  objectives::Evaluation e = sp.EvaluateProblem(problem);
  // The design quantities the spec bounds, as every evaluation has them.
  for (const Constraint& c : spec.objective.constraints) {
    const objectives::DesignQuantityName q =
        objectives::ParseDesignQuantityName(c.metric, problem.system.N());
    const bool upper = c.op == ConstraintOp::kLessEqual;
    if (q.definition != nullptr)
      e.metrics[objectives::DesignQuantityKey(c.metric, q, upper)] =
          objectives::DesignQuantityValue(q, problem, upper);
  }
  return e;
}

}  // namespace petune::tuning
