// Batch evaluation over a thread pool. Results come back in the order of the
// inputs and each depends on its x alone, so a batch gives bit-identical
// results with 1 thread and with N.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "petune/tuning/problem.hpp"

namespace petune::tuning {

// Fixed workers running parallel-for jobs; one job at a time.
class ThreadPool {
 public:
  // threads <= 0: all cores (std::thread::hardware_concurrency); at most
  // kMaxThreads (InputError "threads"). Throws Error when the system refuses
  // a thread (no thread is left running).
  static constexpr int kMaxThreads = 1024;
  explicit ThreadPool(int threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return size_; }
  // Calls task(i) for i in [0, n) across the workers and the caller; returns
  // when all are done, rethrowing the exception of the lowest failing i.
  void ParallelFor(std::size_t n, const std::function<void(std::size_t)>& task);

 private:
  void Work();
  void RunShare();
  void Shutdown();
  int size_ = 1;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(std::size_t)>* task_ = nullptr;
  std::size_t n_ = 0, next_ = 0, finished_ = 0;
  std::size_t generation_ = 0;
  int busy_ = 0;
  bool stop_ = false;
  std::vector<std::exception_ptr> errors_;
};

int DefaultThreadCount();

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
