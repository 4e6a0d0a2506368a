// Asynchronous (steady-state) evaluation: EvaluationLog::EvaluateSteady on
// BatchEvaluator::Stream. What it promises (docs/pareto.md, "Asynchronous
// evaluation"): the proposals and acceptances come in one fixed order
// whatever the thread count and the order results arrive in, so a run is
// the same on 1, 2 or 4 threads and on a backend that answers newest first;
// a resume replays it; a stop keeps a prefix; errors surface in order; and
// a free worker takes the next point without waiting for the slowest.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "petune/core/errors.hpp"
#include "petune/core/thread_pool.hpp"
#include "petune/search/optimizer.hpp"

namespace petune::tuning {
namespace {

// f = Σ x²; evaluation k (x[1] = k) sleeps (k mod 3) ms, so that with
// threads results come back out of hand-out order. x[1] = fail_at throws
// Error, x[1] = cancel_at Cancelled; x[1] = slow_at sleeps `slow_ms`.
class TimedSphere final : public TuningProblem {
 public:
  Vector fitness(const Vector& x) const override { return {x[0] * x[0] + x[1] * x[1]}; }
  std::pair<Vector, Vector> get_bounds() const override { return {{-1e9, -1e9}, {1e9, 1e9}}; }
  EvaluationDetail Evaluate(const Vector& x) const override {
    const int k = static_cast<int>(x[1]);
    const int now = ++running;
    int seen = peak.load();
    while (now > seen && !peak.compare_exchange_weak(seen, now)) {
    }
    if (slow_in_progress.load()) ++started_while_slow;
    if (k == slow_at) slow_in_progress = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(k == slow_at ? slow_ms : k % 3));
    if (k == slow_at) slow_in_progress = false;
    --running;
    if (k == fail_at) throw Error("evaluation " + std::to_string(k) + " failed");
    if (k == cancel_at) throw Cancelled("interrupted");
    return TuningProblem::Evaluate(x);
  }
  int fail_at = -1, cancel_at = -1, slow_at = -1, slow_ms = 0;
  mutable std::atomic<int> running{0}, peak{0}, started_while_slow{0};
  mutable std::atomic<bool> slow_in_progress{false};
};

// Answers newest first: the order least like hand-out order.
class NewestFirst final : public BatchBackend {
 public:
  explicit NewestFirst(const TuningProblem& p) : problem_(p) {}
  bool Attach(const TuningProblem&) override { return true; }
  std::vector<EvaluationDetail> Evaluate(const std::vector<Vector>& xs) override {
    std::vector<EvaluationDetail> out;
    for (const Vector& x : xs) out.push_back(problem_.Evaluate(x));
    return out;
  }
  int Slots() const override { return 3; }
  void Submit(const StreamWork& w) override {
    EXPECT_LT(in_flight_.size(), 3u);
    in_flight_.push_back(w);
  }
  StreamResult Wait() override {
    StreamResult r;
    r.ticket = in_flight_.back().ticket;
    try {
      r.detail = problem_.Evaluate(in_flight_.back().x);
    } catch (...) {
      r.error = std::current_exception();
    }
    in_flight_.pop_back();
    return r;
  }

 private:
  const TuningProblem& problem_;
  std::vector<StreamWork> in_flight_;
};

// "P5/2", "A7" (snprintf: GCC 12 warns falsely on the std::string sums).
std::string Call(char kind, std::int64_t k, std::int64_t seen = -1) {
  char b[48];
  if (seen < 0)
    std::snprintf(b, sizeof b, "%c%lld", kind, static_cast<long long>(k));
  else
    std::snprintf(b, sizeof b, "%c%lld/%lld", kind, static_cast<long long>(k),
                  static_cast<long long>(seen));
  return b;
}

// A run: each proposal depends on everything accepted so far (the sum of
// the accepted fitness values), so a different order of calls changes the
// points; `calls` records the order ("P5/2": proposal 5 after 2 accepts).
struct SteadyRun {
  std::vector<std::string> calls;
  std::vector<EvaluationRecord> records;
  std::int64_t accepted = 0;
  bool stopped = false;
};

SteadyRun RunSteady(const TuningProblem& problem, int threads, BatchBackend* backend,
                    std::int64_t budget, std::int64_t lag,
                    std::vector<EvaluationRecord> replay = {}, std::function<bool()> stop = {}) {
  ThreadPool pool(threads);
  OptimizeOptions options;
  options.budget = budget;
  options.pool = &pool;
  options.backend = backend;
  options.replay = std::move(replay);
  options.stop = std::move(stop);
  BatchEvaluator evaluator(problem, pool, backend);
  EvaluationLog log(evaluator, options);
  SteadyRun run;
  double sum = 0.0;
  std::int64_t accepts = 0;
  run.accepted = log.EvaluateSteady(
      30, lag,
      [&](std::int64_t k) {
        run.calls.push_back(Call('P', k, accepts));
        return Vector{std::fmod(sum, 7.0), static_cast<double>(k)};
      },
      [&](const EvaluationRecord& r) {
        run.calls.push_back(Call('A', r.index));
        sum += r.detail.fitness[0];
        ++accepts;
      });
  run.records.assign(log.records().begin(), log.records().end());
  run.stopped = log.StopRequested();
  return run;
}

void ExpectSameRecords(const std::vector<EvaluationRecord>& a,
                       const std::vector<EvaluationRecord>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].index, b[k].index);
    EXPECT_EQ(a[k].x, b[k].x) << k;
    EXPECT_EQ(a[k].detail.fitness, b[k].detail.fitness) << k;
  }
}

TEST(EvaluateSteady, CallsComeInTheFixedOrderOnAnyWorkerCount) {
  TimedSphere problem;
  const std::int64_t lag = 4;
  // The order the contract states, written out independently.
  std::vector<std::string> expected;
  for (int k = 0; k < lag; ++k) expected.push_back(Call('P', k, 0));
  for (int j = 0; j < 30; ++j) {
    expected.push_back(Call('A', j));
    if (j + lag < 30) expected.push_back(Call('P', j + lag, j + 1));
  }
  const SteadyRun one = RunSteady(problem, 1, nullptr, 100, lag);
  EXPECT_EQ(one.calls, expected);
  EXPECT_EQ(one.accepted, 30);
  for (int threads : {2, 4}) {
    const SteadyRun r = RunSteady(problem, threads, nullptr, 100, lag);
    EXPECT_EQ(r.calls, expected) << threads << " threads";
    ExpectSameRecords(one.records, r.records);
  }
  NewestFirst backend(problem);
  const SteadyRun b = RunSteady(problem, 1, &backend, 100, lag);
  EXPECT_EQ(b.calls, expected);
  ExpectSameRecords(one.records, b.records);
}

TEST(EvaluateSteady, TheBudgetEndsTheRunAndAResumeContinuesIt) {
  TimedSphere problem;
  const SteadyRun whole = RunSteady(problem, 2, nullptr, 100, 5);
  const SteadyRun first = RunSteady(problem, 2, nullptr, 12, 5);
  EXPECT_EQ(first.accepted, 12);
  ASSERT_EQ(first.records.size(), 12u);
  // The resumed run proposes its first 12 points again, checks them against
  // the journal's and evaluates only the rest.
  const SteadyRun resumed = RunSteady(problem, 2, nullptr, 100, 5, first.records);
  ExpectSameRecords(whole.records, resumed.records);
  EXPECT_EQ(resumed.calls, whole.calls);
}

TEST(EvaluateSteady, AReplayThatDiffersIsRefused) {
  TimedSphere problem;
  SteadyRun first = RunSteady(problem, 1, nullptr, 12, 5);
  first.records[3].x[0] += 1.0;
  EXPECT_THROW(RunSteady(problem, 1, nullptr, 100, 5, first.records), Error);
}

TEST(EvaluateSteady, AStopKeepsAPrefixOfTheRun) {
  TimedSphere problem;
  const SteadyRun whole = RunSteady(problem, 2, nullptr, 100, 6);
  int polls = 0;
  const SteadyRun stopped =
      RunSteady(problem, 2, nullptr, 100, 6, {}, [&] { return ++polls > 10; });
  EXPECT_TRUE(stopped.stopped);
  ASSERT_LT(stopped.records.size(), whole.records.size());
  ExpectSameRecords(std::vector<EvaluationRecord>(
                        whole.records.begin(), whole.records.begin() + static_cast<std::ptrdiff_t>(
                                                                           stopped.records.size())),
                    stopped.records);
}

TEST(EvaluateSteady, AnErrorSurfacesAtItsTurnWithEveryEarlierRecordKept) {
  TimedSphere problem;
  problem.fail_at = 7;
  for (int threads : {1, 3}) {
    ThreadPool pool(threads);
    OptimizeOptions options;
    options.budget = 100;
    options.pool = &pool;
    BatchEvaluator evaluator(problem, pool);
    EvaluationLog log(evaluator, options);
    std::int64_t accepted = 0;
    EXPECT_THROW(log.EvaluateSteady(
                     30, 4,
                     [](std::int64_t k) {
                       return Vector{0.0, static_cast<double>(k)};
                     },
                     [&](const EvaluationRecord&) { ++accepted; }),
                 Error);
    EXPECT_EQ(accepted, 7) << threads;
    EXPECT_EQ(log.size(), 7);
  }
}

TEST(EvaluateSteady, CtrlCInsideAnEvaluationStopsTheRun) {
  TimedSphere problem;
  problem.cancel_at = 5;
  const SteadyRun r = RunSteady(problem, 2, nullptr, 100, 4);
  EXPECT_TRUE(r.stopped);
  EXPECT_EQ(r.accepted, 5);
  EXPECT_EQ(r.records.size(), 5u);
}

TEST(EvaluateSteady, AFreeWorkerDoesNotWaitForTheSlowest) {
  // Evaluation 2 takes 300 ms, the others at most 2 ms: with a lag of 16,
  // the other three threads go on with the points after it (a generation
  // of 4 would have them wait after 3 points).
  TimedSphere problem;
  problem.slow_at = 2;
  problem.slow_ms = 300;
  const SteadyRun r = RunSteady(problem, 4, nullptr, 100, 16);
  EXPECT_EQ(r.accepted, 30);
  EXPECT_GE(problem.peak.load(), 2);
  EXPECT_GE(problem.started_while_slow.load(), 8);
  // No more than the lag allows: while point 2 is out, points < 2 + 16 can
  // be handed out, and 0 and 1 may start after 2 (17 in all).
  EXPECT_LE(problem.started_while_slow.load(), 17);
}

}  // namespace
}  // namespace petune::tuning
