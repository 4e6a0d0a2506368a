#include "petune/core/thread_pool.hpp"

#include <string>
#include <system_error>

#include "petune/core/errors.hpp"

namespace petune {

int DefaultThreadCount() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

ThreadPool::ThreadPool(int threads) : size_(threads <= 0 ? DefaultThreadCount() : threads) {
  if (size_ > kMaxThreads)
    throw InputError("threads",
                     "at most " + std::to_string(kMaxThreads) + ", got " + std::to_string(size_));
  try {
    for (int k = 1; k < size_; ++k) workers_.emplace_back([this] { Work(); });
  } catch (const std::system_error& e) {
    // The system refused a thread (memory, ulimit -u): stop and join the
    // ones that started (a joinable std::thread left behind would terminate
    // the process) and say how many could be made.
    const std::size_t started = workers_.size();
    Shutdown();
    throw Error("cannot start thread " + std::to_string(started + 2) + " of " +
                std::to_string(size_) + " (" + e.what() + "); use fewer threads (--threads " +
                std::to_string(started + 1) + " started)");
  }
}

void ThreadPool::Shutdown() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
  workers_.clear();
}

ThreadPool::~ThreadPool() { Shutdown(); }

void ThreadPool::RunShare() {
  for (;;) {
    std::size_t i = 0;
    const std::function<void(std::size_t)>* task = nullptr;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (task_ == nullptr || next_ >= n_) return;
      i = next_++;
      task = task_;
    }
    std::exception_ptr error;
    try {
      (*task)(i);
    } catch (...) {
      error = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (error) errors_[i] = error;
    if (++finished_ == n_) done_.notify_all();
  }
}

void ThreadPool::Work() {
  std::size_t seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      ++busy_;
    }
    RunShare();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      --busy_;
    }
    done_.notify_all();
  }
}

void ThreadPool::ParallelFor(std::size_t n, const std::function<void(std::size_t)>& task) {
  if (n == 0) return;
  if (workers_.empty() || n == 1) {
    for (std::size_t i = 0; i < n; ++i) task(i);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    task_ = &task;
    n_ = n;
    next_ = 0;
    finished_ = 0;
    errors_.assign(n, nullptr);
    ++generation_;
  }
  wake_.notify_all();
  RunShare();
  std::vector<std::exception_ptr> errors;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return finished_ == n_ && busy_ == 0; });
    task_ = nullptr;
    errors.swap(errors_);
  }
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace petune
