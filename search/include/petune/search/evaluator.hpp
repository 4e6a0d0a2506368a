// Batch evaluation over a thread pool. Results come back in the order of the
// inputs and each depends on its x alone, so a batch gives bit-identical
// results with 1 thread and with N.
#pragma once

#include <vector>

#include "petune/core/thread_pool.hpp"
#include "petune/search/problem.hpp"

namespace petune::tuning {

// Batch evaluation somewhere else than this process's thread pool (the MPI
// ranks of petune::mpi, mpi/): the run's problem is built the same way in
// every process, then Attach tells each one whether it runs the method.
// Evaluate must return what problem.Evaluate(xs[i]) would (wall_time
// included), in input order, so that a run is bit-identical to a threaded
// one; it throws what the evaluation threw (the lowest failing i), and
// petune::Cancelled when the run was interrupted.
class BatchBackend {
 public:
  virtual ~BatchBackend() = default;
  // Called by Tune and RunPareto once `problem` is built and before the
  // journal is opened. true: this process runs the method (and calls
  // Evaluate); false: it was a worker, has served `problem`'s evaluations
  // until the method's process finished, and must do nothing else.
  virtual bool Attach(const TuningProblem& problem) = 0;
  virtual std::vector<EvaluationDetail> Evaluate(const std::vector<Vector>& xs) = 0;
};

class BatchEvaluator {
 public:
  // With `backend`, batches go to it instead of `pool` (the problem is the
  // one the backend was attached to).
  BatchEvaluator(const TuningProblem& problem, ThreadPool& pool, BatchBackend* backend = nullptr)
      : problem_(problem), pool_(pool), backend_(backend) {}
  std::vector<EvaluationDetail> Evaluate(const std::vector<Vector>& xs) const;
  const TuningProblem& problem() const { return problem_; }
  int threads() const { return pool_.size(); }

 private:
  const TuningProblem& problem_;
  ThreadPool& pool_;
  BatchBackend* backend_ = nullptr;
};

}  // namespace petune::tuning
