// The thread pool and the batch evaluator under concurrency: every index
// runs exactly once, results come back in input order, the lowest failing
// index's exception is rethrown, and one Simulator serves many threads. The
// ThreadSanitizer job of scripts/sanitize.sh runs these (ThreadPool.*,
// BatchEvaluator.*).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"
#include "petune/search/evaluator.hpp"

namespace petune::tuning {
namespace {

TEST(ThreadPool, EveryIndexRunsOnceAcrossManyJobs) {
  ThreadPool pool(4);
  ASSERT_EQ(pool.size(), 4);
  for (std::size_t n : {0u, 1u, 3u, 4u, 5u, 97u, 1000u}) {
    std::vector<std::atomic<int>> runs(n);
    std::vector<double> out(n, 0.0);  // each index writes only its own slot
    pool.ParallelFor(n, [&](std::size_t i) {
      runs[i].fetch_add(1);
      out[i] = std::sqrt(static_cast<double>(i));
    });
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(runs[i].load(), 1) << "n = " << n << ", i = " << i;
      EXPECT_EQ(out[i], std::sqrt(static_cast<double>(i)));
    }
  }
}

TEST(ThreadPool, RethrowsTheLowestFailingIndexAndStaysUsable) {
  ThreadPool pool(3);
  for (int round = 0; round < 20; ++round) {
    try {
      pool.ParallelFor(64, [](std::size_t i) {
        if (i % 7 == 5) throw std::runtime_error(std::to_string(i));
      });
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "5");
    }
    std::atomic<int> count{0};
    pool.ParallelFor(10, [&](std::size_t) { count.fetch_add(1); });
    EXPECT_EQ(count.load(), 10);
  }
}

// f(x) = Σ x_k² with a problem-owned counter: results in input order.
class Squares final : public TuningProblem {
 public:
  Vector fitness(const Vector& x) const override {
    calls.fetch_add(1);
    double f = 0;
    for (double v : x) f += v * v;
    return {f};
  }
  std::pair<Vector, Vector> get_bounds() const override { return {{-10}, {10}}; }
  mutable std::atomic<int> calls{0};
};

TEST(BatchEvaluator, ResultsInInputOrderWithManyThreads) {
  Squares problem;
  ThreadPool pool(4);
  const BatchEvaluator evaluator(problem, pool);
  std::vector<Vector> xs;
  for (int k = 0; k < 200; ++k) xs.push_back({0.1 * k, -0.05 * k});
  for (int round = 0; round < 5; ++round) {
    const std::vector<EvaluationDetail> details = evaluator.Evaluate(xs);
    ASSERT_EQ(details.size(), xs.size());
    for (std::size_t k = 0; k < xs.size(); ++k) {
      EXPECT_EQ(details[k].fitness.at(0), xs[k][0] * xs[k][0] + xs[k][1] * xs[k][1]) << k;
    }
  }
  EXPECT_EQ(problem.calls.load(), 5 * 200);
}

// One immutable Simulator, one context per task: the same result on every
// thread as on one.
TEST(BatchEvaluator, OneSimulatorManyThreads) {
  Problem p = PaperExampleProblem();
  p.simulation.horizon = 2.0;
  const Simulator simulator(p);
  RunOptions options;
  options.record_trajectories = false;
  options.record_event_times = false;
  const SimulationResult reference = simulator.Simulate(options);
  ThreadPool pool(4);
  std::vector<SimulationResult> results(8);
  pool.ParallelFor(results.size(),
                   [&](std::size_t i) { results[i] = simulator.Simulate(options); });
  for (const SimulationResult& r : results) {
    EXPECT_EQ(r.messages, reference.messages);
    EXPECT_EQ(r.iae, reference.iae);
  }
}

}  // namespace
}  // namespace petune::tuning
