// petune tune's `front` method (docs/tuning.md, "front"): tune through the
// Pareto front. The constrained metric becomes a second objective, the
// Pareto engine (tied stage, full space, refinement; docs/pareto.md) maps
// the trade-off inside a box around the starting design, and its target
// stage then solves tune's own problem (the objective under the constraint)
// from the front points nearest the limit. The answer is the best feasible
// evaluation of the whole run under tune's rule. Every evaluation goes
// through one journal, so such a run resumes like any other.
#include "tune_front.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "format.hpp"
#include "petune/core/errors.hpp"
#include "petune/objectives/design_quantities.hpp"
#include "petune/tuning/pareto.hpp"
#include "run_setup.hpp"

namespace petune::tuning::internal {
namespace {

using nlohmann::json;

// The Pareto settings of a front run before the spec's `method.pareto`
// (measured in docs/search-benchmark.md): the paper spec's engine (NSGA-II,
// two islands in a tied stage of 40 %), a short refinement (15 %), then the
// target stage over the last 30 %, four points at a time in four rounds.
json DefaultFrontSettings(int population) {
  return {{"algorithm", "nsga2"},    {"population", population > 0 ? population : 40},
          {"tied_fraction", 0.4},    {"islands", 2},
          {"refine_fraction", 0.15}, {"refine_points", 16},
          {"refine_rounds", 3},      {"target_fraction", 0.3},
          {"target_points", 4},      {"target_rounds", 4}};
}

// The box that bounds the front (and prunes), as multiples of the starting
// design's objective and of the constraint's limit: wide in the objective
// (the search enters the box from designs with many more messages), narrow
// in the constrained metric (tune's answer lies at the limit, so the front's
// points belong near it, not spread to ten times it).
constexpr double kBoxObjective = 1.6, kBoxConstraint = 1.3;

}  // namespace

TuneSummary TuneThroughFront(const Problem& problem, const TuningSpec& spec,
                             const TuneOptions& options, const SimulationProblem& sp,
                             TuneSummary s) {
  // `spec` is the spec as given (its budget is the plan; options.budget and
  // options.seed go to RunPareto, which resolves them as Tune does).
  const ObjectiveSpec& objective = spec.objective;
  if (objective.weights.size() != 1 || !(objective.weights[0].second > 0))
    throw InputError("method.name",
                     "front needs one objective metric with a positive weight (it becomes the "
                     "front's first objective)");
  // The first "metric <= limit" constraint is the front's second objective;
  // the others (and bounds on design quantities, which are no objective)
  // stay constraints of the Pareto run.
  std::size_t constrained = objective.constraints.size();
  for (std::size_t k = 0; k < objective.constraints.size(); ++k)
    if (objective.constraints[k].op == ConstraintOp::kLessEqual &&
        objectives::ParseDesignQuantityName(objective.constraints[k].metric, -1).definition ==
            nullptr) {
      constrained = k;
      break;
    }
  if (constrained == objective.constraints.size())
    throw InputError("method.name",
                     "front needs a constraint 'metric <= limit' (e.g. \"convergence_time <= "
                     "baseline\"): the front is the objective against that metric");
  const std::string& first = objective.weights[0].first;
  const std::string& second = objective.constraints[constrained].metric;
  const double limit = s.limits[constrained];
  const double start_value = MetricOrNaN(s.baseline.metrics, first);
  if (!(std::isfinite(limit) && limit > 0) || !(std::isfinite(start_value) && start_value > 0))
    throw InputError("method.name",
                     "front needs the starting design's " + first + " and the limit of " + second +
                         " to be positive numbers (they set the front's box); here " +
                         Fmt(start_value) + " and " + Fmt(limit));

  TuningSpec pareto = spec;
  pareto.objective.weights.clear();
  pareto.objective.objectives = {first, second};
  pareto.objective.constraints.erase(pareto.objective.constraints.begin() +
                                     static_cast<std::ptrdiff_t>(constrained));
  json settings = DefaultFrontSettings(spec.method.population);
  double box_objective = kBoxObjective, box_constraint = kBoxConstraint;
  if (spec.method.pareto.is_object())
    for (const auto& [k, v] : spec.method.pareto.items()) {
      if (k != "box") {
        settings[k] = v;
        continue;
      }
      if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number() ||
          !(v[0].get<double>() >= 1 && v[0].get<double>() <= 1e6) ||
          !(v[1].get<double>() >= 1 && v[1].get<double>() <= 1e6))
        throw InputError("method.pareto.box",
                         "expected two factors in [1, 1e6]: of the starting design's " + first +
                             " and of the limit of " + second);
      box_objective = v[0].get<double>();
      box_constraint = v[1].get<double>();
    }
  if (!settings.contains("reference"))
    settings["reference"] = {box_objective * start_value, box_constraint * limit};
  settings["target"] = {nullptr, limit};
  pareto.pareto = settings;
  // The journal keeps the tune spec as written (spec.source), so a resumed
  // run derives the same Pareto run from it.

  ParetoOptions po;
  po.threads = options.threads;
  po.journal_path = options.journal_path;
  po.resume = options.resume;
  po.stop = options.stop;
  po.on_start = options.on_start;
  po.cancel = options.cancel;
  po.constraint_tolerance = options.constraint_tolerance;
  po.backend = options.backend;
  // The spec's budget is the plan; --budget extends the run's last stage as
  // it does in pareto.
  po.budget = options.budget;
  po.seed = options.seed;
  // Progress in tune's terms: the best so far under tune's rule.
  EvaluationDetail best_detail;
  std::int64_t best_index = -1;
  auto TuneDetail = [&](const EvaluationRecord& r) {
    EvaluationDetail d = r.detail;
    d.fitness = sp.Fitness(r.detail.evaluation);
    return d;
  };
  if (options.on_progress || options.on_evaluation)
    po.on_evaluation = [&](const EvaluationRecord& r, const Progress& log_progress) {
      EvaluationDetail d = TuneDetail(r);
      if (best_index < 0 || BetterEvaluation(d, best_detail, 1, options.constraint_tolerance)) {
        best_detail = d;
        best_index = r.index;
      }
      Progress p = log_progress;
      p.has_best = true;
      p.best_index = best_index;
      p.best_objective = best_detail.fitness[0];
      p.best_feasible = Feasible(best_detail, 1, options.constraint_tolerance);
      if (options.on_progress) options.on_progress(p);
      if (options.on_evaluation) {
        EvaluationRecord tr = r;
        tr.detail = std::move(d);
        options.on_evaluation(tr, p);
      }
    };
  ParetoSummary ps = RunPareto(problem, pareto, po);
  if (ps.served) {
    s.served = true;
    return s;
  }

  OptimizeSummary& o = s.optimize;
  o.method = spec.method.name;
  o.evaluations = ps.evaluations;
  o.replayed = ps.replayed;
  o.wall_time = ps.wall_time;
  o.history = std::move(ps.history);  // 18 000 records with their designs: no copy
  for (EvaluationRecord& r : o.history) r.detail = TuneDetail(r);
  for (const EvaluationRecord& r : o.history)
    if (o.best_index < 0 ||
        BetterEvaluation(r.detail, o.history[static_cast<std::size_t>(o.best_index)].detail, 1,
                         options.constraint_tolerance))
      o.best_index = r.index;
  if (o.best_index >= 0) {
    const EvaluationRecord& b = o.history[static_cast<std::size_t>(o.best_index)];
    o.best_x = b.x;
    o.best_fitness = b.detail.fitness;
    o.best_feasible = Feasible(b.detail, 1, options.constraint_tolerance);
  }
  o.message = "Pareto run: front of " + std::to_string(ps.front.size()) + " points";
  s.stages = std::move(ps.stages);
  o.status = ps.status == ParetoStatus::kStopped ? OptimizeStatus::kStopped
             : ps.evaluations >= s.budget        ? OptimizeStatus::kBudgetExhausted
                                                 : OptimizeStatus::kConverged;
  return s;
}

}  // namespace petune::tuning::internal
