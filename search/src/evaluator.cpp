#include "petune/search/evaluator.hpp"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

namespace petune::tuning {

namespace {

EvaluationDetail EvaluateTimed(const TuningProblem& problem, const Vector& x) {
  const auto start = std::chrono::steady_clock::now();
  EvaluationDetail d = problem.Evaluate(x);
  d.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return d;
}

StreamResult EvaluateWork(const TuningProblem& problem, StreamWork& work) {
  StreamResult r;
  r.ticket = work.ticket;
  try {
    r.detail = EvaluateTimed(problem, work.x);
  } catch (...) {
    r.error = std::current_exception();
  }
  return r;
}

// The state the pool's threads share during Stream.
struct StreamQueue {
  std::mutex mutex;
  std::condition_variable work_ready, result_ready;
  std::deque<StreamWork> pending;  // handed out, not yet taken by a worker
  std::vector<StreamResult> arrived;
  int running = 0;  // taken and being evaluated
  int idle = 0;     // workers waiting for a point
  bool closing = false;
};

// The backend's slots: the points beyond them wait here.
void StreamToBackend(BatchBackend& backend, const StreamControl& control) {
  std::deque<StreamWork> pending;
  std::vector<StreamResult> arrived;
  std::vector<StreamWork> out;
  int running = 0;
  bool go = control(arrived, out);
  for (;;) {
    for (StreamWork& w : out) pending.push_back(std::move(w));
    out.clear();
    if (!go) pending.clear();
    while (!pending.empty() && running < backend.Slots()) {
      backend.Submit(pending.front());
      pending.pop_front();
      ++running;
    }
    if (running == 0) return;  // ended, or nothing more to evaluate
    StreamResult r = backend.Wait();
    --running;
    if (!go) continue;  // draining
    arrived.clear();
    arrived.push_back(std::move(r));
    go = control(arrived, out);
  }
}

}  // namespace

std::vector<EvaluationDetail> BatchEvaluator::Evaluate(const std::vector<Vector>& xs) const {
  if (backend_ != nullptr && !xs.empty()) return backend_->Evaluate(xs);
  std::vector<EvaluationDetail> out(xs.size());
  pool_.ParallelFor(xs.size(), [&](std::size_t i) { out[i] = EvaluateTimed(problem_, xs[i]); });
  return out;
}

void BatchEvaluator::Stream(const StreamControl& control) const {
  if (backend_ != nullptr) {
    StreamToBackend(*backend_, control);
    return;
  }
  StreamQueue q;
  const std::thread::id caller = std::this_thread::get_id();
  // The pool's other threads evaluate; the caller's runs the controller (a
  // ParallelFor task is never moved between threads, and the caller always
  // runs one of them: each worker thread holds one task until the stream
  // closes, and there are as many tasks as threads).
  // Takes the oldest pending point and evaluates it outside the lock.
  auto evaluate_next = [&](std::unique_lock<std::mutex>& lock) {
    StreamWork w = std::move(q.pending.front());
    q.pending.pop_front();
    ++q.running;
    lock.unlock();
    StreamResult r = EvaluateWork(problem_, w);
    lock.lock();
    q.arrived.push_back(std::move(r));
    --q.running;
  };
  auto worker = [&] {
    std::unique_lock<std::mutex> lock(q.mutex);
    for (;;) {
      ++q.idle;
      q.work_ready.wait(lock, [&] { return q.closing || !q.pending.empty(); });
      --q.idle;
      if (q.closing) return;
      evaluate_next(lock);
      q.result_ready.notify_one();
    }
  };
  auto controller = [&] {
    std::vector<StreamResult> arrived;
    std::vector<StreamWork> out;
    std::unique_lock<std::mutex> lock(q.mutex);
    // Stops the workers once nothing runs (they hold references to q).
    auto close = [&] {
      q.closing = true;
      q.pending.clear();
      q.work_ready.notify_all();
      q.result_ready.wait(lock, [&] { return q.running == 0; });
    };
    try {
      lock.unlock();
      bool go = control(arrived, out);
      lock.lock();
      for (;;) {
        for (StreamWork& w : out) q.pending.push_back(std::move(w));
        out.clear();
        if (!go) break;
        q.work_ready.notify_all();
        if (!q.arrived.empty()) {
          arrived.swap(q.arrived);
          q.arrived.clear();
          lock.unlock();
          go = control(arrived, out);
          arrived.clear();
          lock.lock();
          continue;
        }
        // A point no idle worker will take: the caller evaluates it (the
        // oldest: results are used in hand-out order).
        if (static_cast<int>(q.pending.size()) > q.idle) {
          evaluate_next(lock);
          continue;
        }
        if (q.running == 0 && q.pending.empty()) break;  // nothing more to wait for
        q.result_ready.wait(lock, [&] { return !q.arrived.empty(); });
      }
      close();
    } catch (...) {
      if (!lock.owns_lock()) lock.lock();
      close();
      throw;
    }
  };
  pool_.ParallelFor(static_cast<std::size_t>(pool_.size()), [&](std::size_t) {
    if (std::this_thread::get_id() == caller)
      controller();
    else
      worker();
  });
}

}  // namespace petune::tuning
