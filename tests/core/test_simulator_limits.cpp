// The simulator's limits (issue 16): the work limit checked before a run,
// the memory limit (issue 31, item 2),
// the step count of an interval, cancellation inside a run, and the hint
// of a divergence caused by a step too large for the fastest mode.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "petune/core/errors.hpp"
#include "petune/core/internal/eigen_solvers.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"
#include "sanitizer_build.hpp"  // PETUNE_TEST_UNDER_SANITIZER

namespace petune {
namespace {

// Builds a Simulator for `p` and expects a WorkLimitError at `path`;
// returns its message.
std::string ExpectWorkLimit(const Problem& p, const std::string& path) {
  try {
    const Simulator simulator(p);
  } catch (const WorkLimitError& error) {
    EXPECT_EQ(error.path(), path) << error.what();
    return error.what();
  }
  ADD_FAILURE() << "expected a WorkLimitError at " << path;
  return "";
}

// The examples: each would run for ever; each is refused at once,
// naming the parameter, the count and the setting that raises the limit.
TEST(WorkLimit, RefusesEndlessRunsNamingTheParameter) {
  Problem p = PaperExampleProblem();
  p.design.T = 1e-300;
  std::string what = ExpectWorkLimit(p, "design.T");
  EXPECT_NE(what.find("1.5e+301 sampling instants"), std::string::npos) << what;  // 15 s / 1e-300 s
  EXPECT_NE(what.find("step_limit"), std::string::npos) << what;

  p = PaperExampleProblem();
  p.simulation.horizon = 1e300;
  what = ExpectWorkLimit(p, "simulation.horizon");
  EXPECT_NE(what.find("shorten the horizon"), std::string::npos) << what;

  p = PaperExampleProblem();
  p.simulation.max_step = 1e-12;
  p.simulation.horizon = 1;
  what = ExpectWorkLimit(p, "simulation.max_step");
  EXPECT_NE(what.find("1e+12 RK4 steps"), std::string::npos) << what;

  // One follower's sensor period.
  p = PaperExampleProblem();
  p.design.followers[2].Ts = 1e-9;
  what = ExpectWorkLimit(p, "design.followers[2].Ts");
  EXPECT_NE(what.find("Ts.3"), std::string::npos) << what;  // the --set name
}

// Item 3 of the issue: max_step = 1e-300 used to become one step per
// interval (the conversion of 4e298 to an integer overflowed), so this run
// "diverged" exactly as max_step = 0.04 does. Now it is refused.
TEST(WorkLimit, TinyMaxStepIsRefusedNotCoarsened) {
  Problem p = PaperExampleProblem();
  p.design.T = 0.04;
  for (FollowerDesign& f : p.design.followers) f.Ts = 0.04;
  p.simulation.max_step = 1e-300;
  ExpectWorkLimit(p, "simulation.max_step");
}

// The limit is on the steps the run takes: exactly 3000 steps (15 s /
// 0.005 s) pass, one fewer is refused, blaming max_step (T and Ts alone
// would need 1500).
TEST(WorkLimit, BoundaryIsTheStepCount) {
  Problem p = PaperExampleProblem();
  p.simulation.max_step = 0.005;
  p.simulation.step_limit = 3000;
  RunOptions options;
  const SimulationResult r = Simulator(p).Simulate(options);
  EXPECT_EQ(r.status, SimulationStatus::kCompleted);
  EXPECT_EQ(r.trajectories.t.size(), 3001u);  // the steps taken, plus t = 0
  p.simulation.step_limit = 2999;
  const std::string what = ExpectWorkLimit(p, "simulation.max_step");
  EXPECT_NE(what.find("needs 3000 RK4 steps"), std::string::npos) << what;
  // When every period is as fine as max_step, only a shorter horizon helps.
  p.simulation.max_step = 0.01;
  p.simulation.step_limit = 1499;
  ExpectWorkLimit(p, "simulation.horizon");
}

// EstimateWork is a lower bound of the steps actually taken (one
// trajectory sample per step after t = 0), also on a merged grid of
// incommensurate periods, where the run takes more.
TEST(WorkLimit, EstimateIsALowerBoundOfTheStepsTaken) {
  for (const double Ts2 : {0.01, 0.0137, 0.003}) {
    Problem p = PaperExampleProblem();
    p.design.followers[1].Ts = Ts2;
    p.simulation.horizon = 3.0;
    const SimulationWork work = EstimateWork(p);
    const SimulationResult r = Simulate(p);
    ASSERT_EQ(r.status, SimulationStatus::kCompleted);
    const double taken = static_cast<double>(r.trajectories.t.size() - 1);
    EXPECT_LE(work.rk4_steps, taken) << Ts2;
    EXPECT_GE(work.rk4_steps, 0.5 * taken) << Ts2;  // and not a vacuous one
    EXPECT_EQ(work.sampling_instants, std::floor(3.0 / std::min(0.01, Ts2) + 1e-9)) << Ts2;
  }
}

TEST(StepsPerInterval, NeverOverflows) {
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  EXPECT_EQ(StepsPerInterval(0.04, 0.01), 4);
  EXPECT_EQ(StepsPerInterval(0.04, 0.04), 1);
  EXPECT_EQ(StepsPerInterval(0.01, 0.04), 1);
  EXPECT_EQ(StepsPerInterval(0.03, 0.01), 3);  // 0.03 / 0.01 = 2.9999999999999996
  EXPECT_EQ(StepsPerInterval(0.04, 1e-15), 40000000000000);
  // Ratios beyond 2^63: saturated, not one step (the old result).
  EXPECT_EQ(StepsPerInterval(0.04, 1e-21), kMax);
  EXPECT_EQ(StepsPerInterval(0.04, 1e-300), kMax);
  EXPECT_EQ(StepsPerInterval(1e300, 1e-300), kMax);
}

TEST(Validation, StepLimitMustBeAtLeastOne) {
  Problem p = PaperExampleProblem();
  p.simulation.step_limit = 0.5;
  try {
    const Simulator simulator(p);
    ADD_FAILURE() << "step_limit 0.5 accepted";
  } catch (const InputError& error) {
    EXPECT_EQ(error.path(), "simulation.step_limit") << error.what();
  }
}

TEST(Cancel, AFlagSetBeforeTheRunStopsItAtTheStart) {
  const std::atomic<bool> cancel{true};
  RunOptions options;
  options.cancel = &cancel;
  const SimulationResult r = Simulate(PaperExampleProblem(), options);
  EXPECT_EQ(r.status, SimulationStatus::kCancelled);
  EXPECT_EQ(r.end_time, 0.0);
  EXPECT_FALSE(r.converged());
  EXPECT_EQ(r.messages, 0);
}

// Set from another thread while a long run (1e7 steps, many seconds) is
// under way: the run ends early with its own status. Without the check it
// would complete.
TEST(Cancel, AFlagSetDuringTheRunStopsIt) {
  Problem p = PaperExampleProblem();
  p.simulation.horizon = 1e5;
  std::atomic<bool> cancel{false};
  RunOptions options;
  options.record_trajectories = false;
  options.record_event_times = false;
  options.cancel = &cancel;
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    cancel.store(true);
  });
  const SimulationResult r = Simulate(p, options);
  canceller.join();
  EXPECT_EQ(r.status, SimulationStatus::kCancelled);
  EXPECT_GT(r.end_time, 0.0);
  EXPECT_LT(r.end_time, p.simulation.horizon);
  EXPECT_NE(r.message.find("cancelled at t = "), std::string::npos) << r.message;
}

// An unset flag changes nothing, bit for bit.
TEST(Cancel, AnUnsetFlagChangesNothing) {
  const Problem p = PaperExampleProblem();
  const std::atomic<bool> cancel{false};
  RunOptions options;
  options.cancel = &cancel;
  const SimulationResult with = Simulate(p, options);
  const SimulationResult without = Simulate(p);
  EXPECT_EQ(with.status, SimulationStatus::kCompleted);
  EXPECT_EQ(with.channel(Channel::kA).counts, without.channel(Channel::kA).counts);
  EXPECT_EQ(with.channel(Channel::kB).counts, without.channel(Channel::kB).counts);
  EXPECT_EQ(with.convergence_time, without.convergence_time);
  EXPECT_EQ(with.iae, without.iae);
  EXPECT_EQ(with.final_v, without.final_v);
}

// The largest |λ| of the estimator of eq:5, from its Jacobian built column by
// column from the formula itself (R = J Z S − M Z, Z' = −κ (Jᵀ R Sᵀ − Mᵀ R)),
// independent of FindFastestMode's Kronecker form.
double EstimatorRate(const FollowerModel& f, const Eigen::MatrixXd& S, double kappa) {
  const Eigen::Index n = f.n(), m = f.m(), ne = f.ne(), nv = S.rows();
  Eigen::MatrixXd M(n + ne, n + m);
  M << f.A, f.B, f.C, f.D;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n + ne, n + m);
  J.topLeftCorner(n, n).setIdentity();
  const Eigen::Index size = (n + m) * nv;
  Eigen::MatrixXd jacobian(size, size);
  for (Eigen::Index k = 0; k < size; ++k) {
    Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(n + m, nv);
    Z(k % (n + m), k / (n + m)) = 1.0;
    const Eigen::MatrixXd R = J * Z * S - M * Z;
    const Eigen::MatrixXd dZ = -kappa * (J.transpose() * R * S.transpose() - M.transpose() * R);
    jacobian.col(k) = Eigen::Map<const Eigen::VectorXd>(dZ.data(), size);
  }
  return Eigen::EigenSolver<Eigen::MatrixXd>(jacobian, false).eigenvalues().cwiseAbs().maxCoeff();
}

TEST(FastestMode, MatchesTheJacobianOfEachPart) {
  Problem p = PaperExampleProblem();
  p.system.followers[1].A(1, 1) = -400.0;  // a stiff plant
  double expected = 0;
  for (const FollowerModel& f : p.system.followers) {
    expected = std::max(expected, EstimatorRate(f, p.system.leader.S, p.design.kappa));
  }
  const FastestMode mode = FindFastestMode(p);
  EXPECT_NEAR(mode.rate, expected, 1e-9 * expected);
  EXPECT_NE(mode.source.find("follower 2"), std::string::npos) << mode.source;
  // With a tiny κ the plant's own mode (A + B K, u = ω without PETM-C) is the fastest.
  p.design.kappa = 1e-9;
  const FastestMode plant = FindFastestMode(p);
  const FollowerModel& f = p.system.followers[1];
  const double closed_loop =
      Eigen::EigenSolver<Eigen::MatrixXd>(f.A + f.B * p.design.followers[1].K)
          .eigenvalues()
          .cwiseAbs()
          .maxCoeff();
  EXPECT_NEAR(plant.rate, closed_loop, 1e-9 * closed_loop);
  EXPECT_EQ(plant.source, "A + B K of follower 2");
}

// A stiff plant diverges at the default step; the message says the step is
// too large for the fastest mode and what max_step to set, and that setting
// does run. A slow estimator (small κ) leaves the plant the fastest mode
// (|λ| ≈ 400 1/s), so the suggested step is not tiny; a short horizon keeps
// the run cheap (also under the sanitizers).
TEST(DivergenceHint, StiffPlantGetsAnActionableMaxStep) {
  Problem p = PaperExampleProblem();
  p.system.followers[1].A(1, 1) = -400.0;
  p.design.kappa = 1e-3;
  p.simulation.horizon = 0.2;
  const SimulationResult coarse = Simulate(p);
  ASSERT_EQ(coarse.status, SimulationStatus::kDiverged);
  EXPECT_NE(coarse.message.find("too large for the fastest mode"), std::string::npos)
      << coarse.message;
  const std::string marker = "--set max_step=";
  const std::size_t at = coarse.message.find(marker);
  ASSERT_NE(at, std::string::npos) << coarse.message;
  const double suggested = std::stod(coarse.message.substr(at + marker.size()));
  EXPECT_LE(suggested, kRK4SafeRadius / FindFastestMode(p).rate);
  EXPECT_GT(suggested, 0.5 * kRK4SafeRadius / FindFastestMode(p).rate);
  p.simulation.max_step = suggested;
  RunOptions options;
  options.record_trajectories = false;
  const SimulationResult fine = Simulate(p, options);
  EXPECT_EQ(fine.status, SimulationStatus::kCompleted) << fine.message;
  EXPECT_NE(coarse.message.find("A + B K of follower 2"), std::string::npos) << coarse.message;
}

// A design that is unstable diverges at any step: no hint about the step.
TEST(DivergenceHint, NoneWhenTheDesignItselfDiverges) {
  Problem p = PaperExampleProblem();
  for (auto& f : p.design.followers) f.K = (Eigen::MatrixXd(1, 2) << 5, 5).finished();
  const SimulationResult r = Simulate(p);
  ASSERT_EQ(r.status, SimulationStatus::kDiverged);
  EXPECT_EQ(r.message.find("max_step"), std::string::npos) << r.message;
}

// ---------------------------------------------------------------------------
// The memory limit (issue 31, item 2): delays used to have no bound (the
// pools of messages in flight held ceil(delay / period) + 1 slots per link,
// so `--set delay_a=1e6` on the paper's example asked for 24 GB and was
// killed); now a pool holds at most the messages the horizon sends, and a
// run whose estimate exceeds simulation.memory_limit is refused before it
// starts, naming the parameter to blame.

// Builds a Simulator for `p` and runs it with `options`; expects a
// WorkLimitError at `path` (from either) and returns its message.
std::string ExpectMemoryLimit(const Problem& p, const std::string& path,
                              const RunOptions& options = {}) {
  try {
    const Simulator simulator(p);
    simulator.Simulate(options);
  } catch (const WorkLimitError& error) {
    EXPECT_EQ(error.path(), path) << error.what();
    EXPECT_NE(std::string(error.what()).find("--set memory_limit=N"), std::string::npos)
        << error.what();
    return error.what();
  }
  ADD_FAILURE() << "expected a WorkLimitError at " << path;
  return "";
}

RunOptions RecordsNothing() {
  RunOptions options;
  options.record_trajectories = false;
  options.record_event_times = false;
  return options;
}

// A delay longer than the horizon: no message arrives, whatever the delay.
// The pool is as small as for any such delay, and the run is the same.
TEST(MemoryLimit, DelayLongerThanTheHorizonNeedsNoMoreThanTheHorizonSends) {
  Problem p = PaperExampleProblem();
  p.simulation.delay_a = 20;  // > the horizon (15 s)
  const SimulationResult reference = Simulate(p);
  const double reference_bytes = EstimateMemory(p, RecordsNothing()).total();
  for (const double delay : {1e4, 1e6, 1e300}) {
    p.simulation.delay_a = delay;
    const SimulationMemory memory = EstimateMemory(p, RecordsNothing());
    EXPECT_EQ(memory.slots[0], 1502.0) << delay;  // 1500 instants + 1, + 1
    EXPECT_EQ(memory.total(), reference_bytes) << delay;
    EXPECT_LT(memory.total(), 5e6) << delay;
    const SimulationResult r = Simulate(p);
    ASSERT_EQ(r.status, SimulationStatus::kCompleted) << delay;
    for (int c = 0; c < kChannelCount; ++c)
      EXPECT_EQ(r.events[c].times, reference.events[c].times) << delay;
    EXPECT_EQ(r.iae, reference.iae) << delay;
    EXPECT_EQ(r.final_error, reference.final_error) << delay;
  }
}

// Delays that do not fit: refused at once, naming the channel's delay (or
// the horizon when the delay is longer, so that every message stays in
// flight), the bytes and the settings.
TEST(MemoryLimit, RefusesMessagesInFlightNamingTheDelay) {
  Problem p = PaperExampleProblem();
  p.simulation.horizon = 1e6;  // 1e8 RK4 steps: within step_limit
  p.simulation.delay_a = 1e5;
  const auto start = std::chrono::steady_clock::now();
  std::string what = ExpectMemoryLimit(p, "simulation.delay_a", RecordsNothing());
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
  EXPECT_NE(what.find("PETM-A messages in flight"), std::string::npos) << what;
  EXPECT_NE(what.find("slots per link, delay_a 1e+05 s / T 0.01 s"), std::string::npos) << what;
  EXPECT_NE(what.find("use a smaller delay_a"), std::string::npos) << what;
  EXPECT_NE(what.find("4294967296 bytes"), std::string::npos) << what;

  p.simulation.delay_a = 1e7;
  what = ExpectMemoryLimit(p, "simulation.horizon", RecordsNothing());
  EXPECT_NE(what.find("longer than the horizon"), std::string::npos) << what;

  p.simulation.delay_a = 0;
  p.simulation.delay_b = 1e5;
  what = ExpectMemoryLimit(p, "simulation.delay_b", RecordsNothing());
  EXPECT_NE(what.find("PETM-B messages in flight"), std::string::npos) << what;
  EXPECT_NE(what.find("a larger Ts"), std::string::npos) << what;

  p.simulation.delay_b = 0;
  p.design.petm_c = true;
  p.simulation.delay_c = 1e5;
  ExpectMemoryLimit(p, "simulation.delay_c", RecordsNothing());

  // More slots than an int counts, whatever the limit.
  p = PaperExampleProblem();
  p.simulation.horizon = 1e6;
  p.simulation.step_limit = 1e12;
  p.design.T = 1e-4;
  p.simulation.delay_a = 5e5;
  p.simulation.memory_limit = 1e300;
  what = ExpectMemoryLimit(p, "simulation.delay_a", RecordsNothing());
  EXPECT_NE(what.find("more than a pool holds"), std::string::npos) << what;
}

// What a run records counts too: the trajectories of a long horizon are
// refused by Simulate (the constructor checks a run that records nothing).
TEST(MemoryLimit, RefusesTrajectoriesAndEventRecordsNamingTheHorizon) {
  Problem p = PaperExampleProblem();
  p.simulation.horizon = 1e6;    // 1e8 samples of 23 numbers: 18 GB
  const Simulator simulator(p);  // records nothing: fits
  RunOptions options;
  options.record_event_times = false;
  std::string what = ExpectMemoryLimit(p, "simulation.horizon", options);
  EXPECT_NE(what.find("the trajectories take 18.4 GB"), std::string::npos) << what;
  options.record_trajectories = false;
  options.record_event_times = true;
  p.simulation.horizon = 5e6;  // 3 channels x 4 followers x 5e8 instants
  p.simulation.step_limit = 1e9;
  what = ExpectMemoryLimit(p, "simulation.horizon", options);
  EXPECT_NE(what.find("event records take 48 GB"), std::string::npos) << what;
}

// The limit is the estimate: a limit of exactly the estimate runs, one byte
// less is refused; the default is 4 GiB.
TEST(MemoryLimit, BoundaryIsTheEstimate) {
  Problem p = PaperExampleProblem();
  EXPECT_EQ(p.simulation.memory_limit, 4294967296.0);
  p.simulation.delay_a = 5;  // 4 links x 501 slots: the largest part
  const RunOptions options = RecordsNothing();
  const double bytes = EstimateMemory(p, options).total();
  p.simulation.memory_limit = bytes;
  EXPECT_EQ(Simulator(p).Simulate(options).status, SimulationStatus::kCompleted);
  p.simulation.memory_limit = bytes - 1;
  ExpectMemoryLimit(p, "simulation.delay_a", options);
}

TEST(Validation, MemoryLimitMustBeAtLeastOne) {
  Problem p = PaperExampleProblem();
  p.simulation.memory_limit = 0.5;
  try {
    const Simulator simulator(p);
    ADD_FAILURE() << "memory_limit 0.5 accepted";
  } catch (const InputError& error) {
    EXPECT_EQ(error.path(), "simulation.memory_limit") << error.what();
  }
}

#if !defined(PETUNE_TEST_UNDER_SANITIZER)
// The peak resident memory a simulator, its context and a run of `p` add,
// measured in a child process (getrusage's ru_maxrss, before and after), in
// bytes; -1 on failure.
double MeasuredPeakBytes(const Problem& p, const RunOptions& options) {
  int fds[2];
  if (pipe(fds) != 0) return -1;
  const pid_t child = fork();
  if (child == 0) {
    close(fds[0]);
    rusage before{}, after{};
    getrusage(RUSAGE_SELF, &before);
    {
      const Simulator simulator(p);
      auto context = simulator.CreateContext();
      const SimulationResult r = simulator.Simulate(*context, options);
      getrusage(RUSAGE_SELF, &after);
    }
    const double bytes = 1024.0 * static_cast<double>(after.ru_maxrss - before.ru_maxrss);
    const ssize_t written = write(fds[1], &bytes, sizeof bytes);
    _exit(written == sizeof bytes ? 0 : 1);
  }
  close(fds[1]);
  double bytes = -1;
  if (read(fds[0], &bytes, sizeof bytes) != sizeof bytes) bytes = -1;
  close(fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  return bytes;
}

// The estimate is an upper bound of what a run really takes, and not a
// loose one, where the pools or the trajectories dominate.
TEST(MemoryLimit, EstimateBoundsTheMeasuredPeak) {
  struct Case {
    const char* name;
    Problem problem;
    RunOptions options;
  };
  std::vector<Case> cases;
  {
    // PETM-A pools of 100 001 slots on each of 4 links (run cancelled at the
    // start: the pools are all allocated by then).
    Problem p = PaperExampleProblem();
    p.design.T = 1e-5;
    p.simulation.delay_a = 1;
    cases.push_back({"delay_a", p, RecordsNothing()});
    p = PaperExampleProblem();
    for (FollowerDesign& f : p.design.followers) f.Ts = 1e-5;
    p.simulation.delay_b = 1;
    cases.push_back({"delay_b", p, RecordsNothing()});
  }
  {
    // 300 000 trajectory samples (and the event records).
    Problem p = PaperExampleProblem();
    p.simulation.horizon = 3000;
    cases.push_back({"trajectories", p, RunOptions{}});
  }
  const std::atomic<bool> cancel{true};
  for (Case& c : cases) {
    if (c.options.record_trajectories == false) c.options.cancel = &cancel;
    const double estimate = EstimateMemory(c.problem, c.options).total();
    const double measured = MeasuredPeakBytes(c.problem, c.options);
    ASSERT_GT(measured, 2e7) << c.name;  // large enough to measure
    EXPECT_GE(estimate, measured) << c.name;
    EXPECT_LE(estimate, 2.5 * measured) << c.name;
    std::printf("%s: estimate %.0f bytes, measured %.0f\n", c.name, estimate, measured);
  }
}
#endif

}  // namespace
}  // namespace petune
