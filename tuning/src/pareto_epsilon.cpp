// petune pareto's ε-constraint sweep (docs/pareto.md): NLopt sub-runs, each
// minimising objective 0 subject to objective 1 <= ε, evaluating through the
// run's EvaluationLog one point at a time.
#include <cmath>

#include "pareto_search.hpp"
#include "petune/search/evaluator.hpp"

namespace petune::tuning::internal {
namespace {

// The ε-constraint subproblem: f0 subject to f1 <= ε (normalised) and the
// spec's constraints. Every evaluation goes through the run's EvaluationLog,
// so each point is simulated once, journalled, and replayed on resume. The
// sub-run must call Evaluate from one thread (Optimize with a 1-thread pool).
class LoggedEpsilonProblem final : public TuningProblem {
 public:
  // `start`: the already evaluated starting point, which every sub-run
  // evaluates first (taken from it instead of simulated again); may be null.
  LoggedEpsilonProblem(const SimulationProblem& base, EvaluationLog& log,
                       const EvaluationRecord* start, double epsilon, double failure)
      : base_(base), log_(log), start_(start), epsilon_(epsilon), failure_(failure) {}
  Vector fitness(const Vector& x) const override { return Evaluate(x).fitness; }
  std::pair<Vector, Vector> get_bounds() const override { return base_.get_bounds(); }
  std::size_t get_nic() const override { return base_.get_nic() + base_.get_nobj() - 1; }
  EvaluationDetail Evaluate(const Vector& x) const override {
    const std::size_t nobj = base_.get_nobj();
    std::vector<const EvaluationRecord*> r;
    if (start_ != nullptr && x == start_->x) {
      r.push_back(start_);
    } else {
      r = log_.Evaluate({x});
    }
    EvaluationDetail d;
    if (r.empty()) {
      // Budget or stop reached between the sub-run's own checks: a failure
      // value it never keeps (its stop predicate ends it next).
      d.fitness.assign(1 + get_nic(), failure_);
      d.evaluation.status = objectives::EvaluationStatus::kInvalid;
      d.evaluation.reason = "not evaluated (budget or stop)";
      return d;
    }
    d = r[0]->detail;
    Vector f{d.fitness[0]};
    const double scale = std::abs(epsilon_) > 0 ? std::abs(epsilon_) : 1.0;
    for (std::size_t k = 1; k < nobj; ++k) f.push_back((d.fitness[k] - epsilon_) / scale);
    f.insert(f.end(), d.fitness.begin() + static_cast<std::ptrdiff_t>(nobj), d.fitness.end());
    d.fitness = std::move(f);
    return d;
  }

 private:
  const SimulationProblem& base_;
  EvaluationLog& log_;
  const EvaluationRecord* start_;
  double epsilon_;
  double failure_;
};

}  // namespace

void RunEpsilonSweep(ParetoSearchContext& c) {
  EvaluationLog& log = c.log;
  // ε-constraint sweep: minimise objective 0 subject to objective 1 <= ε for
  // ε from 1.0 down to 0.5 x the starting design's value (objectives beyond
  // the second stay free), each from the starting design. The sub-runs
  // evaluate through `log` (LoggedEpsilonProblem), one point at a time.
  const std::vector<const EvaluationRecord*> first = log.Evaluate(c.starts);
  const EvaluationRecord* start_record = first.empty() ? nullptr : first[0];
  if (c.on_starts) c.on_starts(first);
  c.after_generation();
  const std::int64_t per = std::max<std::int64_t>(
      1, (c.planned_budget - log.size()) / static_cast<std::int64_t>(c.settings.epsilon_steps));
  MethodSpec method;
  method.name = c.settings.epsilon_method;
  method.initial_step = 0.2;
  const double b1 = c.baseline_objectives.at(1);
  ThreadPool serial(1);  // the sub-run calls the log from this thread only
  for (int k = 0; k < c.settings.epsilon_steps && !log.Exhausted() && !log.StopRequested(); ++k) {
    const double eps = b1 * (1.0 - 0.5 * k / (c.settings.epsilon_steps - 1));
    const LoggedEpsilonProblem ep(c.problem, log, start_record, eps, c.spec.metrics.failure_value);
    OptimizeOptions so;
    so.budget = std::min(per, c.spec.budget - log.size());
    so.seed = c.spec.seed + static_cast<std::uint64_t>(k);
    so.pool = &serial;
    so.stop = [&log] { return log.StopRequested() || log.Exhausted(); };
    so.constraint_tolerance = c.tolerance;
    const OptimizeSummary sub = Optimize(ep, method, c.starts.front(), so);
    c.after_generation();
    if (sub.status == OptimizeStatus::kStopped) break;
  }
}

}  // namespace petune::tuning::internal
