// A fixed pool of worker threads running parallel-for jobs: the batch
// evaluator of the searches (petune/search/evaluator.hpp) and the
// robustness study run their simulations on it.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace petune {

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

}  // namespace petune
