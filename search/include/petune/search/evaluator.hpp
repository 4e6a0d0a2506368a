// Batch evaluation over a thread pool. Results come back in the order of the
// inputs and each depends on its x alone, so a batch gives bit-identical
// results with 1 thread and with N. Stream evaluates point by point instead
// (asynchronous evaluation: a free worker takes the next point at once).
#pragma once

#include <cstdint>
#include <exception>
#include <functional>
#include <utility>
#include <vector>

#include "petune/core/thread_pool.hpp"
#include "petune/search/problem.hpp"

namespace petune::tuning {

// One result of asynchronous evaluation (BatchEvaluator::Stream).
struct StreamResult {
  std::int64_t ticket = 0;   // the caller's name for the point
  EvaluationDetail detail;   // wall_time included
  std::exception_ptr error;  // what the evaluation threw (then `detail` is empty)
};

// A point handed out by Stream's controller.
struct StreamWork {
  std::int64_t ticket = 0;
  Vector x;
};

// Stream's controller, called on Stream's caller's thread only: given the
// results that arrived since its last call (in arrival order; none on the
// first call), it appends the points to hand out next to `hand_out` and
// returns false when it wants nothing more (the points it handed out that
// are still in flight are then waited for and dropped).
using StreamControl =
    std::function<bool(std::vector<StreamResult>& arrived, std::vector<StreamWork>& hand_out)>;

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
  // Asynchronous evaluation (BatchEvaluator::Stream). Slots: the evaluations
  // that run at once (its workers). Submit hands x to a free worker (never
  // more than Slots() in flight); Wait returns the next result to arrive,
  // and throws petune::Cancelled when the run is interrupted (what is in
  // flight is dropped).
  virtual int Slots() const = 0;
  virtual void Submit(const StreamWork& work) = 0;
  virtual StreamResult Wait() = 0;
};

class BatchEvaluator {
 public:
  // With `backend`, batches go to it instead of `pool` (the problem is the
  // one the backend was attached to).
  BatchEvaluator(const TuningProblem& problem, ThreadPool& pool, BatchBackend* backend = nullptr)
      : problem_(problem), pool_(pool), backend_(backend) {}
  std::vector<EvaluationDetail> Evaluate(const std::vector<Vector>& xs) const;
  // Asynchronous evaluation: the controller's points go to whichever worker
  // is free (each pool thread, or the backend's slots), each result back to
  // the controller as it arrives. The pool's caller thread runs the
  // controller and, when workers would otherwise wait, evaluates points
  // too. Returns once the controller has returned false and nothing it
  // handed out is in flight; rethrows what the controller threw (after the
  // evaluations in flight have ended).
  void Stream(const StreamControl& control) const;
  const TuningProblem& problem() const { return problem_; }
  int threads() const { return pool_.size(); }

 private:
  const TuningProblem& problem_;
  ThreadPool& pool_;
  BatchBackend* backend_ = nullptr;
};

}  // namespace petune::tuning
