// PETM-A message loss per link and transmission delays (issue 15): off is
// the paper's run exactly; with them on, the distributed observer (eq:5-1-1,
// eq:6-1, eq:7-2-1) and PETM-A (eq:26) are checked against a separate,
// deliberately plain integrator of that subsystem written here (it does not
// depend on the plants, x̂_i or the regulator estimate, so it is autonomous):
// a delay of one period delivers the message sent at t_k at t_{k+1}, a lost
// delivery leaves the receiver's copy as it was.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <set>
#include <vector>

#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"
#include "same_run.hpp"

namespace petune {
namespace {

using Eigen::Index;
using Eigen::Map;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// Event times always recorded (test_noise_loss.cpp's RunOnce records them only
// with the trajectories; the two files are one unity batch of test_simulator).
SimulationResult RunWithEventTimes(const Problem& p, bool trajectories = false) {
  return Simulate(p, RunOptions{trajectories, true});
}

// The paper's example on a chain leader -> 1 -> 2 -> 3 -> 4: every sender has
// one receiver, so a lost message's time names its link.
Problem Chain() {
  Problem p = PaperExampleProblem();
  p.system.graph.edges = {{1, 2}, {2, 3}, {3, 4}};
  return p;
}

// The observer subsystem of `p` (zero initial estimates, T = max_step: one
// RK4 step per period, PETM-A's "or" rule) with PETM-A messages delivered
// `delay_periods` periods after they are sent, and the deliveries of
// follower j's broadcasts at the times in lost[j] dropped. Plain code, one
// packed vector: v, then per follower Ŝ_i, v̂_i, v̄_i, then per link the
// receiver's copy of v̄_j and the messages in flight, each with its own v̄_j.
struct Reference {
  std::vector<std::vector<double>> broadcasts;  // per follower, t > 0
  std::vector<MatrixXd> S_hat;
  std::vector<VectorXd> v_hat;
};

Reference Observe(const Problem& p, int delay_periods, const std::vector<std::set<double>>& lost) {
  const MatrixXd& S = p.system.leader.S;
  const Index nv = S.rows();
  const int N = p.system.N();
  const double T = p.design.T, mu1 = p.design.mu1, mu2 = p.design.mu2;
  struct Edge {
    int from, to;
  };
  std::vector<Edge> edges;
  for (const auto& e : p.system.graph.edges) edges.push_back({e[0] - 1, e[1] - 1});
  std::vector<double> a0(N, 0.0);
  for (int i : p.system.graph.leader_to) a0[i - 1] = 1.0;
  std::vector<double> degree = a0;
  for (const Edge& e : edges) degree[e.to] += 1.0;
  const int slots = delay_periods + 1;  // messages in flight per link
  const Index block = nv * nv + 2 * nv;
  const auto Sh = [&](Index i) { return nv + i * block; };
  const auto vh = [&](Index i) { return nv + i * block + nv * nv; };
  const auto vb = [&](Index i) { return nv + i * block + nv * nv + nv; };
  const Index links_at = nv + N * block;
  const auto copy = [&](Index e) { return links_at + e * nv * (1 + slots); };
  const auto slot = [&](Index e, int k) { return copy(e) + nv * (1 + k); };
  VectorXd x = VectorXd::Zero(links_at + static_cast<Index>(edges.size()) * nv * (1 + slots));
  x.head(nv) = p.system.leader.v0;
  // Held values: Ŝ_i(t̄_i) per follower, per link the copy's Ŝ_j and the
  // messages in flight (Ŝ_j, instant of arrival; -1 = free slot).
  std::vector<MatrixXd> S_b(N, MatrixXd::Zero(nv, nv));
  std::vector<MatrixXd> S_copy(edges.size(), MatrixXd::Zero(nv, nv));
  std::vector<std::vector<MatrixXd>> S_flight(edges.size(),
                                              std::vector<MatrixXd>(slots, MatrixXd::Zero(nv, nv)));
  std::vector<std::vector<long>> arrives(edges.size(), std::vector<long>(slots, -1));
  const auto f = [&](const VectorXd& z) {
    VectorXd d = VectorXd::Zero(z.size());
    d.head(nv) = S * z.head(nv);
    for (int i = 0; i < N; ++i) {
      MatrixXd dS = a0[i] * S - degree[i] * S_b[i];
      VectorXd coupling = a0[i] * z.head(nv) - degree[i] * z.segment(vb(i), nv);
      for (size_t e = 0; e < edges.size(); ++e) {
        if (edges[e].to != i) continue;
        dS += S_copy[e];
        coupling += z.segment(copy(e), nv);
      }
      Map<MatrixXd>(d.data() + Sh(i), nv, nv) = mu1 * dS;
      d.segment(vh(i), nv) = S_b[i] * z.segment(vh(i), nv) + mu2 * coupling;
      d.segment(vb(i), nv) = S_b[i] * z.segment(vb(i), nv);
    }
    for (size_t e = 0; e < edges.size(); ++e) {
      d.segment(copy(e), nv) = S_copy[e] * z.segment(copy(e), nv);
      for (int k = 0; k < slots; ++k)
        if (arrives[e][k] >= 0)
          d.segment(slot(e, k), nv) = S_flight[e][k] * z.segment(slot(e, k), nv);
    }
    return d;
  };
  Reference ref;
  ref.broadcasts.resize(N);
  const long instants = std::lround(p.simulation.horizon / T);
  for (long k = 1; k <= instants; ++k) {
    const VectorXd k1 = f(x), k2 = f(x + 0.5 * T * k1), k3 = f(x + 0.5 * T * k2),
                   k4 = f(x + T * k3);
    x += T / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    const double t = static_cast<double>(k) * T;
    std::vector<bool> fire(N);
    for (int i = 0; i < N; ++i) {
      const FollowerDesign& d = p.design.followers[i];
      const double dS = (Map<const MatrixXd>(x.data() + Sh(i), nv, nv) - S_b[i]).norm();
      const double dv = (x.segment(vh(i), nv) - x.segment(vb(i), nv)).norm();
      fire[i] =
          dS > d.iota_S * std::exp(-d.gamma_S * t) || dv > d.iota_v * std::exp(-d.gamma_v * t);
    }
    for (int i = 0; i < N; ++i) {
      if (!fire[i]) continue;
      ref.broadcasts[i].push_back(t);
      S_b[i] = Map<const MatrixXd>(x.data() + Sh(i), nv, nv);
      x.segment(vb(i), nv) = x.segment(vh(i), nv);
      for (size_t e = 0; e < edges.size(); ++e) {
        if (edges[e].from != i || lost[i].count(t) > 0) continue;
        int free = 0;
        while (arrives[e][free] >= 0) ++free;
        arrives[e][free] = k + delay_periods;
        S_flight[e][free] = S_b[i];
        x.segment(slot(e, free), nv) = x.segment(vh(i), nv);
      }
    }
    // Arrivals at this instant (constant delay: one per link at most).
    for (size_t e = 0; e < edges.size(); ++e) {
      for (int s = 0; s < slots; ++s) {
        if (arrives[e][s] != k) continue;
        arrives[e][s] = -1;
        S_copy[e] = S_flight[e][s];
        x.segment(copy(e), nv) = x.segment(slot(e, s), nv);
      }
    }
  }
  for (int i = 0; i < N; ++i) {
    ref.S_hat.push_back(Map<const MatrixXd>(x.data() + Sh(i), nv, nv));
    ref.v_hat.push_back(x.segment(vh(i), nv));
  }
  return ref;
}

// Largest difference of the final Ŝ_i, v̂_i between a run and the reference.
double Distance(const SimulationResult& r, const Reference& ref) {
  double d = 0;
  for (size_t i = 0; i < ref.S_hat.size(); ++i) {
    d = std::max(d, (r.final_estimates[i].S_hat - ref.S_hat[i]).cwiseAbs().maxCoeff());
    d = std::max(d, (r.final_estimates[i].v_hat - ref.v_hat[i]).cwiseAbs().maxCoeff());
  }
  return d;
}

std::vector<std::set<double>> NoneLost(int N) { return std::vector<std::set<double>>(N); }

TEST(DelayAndLossA, OffIsThePapersRunExactly) {
  for (bool petm_c : {false, true}) {
    Problem p = PaperExampleProblem();
    p.design.petm_c = petm_c;
    p.simulation.loss_b = 0.2;  // the paths of the existing losses, too
    const SimulationResult nominal = RunWithEventTimes(p, true);
    Problem q = p;
    q.simulation.loss_a = 0.0;
    q.simulation.delay_a = q.simulation.delay_b = q.simulation.delay_c = 0.0;
    q.simulation.delay_distribution = DelayDistribution::kUniform;
    q.simulation.delay_seed = 77;
    ExpectSameRun(RunWithEventTimes(q, true), nominal);
  }
  EXPECT_EQ(RunWithEventTimes(PaperExampleProblem()).messages, 173);
}

// The reference itself reproduces the simulator's nominal observer.
TEST(DelayAndLossA, TheReferenceReproducesTheNominalObserver) {
  const Problem p = PaperExampleProblem();
  const Reference ref = Observe(p, 0, NoneLost(4));
  const SimulationResult r = RunWithEventTimes(p);
  EXPECT_EQ(r.channel(Channel::kA).times, ref.broadcasts);
  EXPECT_LT(Distance(r, ref), 1e-9);
}

// The final estimates are compared at 2 s, before the observers converge
// (by 15 s every variant has Ŝ_i ≈ S, v̂_i ≈ v).
Problem Short(Problem p) {
  p.simulation.horizon = 2.0;
  return p;
}

TEST(DelayAndLossA, ADelayOfOnePeriodTakesEffectAtTheNextInstant) {
  Problem p = Short(PaperExampleProblem());  // 1 -> 2, 3; 2, 3 -> 4
  p.simulation.delay_a = p.design.T;
  const Reference ref = Observe(p, 1, NoneLost(4));
  const SimulationResult r = RunWithEventTimes(p);
  EXPECT_EQ(r.channel(Channel::kA).times, ref.broadcasts);
  EXPECT_LT(Distance(r, ref), 1e-9);
  // Off by one instant either way is far from it (the test can tell).
  const SimulationResult none = RunWithEventTimes(Short(PaperExampleProblem()));
  EXPECT_GT(Distance(none, ref), 1e-4);
  EXPECT_NE(none.channel(Channel::kA).times, ref.broadcasts);
  p.simulation.delay_a = 2 * p.design.T;
  EXPECT_GT(Distance(RunWithEventTimes(p), ref), 1e-4);
  EXPECT_NE(RunWithEventTimes(p).channel(Channel::kA).times, ref.broadcasts);
  EXPECT_LT(Distance(RunWithEventTimes(p), Observe(p, 2, NoneLost(4))), 1e-9);
  // A delay just below one period is the same as one period (the first
  // instant at or after the arrival); just above, two.
  p.simulation.delay_a = 0.999 * p.design.T;
  EXPECT_LT(Distance(RunWithEventTimes(p), ref), 1e-9);
  p.simulation.delay_a = 1.001 * p.design.T;
  EXPECT_LT(Distance(RunWithEventTimes(p), Observe(p, 2, NoneLost(4))), 1e-9);
  // Counted as without delay: broadcasts x out-degree.
  const std::vector<int>& a = r.channel(Channel::kA).counts;
  int b = 0;
  for (int n : r.channel(Channel::kB).counts) b += n;
  EXPECT_EQ(r.messages, 2 * a[0] + a[1] + a[2] + b);
}

TEST(DelayAndLossA, ALostBroadcastLeavesTheReceiversCopyAsItWas) {
  Problem p = Short(Chain());
  p.simulation.loss_a = 0.3;
  p.simulation.loss_seed = 5;
  const SimulationResult r = RunWithEventTimes(p);
  const ChannelEvents& a = r.channel(Channel::kA);
  std::vector<std::set<double>> lost(4);
  int total_lost = 0;
  for (int i = 0; i < 4; ++i) {
    lost[i].insert(a.lost_times[i].begin(), a.lost_times[i].end());
    EXPECT_EQ(static_cast<int>(a.lost_times[i].size()), a.lost[i]);
    total_lost += a.lost[i];
  }
  EXPECT_GT(total_lost, 0);
  EXPECT_EQ(a.lost[3], 0);  // follower 4 has no receivers
  const Reference ref = Observe(p, 0, lost);
  EXPECT_EQ(a.times, ref.broadcasts);
  EXPECT_LT(Distance(r, ref), 1e-9);
  // The same with no loss is another run (the losses mattered).
  const Reference lossless = Observe(p, 0, NoneLost(4));
  EXPECT_GT(Distance(r, lossless), 1e-4);
  EXPECT_NE(a.times, lossless.broadcasts);
  // Losses and a delay together.
  p.simulation.delay_a = p.design.T;
  const SimulationResult both = RunWithEventTimes(p);
  std::vector<std::set<double>> lost_both(4);
  for (int i = 0; i < 4; ++i)
    lost_both[i].insert(both.channel(Channel::kA).lost_times[i].begin(),
                        both.channel(Channel::kA).lost_times[i].end());
  const Reference ref_both = Observe(p, 1, lost_both);
  EXPECT_EQ(both.channel(Channel::kA).times, ref_both.broadcasts);
  EXPECT_LT(Distance(both, ref_both), 1e-9);
}

TEST(DelayAndLossA, LossCountsAreBinomialAndDependOnTheSeedAlone) {
  Problem p = PaperExampleProblem();
  p.simulation.loss_a = 0.25;
  p.simulation.loss_seed = 11;
  const SimulationResult r = RunWithEventTimes(p), again = RunWithEventTimes(p);
  ExpectSameRun(r, again);
  const std::vector<int>& a = r.channel(Channel::kA).counts;
  const int deliveries = 2 * a[0] + a[1] + a[2];  // broadcasts x out-degree
  int lost = 0;
  for (int n : r.channel(Channel::kA).lost) lost += n;
  const double sd = std::sqrt(deliveries * 0.25 * 0.75);
  EXPECT_NEAR(lost, 0.25 * deliveries, 5 * sd) << deliveries << " deliveries";
  int b = 0;
  for (int n : r.channel(Channel::kB).counts) b += n;
  EXPECT_EQ(r.messages, deliveries + b);  // lost ones are counted
  p.simulation.loss_seed = 12;
  EXPECT_NE(RunWithEventTimes(p).channel(Channel::kA).lost_times,
            r.channel(Channel::kA).lost_times);
}

// PETM-B and PETM-C delays: the observer and the actuator see a message one
// sensor period late; the recorded input changes only at instants that
// follow a PETM-C event by the delay.
TEST(DelayAndLossA, APetmCMessageDelayedOnePeriodActsAtTheNextSensorInstant) {
  Problem p = PaperExampleProblem();
  p.design.petm_c = true;
  p.simulation.delay_c = p.design.followers[0].Ts;
  const SimulationResult r = RunWithEventTimes(p, true);
  const Trajectories& tr = r.trajectories;
  for (int i = 0; i < 4; ++i) {
    std::set<long> sent;  // sensor instants (in periods) of the PETM-C events
    for (double t : r.channel(Channel::kC).times[i]) sent.insert(std::lround(t / 0.01));
    std::set<long> jumps;  // instants at which the applied input changed
    for (Index k = 1; k < tr.u[i].cols(); ++k)
      if (tr.u[i].col(k) != tr.u[i].col(k - 1)) jumps.insert(std::lround(tr.t[k] / 0.01));
    std::set<long> expected;
    for (long k : sent)
      if (k + 1 <= 1500) expected.insert(k + 1);
    EXPECT_EQ(jumps, expected) << "follower " << i + 1;
  }
}

TEST(DelayAndLossA, UniformDelaysDependOnTheirSeed) {
  Problem p = PaperExampleProblem();
  p.design.petm_c = true;
  p.simulation.delay_a = 0.03;
  p.simulation.delay_b = 0.02;
  p.simulation.delay_c = 0.02;
  p.simulation.delay_distribution = DelayDistribution::kUniform;
  p.simulation.delay_seed = 3;
  const SimulationResult a = RunWithEventTimes(p), again = RunWithEventTimes(p);
  ExpectSameRun(a, again);
  EXPECT_EQ(a.status, SimulationStatus::kCompleted);
  p.simulation.delay_seed = 4;
  EXPECT_NE(RunWithEventTimes(p).final_x, a.final_x);
  // Delays of a few periods do not break the paper's design.
  EXPECT_TRUE(a.converged());
}

TEST(DelayAndLossA, BadSettingsAreNamed) {
  for (const auto& [field, value] :
       {std::pair{"loss_a", 1.0}, std::pair{"delay_b", -0.01}, std::pair{"delay_seed", 1.5}}) {
    Problem p = PaperExampleProblem();
    if (std::string(field) == "loss_a") p.simulation.loss_a = value;
    if (std::string(field) == "delay_b") p.simulation.delay_b = value;
    if (std::string(field) == "delay_seed") p.simulation.delay_seed = value;
    try {
      Simulator s(p);
      ADD_FAILURE() << field;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("simulation.") + field), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace petune
