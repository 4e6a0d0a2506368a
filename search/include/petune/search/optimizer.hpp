// Optimisers behind one interface: Optimize(problem, method, x0, options)
// drives any TuningProblem with NLopt (derivative-free, constrained),
// uniform random search (batches over the thread pool) or Ceres
// (least squares on TuningProblem residuals). Every evaluation goes through
// an EvaluationLog: the budget, the stop predicate, the journal, replay for
// resume, the best point so far and the progress callback live there, the
// same for every method.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include "petune/search/evaluator.hpp"
#include "petune/search/method_spec.hpp"
#include "petune/search/problem.hpp"

namespace petune::tuning {

// petune/search/internal/journal.hpp is internal: runs name their journal by path.
class Journal;

struct Progress {
  std::int64_t done = 0;  // evaluations (replayed ones included)
  std::int64_t budget = 0;
  std::int64_t replayed = 0;    // taken from the journal on resume
  double best_objective = 0.0;  // fitness[0] of the best point
  bool best_feasible = false;
  bool has_best = false;
  std::int64_t best_index = -1;  // EvaluationRecord::index of the best point (-1: none)
  double elapsed = 0.0;          // s since the start of this process's run
  double per_second = 0.0;       // fresh evaluations per second
  double eta = 0.0;              // s to the budget at the current rate
};

struct OptimizeOptions {
  std::int64_t budget = 500;   // evaluations, > 0
  std::uint64_t seed = 1;      // stochastic methods (NLopt's RNG, random search)
  ThreadPool* pool = nullptr;  // required
  // Optional: fresh evaluations go there instead of `pool` (an MPI run);
  // already attached to the problem given to Optimize.
  BatchBackend* backend = nullptr;
  Journal* journal = nullptr;            // optional: every evaluation appended
  std::vector<EvaluationRecord> replay;  // resume: evaluations to take instead of computing
  std::function<bool()> stop;            // optional: true -> stop cleanly
  std::function<void(const EvaluationRecord&, const Progress&)> on_evaluation;  // optional
  double constraint_tolerance = 0.0;  // feasible when every g <= this
  // The budget the run was planned with (the spec's own, before --budget):
  // what a method derives from a budget (AUGLAG's and MLSL's subsidiary
  // budgets) follows this, so that a run extended with --resume --budget
  // replays its first evaluations exactly. 0: `budget`.
  std::int64_t planned_budget = 0;

  bool IsValid(std::string* error) const;
};

// Budget, stop, journal, replay and the best point, shared by all methods.
class EvaluationLog {
 public:
  EvaluationLog(const BatchEvaluator& evaluator, const OptimizeOptions& options);

  // Evaluates (or replays) the points in order; returns fewer than asked
  // (possibly none) when the budget is exhausted or a stop is requested.
  std::vector<const EvaluationRecord*> Evaluate(const std::vector<Vector>& xs);
  // Asynchronous (steady-state) evaluation of `count` more points, handed to
  // whichever worker is free (BatchEvaluator::Stream). The calls come in one
  // fixed order: propose(0), ..., propose(lag - 1), then accept(record 0),
  // propose(lag), accept(record 1), propose(lag + 1), ... (k counts from
  // this call's first point; proposals stop at `count`). So point k is made
  // from the results of points < k - lag + 1 alone, whatever the number of
  // workers and the order their results arrive in: a run is the same on any
  // thread or rank count, and a resume replays it (records are journalled
  // in k order). Up to `lag` points are in flight. Returns how many points
  // were accepted: fewer than `count` when the budget ends, a stop is
  // requested or Ctrl-C interrupts (what was in flight is not journalled).
  // Rethrows the error of an evaluation when its record's turn comes.
  std::int64_t EvaluateSteady(std::int64_t count, std::int64_t lag,
                              const std::function<Vector(std::int64_t k)>& propose,
                              const std::function<void(const EvaluationRecord&)>& accept);
  bool Exhausted() const;
  bool StopRequested() const { return stopped_; }
  std::int64_t size() const { return static_cast<std::int64_t>(records_.size()); }
  const std::deque<EvaluationRecord>& records() const { return records_; }
  const EvaluationRecord* best() const { return best_ < 0 ? nullptr : &records_[best_]; }
  // Feasible: the evaluation's status is ok (certified, converged, no
  // failure) and every constraint holds. A failed design is never feasible,
  // whatever its constraint values (a failure's metrics are placeholders).
  bool Feasible(const EvaluationRecord& r) const;
  // a better than b: feasible first, then lower objective, then (both
  // infeasible) a successful evaluation before a failed one, then lower
  // violation.
  bool Better(const EvaluationRecord& a, const EvaluationRecord& b) const;
  const TuningProblem& problem() const { return evaluator_.problem(); }
  Progress progress() const;

 private:
  const BatchEvaluator& evaluator_;
  const OptimizeOptions& options_;
  std::deque<EvaluationRecord> records_;
  // Checks a journalled record against x (replay); throws when it differs.
  void CheckReplay(std::int64_t index, const Vector& x) const;
  // Appends a record (journalled when fresh), updates the best, reports it.
  const EvaluationRecord& Record(EvaluationRecord r, bool fresh);
  std::int64_t best_ = -1;
  std::int64_t replayed_ = 0;
  bool stopped_ = false;
  std::chrono::steady_clock::time_point start_;
};

enum class OptimizeStatus { kNotRun, kBudgetExhausted, kConverged, kStopped };
// "not run", "budget exhausted", "converged" (the method ended by itself), "stopped".
const char* OptimizeStatusName(OptimizeStatus status);

struct OptimizeSummary {
  OptimizeStatus status = OptimizeStatus::kNotRun;
  std::string method;
  std::string message;  // the method's own termination reason
  std::int64_t evaluations = 0;
  std::int64_t replayed = 0;
  std::int64_t best_index = -1;
  Vector best_x;
  Vector best_fitness;
  bool best_feasible = false;
  double wall_time = 0.0;
  std::vector<EvaluationRecord> history;  // every evaluation, in order
  std::string BriefReport() const;
};

// Names accepted as MethodSpec::name.
const std::vector<std::string>& MethodNames();
// The local methods among them (NLopt's, in registry order): accepted as
// MethodSpec::local and as pareto's epsilon_method.
const std::vector<std::string>& LocalMethodNames();

// Runs `method` on `problem` from x0. Throws InputError for a bad method or
// options; exceptions thrown by the problem propagate (after the solver is
// stopped cleanly).
OptimizeSummary Optimize(const TuningProblem& problem, const MethodSpec& method, const Vector& x0,
                         const OptimizeOptions& options);

}  // namespace petune::tuning
