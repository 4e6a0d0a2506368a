// Simulator tests against independent truth: closed-form regulator solutions,
// the numbers of an independent implementation of docs/design.md and of the
// paper, invariants of the trigger logic, and a 4x finer step.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <thread>

#include "petune/core/internal/eigen_solvers.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"

namespace petune {
namespace {

// Global allocation counter (for the no-allocation-in-the-loop test).
std::atomic<long> g_allocations{0};

}  // namespace
}  // namespace petune

// Replacing the global operator new/delete pair with malloc/free is what the
// standard allows; GCC cannot see that the pair matches.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  petune::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace petune {
namespace {

std::vector<int> Counts(const SimulationResult& r, Channel c) { return r.channel(c).counts; }

TEST(PaperExample, DefaultDesignMatchesIndependentImplementation) {
  // docs/design.md / issue: an independent implementation gives PETM-A 17 23 23 43,
  // PETM-B 27 26 19 21 and a convergence time (tol 0.02) of 4.58 s.
  const SimulationResult r = Simulate(PaperExampleProblem());
  ASSERT_EQ(r.status, SimulationStatus::kCompleted);
  EXPECT_EQ(Counts(r, Channel::kA), (std::vector<int>{17, 23, 23, 43}));
  EXPECT_EQ(Counts(r, Channel::kB), (std::vector<int>{27, 26, 19, 21}));
  EXPECT_EQ(Counts(r, Channel::kC), (std::vector<int>{0, 0, 0, 0}));
  ASSERT_TRUE(r.converged());
  EXPECT_NEAR(r.convergence_time, 4.58, 0.005);
  // Messages as the paper's Table 1 counts them: follower 1 broadcasts to 2
  // and 3, followers 2 and 3 to 4, follower 4 to nobody; plus PETM-B.
  EXPECT_EQ(r.messages, 17 * 2 + 23 + 23 + 0 + (27 + 26 + 19 + 21));
}

TEST(PaperExample, TableThreeSigmaRhoZero) {
  // Table 3: 971 PETM-B triggers at σ = ρ = 0 (independent: 971 971 972 971).
  Problem p = PaperExampleProblem();
  for (auto& f : p.design.followers) f.sigma = f.rho = 0.0;
  const SimulationResult r = Simulate(p);
  const std::vector<int> expected{971, 971, 972, 971};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(Counts(r, Channel::kB)[i], expected[i], 2) << i;
}

TEST(PaperExample, EstimatorsConvergeToLeaderAndRegulatorSolution) {
  const Problem p = PaperExampleProblem();
  const SimulationResult r = Simulate(p);
  const Eigen::MatrixXd& S = p.system.leader.S;
  // Closed form of eq:4-1 for A = [0 1; 0 δ], B = [0; 1], C = [1 0], F = [−1 0]:
  // C X = −F gives X's first row [1 0]; X S = A X + B U then gives X = I and
  // U = [−1, −δ].
  const double delta[4] = {-0.3, -0.4, -0.5, -0.4};
  for (int i = 0; i < 4; ++i) {
    const InitialEstimates& est = r.final_estimates[i];
    EXPECT_LT((est.S_hat - S).norm(), 1e-6) << "Ŝ_" << i + 1;
    EXPECT_LT((est.v_hat - r.final_v).norm(), 1e-4) << "v̂_" << i + 1;
    EXPECT_LT((est.X_hat - Eigen::MatrixXd::Identity(2, 2)).norm(), 1e-3) << "X̂_" << i + 1;
    const Eigen::RowVector2d U(-1.0, -delta[i]);
    EXPECT_LT((est.U_hat - U).norm(), 1e-3) << "Û_" << i + 1;
  }
  EXPECT_LT(r.final_error, 1e-4);
  EXPECT_LT(r.trajectories.e_norm[3].tail(10).maxCoeff(), 1e-4);
}

TEST(Numerics, DefaultStepAgreesWithFourTimesFinerStep) {
  Problem p = PaperExampleProblem();
  const SimulationResult coarse = Simulate(p);
  p.simulation.max_step /= 4.0;
  const SimulationResult fine = Simulate(p);
  for (Channel c : {Channel::kA, Channel::kB}) {
    EXPECT_EQ(Counts(coarse, c), Counts(fine, c)) << ChannelName(c);
    EXPECT_EQ(coarse.channel(c).times, fine.channel(c).times) << ChannelName(c);
  }
  // Compare ‖e_i‖ at the coarse samples (every 4th fine sample).
  ASSERT_EQ(4 * (coarse.trajectories.t.size() - 1), fine.trajectories.t.size() - 1);
  double worst = 0.0;
  for (int i = 0; i < 4; ++i) {
    for (size_t k = 0; k < coarse.trajectories.t.size(); ++k) {
      ASSERT_DOUBLE_EQ(coarse.trajectories.t[k], fine.trajectories.t[4 * k]);
      const Eigen::VectorXd d = coarse.trajectories.e[i].col(k) - fine.trajectories.e[i].col(4 * k);
      worst = std::max(worst, d.norm());
    }
  }
  EXPECT_LT(worst, 1e-6);
  // The convergence time is interpolated between samples: step-independent.
  EXPECT_NEAR(coarse.convergence_time, fine.convergence_time, 1e-3);
}

TEST(Numerics, FixedSizeKernelsMatchDynamicKernels) {
  Problem p = PaperExampleProblem();
  p.design.petm_c = true;
  for (auto& f : p.design.followers) f.iota_psi_bar = f.iota_omega_bar = 0.001;
  const SimulationResult fast = Simulator(p, KernelPath::kPerFollower).Simulate();
  const SimulationResult dynamic = Simulator(p, KernelPath::kDynamic).Simulate();
  for (Channel c : {Channel::kA, Channel::kB, Channel::kC}) {
    EXPECT_EQ(fast.channel(c).times, dynamic.channel(c).times);
  }
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT((fast.trajectories.e[i] - dynamic.trajectories.e[i]).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Triggers, ZeroThresholdsTriggerAtEverySamplingInstant) {
  // The periodic limit: with ι = 0 every check fires, so each channel counts
  // horizon / period triggers (t = 0 excluded, t = horizon included). Over
  // long horizons Ŝ_i eventually equals S to the last bit and stops moving,
  // so the horizon stays short of that.
  Problem p = PaperExampleProblem();
  p.simulation.horizon = 4.0;
  p.design.petm_c = true;
  p.design.T = 0.02;
  for (auto& f : p.design.followers) {
    f.iota_S = f.iota_v = f.iota_psi = f.iota_omega = 0.0;
    f.Ts = 0.01;
  }
  const SimulationResult r = Simulate(p);
  // PETM-A fires whenever Ŝ_i or v̂_i moved, except where nothing reached the
  // follower yet: all estimates start at zero, so followers 2 and 3 (fed by
  // 1) are still at rest at t = 0.02 and follower 4 (fed by 2, 3) until 0.04.
  EXPECT_EQ(Counts(r, Channel::kA), (std::vector<int>{200, 199, 199, 198}));
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(Counts(r, Channel::kB)[i], 400) << i;  // 4 / 0.01
    EXPECT_EQ(Counts(r, Channel::kC)[i], 400) << i;
    EXPECT_DOUBLE_EQ(r.channel(Channel::kA).times[i].back(), 4.0);
  }
  EXPECT_NEAR(r.channel(Channel::kA).min_inter_event, 0.02, 1e-12);
  EXPECT_NEAR(r.channel(Channel::kB).min_inter_event, 0.01, 1e-12);
}

TEST(Triggers, AndRuleNeedsBothConditions) {
  // "and" can only fire when "or" would: it triggers less on the same example.
  Problem p = PaperExampleProblem();
  const SimulationResult with_or = Simulate(p);
  p.simulation.trigger_rule = TriggerRule::kAnd;
  const SimulationResult with_and = Simulate(p);
  EXPECT_LT(with_and.channel(Channel::kA).total(), with_or.channel(Channel::kA).total());
  EXPECT_GT(with_and.channel(Channel::kA).total(), 0);
}

TEST(Triggers, OutputBasedPetmBEqualsPsiWhenPsiIsMinusOutput) {
  // With σ = ρ = 0 (and Fm = 0 in the paper) ψ_i = −y_mi, so Appendix E's
  // output-based PETM-B (eq:17-2-2) must make exactly the same decisions.
  Problem p = PaperExampleProblem();
  for (auto& f : p.design.followers) f.sigma = f.rho = 0.0;
  const SimulationResult psi = Simulate(p);
  p.simulation.petm_b_signal = PetmBSignal::kOutput;
  const SimulationResult output = Simulate(p);
  EXPECT_EQ(psi.channel(Channel::kB).times, output.channel(Channel::kB).times);
  // With σ = ρ = 1, ψ ≈ −e tends to zero while y_mi keeps oscillating:
  // monitoring y_mi triggers far more often.
  Problem q = PaperExampleProblem();
  q.simulation.petm_b_signal = PetmBSignal::kOutput;
  EXPECT_GT(Simulate(q).channel(Channel::kB).total(),
            3 * Simulate(PaperExampleProblem()).channel(Channel::kB).total());
}

TEST(Triggers, NonCommensuratePeriodsUseTheMergedGrid) {
  Problem p = PaperExampleProblem();
  p.design.T = 0.01;
  p.design.followers[0].Ts = 0.013;
  p.design.followers[1].Ts = 0.007;
  p.design.followers[2].Ts = 0.011;
  p.design.followers[3].Ts = 0.0095;
  p.design.followers[0].iota_psi = 0.0;  // follower 1 samples-and-sends every 𝒯^1
  const SimulationResult r = Simulate(p);
  ASSERT_EQ(r.status, SimulationStatus::kCompleted);
  EXPECT_TRUE(r.converged());
  EXPECT_EQ(Counts(r, Channel::kB)[0], static_cast<int>(std::floor(15.0 / 0.013)));
  for (int i = 0; i < 4; ++i) {
    const double Ts = p.design.followers[i].Ts;
    for (double t : r.channel(Channel::kB).times[i]) {
      EXPECT_NEAR(t / Ts, std::round(t / Ts), 1e-6) << "follower " << i + 1 << " t " << t;
    }
    for (double t : r.channel(Channel::kA).times[i]) {
      EXPECT_NEAR(t / 0.01, std::round(t / 0.01), 1e-6);
    }
  }
  // Same decisions with a 4x finer step.
  p.simulation.max_step /= 4;
  const SimulationResult fine = Simulate(p);
  EXPECT_EQ(Counts(r, Channel::kA), Counts(fine, Channel::kA));
  EXPECT_EQ(Counts(r, Channel::kB), Counts(fine, Channel::kB));
}

// A follower with 3 states and 2 inputs among the paper's 2-state ones.
Problem HeterogeneousProblem() {
  Problem p = PaperExampleProblem();
  FollowerModel f;
  // Two decoupled parts: a double integrator driven by u1 and a stable
  // first-order state driven by u2; the regulated output is the first state.
  f.A = (Eigen::MatrixXd(3, 3) << 0, 1, 0, 0, -0.2, 0.5, 0, 0, -1).finished();
  f.B = (Eigen::MatrixXd(3, 2) << 0, 0, 1, 0, 0, 1).finished();
  f.C = (Eigen::MatrixXd(1, 3) << 1, 0, 0).finished();
  f.D = Eigen::MatrixXd::Zero(1, 2);
  f.E = Eigen::MatrixXd::Zero(3, 2);
  f.F = (Eigen::MatrixXd(1, 2) << -1, 0).finished();
  f.Cm = f.C;
  f.Dm = Eigen::MatrixXd::Zero(1, 2);
  f.Fm = Eigen::MatrixXd::Zero(1, 2);
  f.x0 = (Eigen::VectorXd(3) << 0.3, -0.2, 0.1).finished();
  p.system.followers[1] = f;
  FollowerDesign& d = p.design.followers[1];
  d.K = (Eigen::MatrixXd(2, 3) << -4, -4, 0, 0, 0, -2).finished();
  d.L = (Eigen::MatrixXd(3, 1) << -6, -10, 0).finished();
  return p;
}

TEST(Heterogeneous, ThreeStateTwoInputFollowerConverges) {
  const Problem p = HeterogeneousProblem();
  // Sanity of the hand-picked gains: A + B K and A + L Cm Hurwitz.
  const FollowerModel& f = p.system.followers[1];
  const FollowerDesign& d = p.design.followers[1];
  EXPECT_LT(Eigen::MatrixXd(f.A + f.B * d.K).eigenvalues().real().maxCoeff(), 0.0);
  EXPECT_LT(Eigen::MatrixXd(f.A + d.L * f.Cm).eigenvalues().real().maxCoeff(), 0.0);
  const SimulationResult r = Simulate(p);
  ASSERT_EQ(r.status, SimulationStatus::kCompleted);
  EXPECT_TRUE(r.converged());
  EXPECT_LT(r.final_error, 1e-3);
  // The regulator equations are satisfied by the adaptive solution.
  const InitialEstimates& est = r.final_estimates[1];
  const Eigen::MatrixXd& S = p.system.leader.S;
  EXPECT_LT((est.X_hat * S - f.A * est.X_hat - f.B * est.U_hat - f.E).norm(), 1e-3);
  EXPECT_LT((f.C * est.X_hat + f.D * est.U_hat + f.F).norm(), 1e-3);
  // Dynamic and fixed-size kernels agree on the mixed system too.
  const SimulationResult dynamic = Simulator(p, KernelPath::kDynamic).Simulate();
  EXPECT_EQ(r.channel(Channel::kB).times, dynamic.channel(Channel::kB).times);
}

TEST(Graph, UnreachedFollowerIsSimulatedAndNeverConverges) {
  Problem p = PaperExampleProblem();
  p.system.graph.edges = {{1, 2}, {1, 3}};  // follower 4 hears nobody
  const SimulationResult r = Simulate(p);
  ASSERT_EQ(r.status, SimulationStatus::kCompleted);
  EXPECT_FALSE(r.converged());
  // Follower 4's leader estimate never moves from its zero initial value.
  EXPECT_EQ(r.final_estimates[3].S_hat.norm(), 0.0);
  EXPECT_LT(std::abs(r.final_estimates[0].S_hat.norm() - std::sqrt(2.0)), 1e-6);
  EXPECT_GT(r.final_error, 0.1);
}

TEST(Robustness, AContextServesOnlyTheSimulatorThatMadeIt) {
  // A context holds pointers into its simulator (the lane groups' constants).
  const Simulator a(PaperExampleProblem());
  const Simulator b(PaperExampleProblem());
  auto context = a.CreateContext();
  EXPECT_THROW(b.Simulate(*context), std::invalid_argument);
  EXPECT_EQ(a.Simulate(*context).messages, a.Simulate().messages);
}

TEST(Robustness, DivergenceIsAStatusNotACrash) {
  Problem p = PaperExampleProblem();
  for (auto& f : p.design.followers) f.K = (Eigen::MatrixXd(1, 2) << 5, 5).finished();
  const SimulationResult r = Simulate(p);
  EXPECT_EQ(r.status, SimulationStatus::kDiverged);
  EXPECT_FALSE(r.converged());
  EXPECT_LT(r.end_time, 15.0);
  EXPECT_FALSE(r.message.empty());
}

TEST(RoundOff, TinyThresholdsAreReported) {
  // Table 1, third row: ι = 0.5, γ = 2.5 falls below round-off near 13 s.
  Problem p = PaperExampleProblem();
  for (auto& f : p.design.followers) {
    f.iota_S = f.iota_v = 0.5;
    f.gamma_S = f.gamma_v = 2.5;
  }
  const SimulationResult r = Simulate(p);
  bool found = false;
  for (const RoundOffWarning& w : r.warnings) {
    if (w.channel != Channel::kA) continue;
    found = true;
    EXPECT_GT(w.time, 10.0);
    EXPECT_LT(w.threshold, w.noise);
    EXPECT_NE(w.Message().find("PETM-A"), std::string::npos);
  }
  EXPECT_TRUE(found);
  EXPECT_TRUE(Simulate(PaperExampleProblem()).warnings.empty());
}

TEST(RoundOff, PetmAFloorsSilenceTheWarningAndBoundTheTriggers) {
  // Table 1's third row again, with the floors the warning now suggests.
  Problem p = PaperExampleProblem();
  for (auto& f : p.design.followers) {
    f.iota_S = f.iota_v = 0.5;
    f.gamma_S = f.gamma_v = 2.5;
  }
  const SimulationResult bare = Simulate(p);
  bool names_the_floor = false;
  for (const RoundOffWarning& w : bare.warnings)
    if (w.channel == Channel::kA) names_the_floor = w.Message().find("iota_S_bar") != std::string::npos;
  EXPECT_TRUE(names_the_floor);
  for (auto& f : p.design.followers) f.iota_S_bar = f.iota_v_bar = 1e-6;
  const SimulationResult floored = Simulate(p);
  for (const RoundOffWarning& w : floored.warnings) EXPECT_NE(w.channel, Channel::kA) << w.Message();
  EXPECT_LT(floored.channel(Channel::kA).total(), bare.channel(Channel::kA).total());
  // A floor above every distance: no broadcast after t = 0; a zero floor: the paper's run.
  for (auto& f : p.design.followers) f.iota_S_bar = f.iota_v_bar = 1e6;
  EXPECT_EQ(Simulate(p).channel(Channel::kA).total(), 0);
  for (auto& f : p.design.followers) f.iota_S_bar = f.iota_v_bar = 0.0;
  EXPECT_EQ(Simulate(p).channel(Channel::kA).times, bare.channel(Channel::kA).times);
}

TEST(Architecture, OneSimulatorManyThreads) {
  Problem p = PaperExampleProblem();
  p.design.petm_c = true;
  const Simulator simulator(p);
  const SimulationResult serial = simulator.Simulate();
  std::vector<SimulationResult> results(4);
  std::vector<std::thread> threads;
  for (int k = 0; k < 4; ++k) {
    threads.emplace_back([&, k] {
      auto context = simulator.CreateContext();
      results[k] = simulator.Simulate(*context);
      results[k] = simulator.Simulate(*context);  // contexts are reusable
    });
  }
  for (auto& t : threads) t.join();
  for (const auto& r : results) {
    for (Channel c : {Channel::kA, Channel::kB, Channel::kC}) {
      EXPECT_EQ(r.channel(c).times, serial.channel(c).times);
    }
    EXPECT_EQ(r.iae, serial.iae);
  }
}

TEST(Architecture, NoHeapAllocationInTheIntegrationLoop) {
  // Allocations happen while sizing the result; the loop itself must not
  // allocate, so doubling the horizon must not change the count.
  // The last case: every loss and delay on (per-link copies, messages in
  // flight, lost times recorded).
  for (int variant : {0, 1, 2}) {
    const bool petm_c = variant > 0;
    long counts[2];
    for (int k = 0; k < 2; ++k) {
      Problem p = PaperExampleProblem();
      p.design.petm_c = petm_c;
      p.simulation.horizon = 15.0 * (k + 1);
      if (variant == 2) {
        p.simulation.loss_a = p.simulation.loss_b = p.simulation.loss_c = 0.2;
        p.simulation.delay_a = 0.03;
        p.simulation.delay_b = p.simulation.delay_c = 0.02;
        p.simulation.delay_distribution = DelayDistribution::kUniform;
      }
      const Simulator simulator(p);
      auto context = simulator.CreateContext();
      const long before = g_allocations.load();
      const SimulationResult r = simulator.Simulate(*context);
      counts[k] = g_allocations.load() - before;
      EXPECT_GT(r.channel(Channel::kB).total(), 0);
    }
    EXPECT_EQ(counts[0], counts[1]) << "variant " << variant;
  }
}

TEST(Validation, SimulatorRejectsInvalidProblems) {
  Problem p = PaperExampleProblem();
  p.design.T = -1.0;
  EXPECT_THROW(Simulator{p}, InputError);
}

// The scope (tuning's pruning): the exit instants are found independently
// from a full recorded run (its event times and error trajectories), and a
// run stopped there has exactly the full run's counts up to that instant.
TEST(Scope, MessageLimitExitsWhereTheCumulativeCountPassesIt) {
  const Problem p = PaperExampleProblem();
  const SimulationResult full = Simulate(p);
  ASSERT_EQ(full.messages, 173);
  std::vector<int> out_degree(4, 0);
  for (const auto& e : p.system.graph.edges) ++out_degree[e[0] - 1];
  std::vector<std::pair<double, int>> sends;  // (time, messages)
  for (int ch = 0; ch < 3; ++ch)
    for (int i = 0; i < 4; ++i)
      for (double t : full.events[ch].times[i]) sends.push_back({t, ch == 0 ? out_degree[i] : 1});
  std::sort(sends.begin(), sends.end());
  const int limit = 100;
  int sum = 0;
  double expected = -1;
  for (std::size_t k = 0; k < sends.size() && expected < 0; ++k) {
    sum += sends[k].second;
    // All sends at one instant count together.
    if (sum > limit && (k + 1 == sends.size() || sends[k + 1].first != sends[k].first))
      expected = sends[k].first;
  }
  ASSERT_GT(expected, 0);
  RunOptions scoped;
  scoped.message_limit = limit;
  const SimulationResult detected = Simulate(p, scoped);
  EXPECT_EQ(detected.status, SimulationStatus::kCompleted);  // detected, not stopped
  EXPECT_EQ(detected.scope_exit.reason, ScopeExitReason::kMessages);
  EXPECT_EQ(detected.scope_exit.time, expected);
  EXPECT_EQ(detected.messages, full.messages);
  scoped.stop_out_of_scope = true;
  const SimulationResult stopped = Simulate(p, scoped);
  EXPECT_EQ(stopped.status, SimulationStatus::kStopped);
  EXPECT_EQ(stopped.end_time, expected);
  EXPECT_EQ(stopped.scope_exit.time, expected);
  EXPECT_EQ(stopped.scope_exit.messages, stopped.messages);
  EXPECT_GT(stopped.messages, limit);
  for (int ch = 0; ch < 3; ++ch)
    for (int i = 0; i < 4; ++i) {
      const auto& times = full.events[ch].times[i];
      const auto upto =
          std::count_if(times.begin(), times.end(), [&](double t) { return t <= expected; });
      EXPECT_EQ(stopped.events[ch].counts[i], upto) << ch << " " << i;
    }
}

TEST(Scope, ConvergenceDeadlineExitsAtTheFirstLateStepAboveTol) {
  const Problem p = PaperExampleProblem();
  const SimulationResult full = Simulate(p);
  ASSERT_NEAR(full.convergence_time, 4.582, 1e-3);
  const double tol = p.simulation.convergence_tol;
  const double deadline = 3.0;
  double expected = -1;
  const Trajectories& tr = full.trajectories;
  for (std::size_t k = 0; k < tr.t.size() && expected < 0; ++k) {
    double max_e = 0;
    for (const auto& en : tr.e_norm) max_e = std::max(max_e, en[static_cast<Eigen::Index>(k)]);
    if (tr.t[k] > deadline && max_e >= tol) expected = tr.t[k];
  }
  ASSERT_GT(expected, deadline);
  RunOptions scoped;
  scoped.convergence_deadline = deadline;
  scoped.stop_out_of_scope = true;
  const SimulationResult stopped = Simulate(p, scoped);
  EXPECT_EQ(stopped.status, SimulationStatus::kStopped);
  EXPECT_EQ(stopped.scope_exit.reason, ScopeExitReason::kConvergence);
  EXPECT_EQ(stopped.scope_exit.time, expected);
  // A deadline after the convergence time: in scope, identical to the full run.
  scoped.convergence_deadline = 5.0;
  const SimulationResult in_scope = Simulate(p, scoped);
  EXPECT_FALSE(in_scope.scope_exit.out());
  EXPECT_EQ(in_scope.convergence_time, full.convergence_time);
  EXPECT_EQ(in_scope.messages, full.messages);
}

}  // namespace
}  // namespace petune
