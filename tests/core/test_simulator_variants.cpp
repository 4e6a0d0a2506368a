// The simulator over a set of variants (every option and every kernel path):
// the lane and fixed-size kernels against the independent Eigen::Dynamic
// kernels (identical trigger instants, metrics and final states to
// round-off), the lane kernels' AVX2 code against their generic code and
// summary mode against recorded mode (both bit for bit).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"

namespace petune {
namespace {

struct Variant {
  const char* name;
  std::function<Problem()> make;
  KernelPath kernels = KernelPath::kFastest;
};

Problem PetmC(double floor) {
  Problem p = PaperExampleProblem();
  p.design.petm_c = true;
  for (auto& f : p.design.followers) f.iota_psi_bar = f.iota_omega_bar = floor;
  return p;
}

// Non-zero E, D, Dm, Fm (the paper's are zero): the kernels' optional terms.
Problem DenseFollowerProblem() {
  Problem p = PetmC(0.001);
  FollowerModel& f = p.system.followers[2];
  f.E = (Eigen::MatrixXd(2, 2) << 0.0, 0.1, -0.05, 0.02).finished();
  f.D = (Eigen::MatrixXd(1, 1) << 0.05).finished();
  f.Dm = (Eigen::MatrixXd(1, 1) << 0.02).finished();
  f.Fm = (Eigen::MatrixXd(1, 2) << 0.1, -0.1).finished();
  p.design.followers[2].sigma = 0.7;
  p.design.followers[2].rho = 0.4;
  return p;
}

// A follower with 3 states and 2 inputs and 2 outputs among 2-state ones.
Problem HeterogeneousProblem() {
  Problem p = PaperExampleProblem();
  FollowerModel f;
  f.A = (Eigen::MatrixXd(3, 3) << 0, 1, 0, 0, -0.2, 0.5, 0, 0, -1).finished();
  f.B = (Eigen::MatrixXd(3, 2) << 0, 0, 1, 0, 0, 1).finished();
  f.C = (Eigen::MatrixXd(2, 3) << 1, 0, 0, 0, 0, 1).finished();
  f.D = Eigen::MatrixXd::Zero(2, 2);
  f.E = Eigen::MatrixXd::Zero(3, 2);
  f.F = (Eigen::MatrixXd(2, 2) << -1, 0, 0, -1).finished();
  f.Cm = f.C;
  f.Dm = Eigen::MatrixXd::Zero(2, 2);
  f.Fm = Eigen::MatrixXd::Zero(2, 2);
  f.x0 = (Eigen::VectorXd(3) << 0.3, 0.0, -0.2).finished();
  p.system.followers[1] = f;
  FollowerDesign& d = p.design.followers[1];
  d.K = (Eigen::MatrixXd(2, 3) << -4, -4, -0.5, 0, 0, -2).finished();
  d.L = (Eigen::MatrixXd(3, 2) << -5, 0, -6, -0.5, 0, -4).finished();
  return p;
}

// Nine second-order followers: two lane groups (followers 1–4 and 5–8) and
// one follower of its own (9), coupled across groups both ways.
Problem NineFollowerProblem() {
  Problem p = PaperExampleProblem();
  const double delta[5] = {-0.2, -0.35, -0.6, -0.25, -0.45};
  for (int k = 0; k < 5; ++k) {
    FollowerModel f = p.system.followers[k % 4];
    f.A(1, 1) = delta[k];
    f.x0 = (Eigen::VectorXd(2) << 0.1 * k - 0.2, 0.3 - 0.05 * k).finished();
    p.system.followers.push_back(f);
    p.design.followers.push_back(p.design.followers[k % 4]);
  }
  p.design.followers[6].K(0, 1) = -4.0;  // lanes differ in their gains too
  p.design.followers[8].L(1, 0) = -6.0;
  p.system.graph.leader_to = {1, 7};
  p.system.graph.edges = {{1, 2}, {1, 3}, {2, 4}, {3, 4}, {4, 5}, {5, 6},
                          {9, 6}, {7, 8}, {8, 9}, {6, 2}, {5, 1}};
  return p;
}

std::vector<Variant> Variants() {
  std::vector<Variant> v;
  v.push_back({"paper", [] { return PaperExampleProblem(); }});
  v.push_back({"petm_c_0.001", [] { return PetmC(0.001); }});
  v.push_back({"petm_c_0.02", [] { return PetmC(0.02); }});
  v.push_back({"petm_c_omega", [] {
                 Problem p = PetmC(0.001);
                 p.simulation.observer_input = ObserverInput::kOmega;
                 return p;
               }});
  v.push_back({"output_b", [] {
                 Problem p = PaperExampleProblem();
                 p.simulation.petm_b_signal = PetmBSignal::kOutput;
                 return p;
               }});
  v.push_back({"and_rule", [] {
                 Problem p = PaperExampleProblem();
                 p.simulation.trigger_rule = TriggerRule::kAnd;
                 return p;
               }});
  v.push_back({"sigma_rho_0", [] {
                 Problem p = PaperExampleProblem();
                 for (auto& f : p.design.followers) f.sigma = f.rho = 0.0;
                 return p;
               }});
  v.push_back({"merged_grid", [] {
                 // Non-commensurate periods, several RK4 steps per interval,
                 // per-follower decay rates.
                 Problem p = PetmC(0.001);
                 p.design.T = 0.0123;
                 const double Ts[4] = {0.013, 0.007, 0.011, 0.0095};
                 const double gamma[4] = {1.0, 0.8, 1.3, 0.6};
                 for (int i = 0; i < 4; ++i) {
                   p.design.followers[i].Ts = Ts[i];
                   p.design.followers[i].gamma_psi = gamma[i];
                   p.design.followers[i].gamma_omega = gamma[3 - i];
                 }
                 p.design.followers[1].gamma_S = 0.9;
                 p.simulation.max_step = 0.004;
                 return p;
               }});
  v.push_back({"dense_follower", [] { return DenseFollowerProblem(); }});
  v.push_back({"heterogeneous", [] { return HeterogeneousProblem(); }});
  v.push_back({"heterogeneous_c", [] {
                 Problem p = HeterogeneousProblem();
                 p.design.petm_c = true;
                 for (auto& f : p.design.followers) f.iota_psi_bar = f.iota_omega_bar = 0.001;
                 return p;
               }});
  v.push_back({"nine_followers", [] { return NineFollowerProblem(); }});
  v.push_back({"nine_followers_c", [] {
                 Problem p = NineFollowerProblem();
                 p.design.petm_c = true;
                 for (auto& f : p.design.followers) f.iota_psi_bar = f.iota_omega_bar = 0.001;
                 p.design.followers[3].sigma = 0.6;
                 return p;
               }});
  v.push_back({"nine_followers_lossy_delayed", [] {
                 // Per-link PETM-A copies (stride 1) feed the lane groups.
                 Problem p = NineFollowerProblem();
                 p.simulation.loss_a = 0.2;
                 p.simulation.delay_a = 0.025;
                 p.simulation.delay_b = 0.015;
                 return p;
               }});
  v.push_back({"nine_followers_noisy_lossy_c", [] {
                 // Measurement noise (CheckPetmB's own ψ_i and distance), PETM-B
                 // and PETM-C losses and delays with lane groups.
                 Problem p = NineFollowerProblem();
                 p.design.petm_c = true;
                 for (auto& f : p.design.followers) f.iota_psi_bar = f.iota_omega_bar = 0.002;
                 p.simulation.measurement_noise = 1e-4;
                 p.simulation.loss_b = 0.1;
                 p.simulation.loss_c = 0.1;
                 p.simulation.delay_c = 0.02;
                 return p;
               }});
  v.push_back({"dynamic_petm_c", [] { return PetmC(0.001); }, KernelPath::kDynamic});
  v.push_back({"dynamic_dense", [] { return DenseFollowerProblem(); }, KernelPath::kDynamic});
  return v;
}

// What is compared: per channel the counts and Σ t, Σ t² of the trigger
// instants per follower (a moved instant changes them by at least a period);
// the metrics; Σ |entries| of the final states.
struct Fingerprint {
  const char* name;
  std::vector<int> counts;         // channel-major, N per channel
  std::vector<double> time_sums;   // channel-major: Σ t per follower
  std::vector<double> time_sums2;  // channel-major: Σ t² per follower
  int messages;
  double convergence_time, final_error, max_error, iae, ise, control_effort;
  double state_sum;
};

Fingerprint Measure(const char* name, const SimulationResult& r) {
  Fingerprint g{name,          {},          {},    {},    r.messages,       r.convergence_time,
                r.final_error, r.max_error, r.iae, r.ise, r.control_effort, 0.0};
  for (const ChannelEvents& ev : r.events) {
    for (size_t i = 0; i < ev.counts.size(); ++i) {
      g.counts.push_back(ev.counts[i]);
      double s = 0, s2 = 0;
      for (double t : ev.times[i]) s += t, s2 += t * t;
      g.time_sums.push_back(s);
      g.time_sums2.push_back(s2);
    }
  }
  double sum = r.final_v.cwiseAbs().sum();
  for (size_t i = 0; i < r.final_x.size(); ++i) {
    const InitialEstimates& e = r.final_estimates[i];
    sum += r.final_x[i].cwiseAbs().sum() + e.S_hat.cwiseAbs().sum() + e.v_hat.cwiseAbs().sum() +
           e.X_hat.cwiseAbs().sum() + e.U_hat.cwiseAbs().sum() + e.x_hat.cwiseAbs().sum();
  }
  g.state_sum = sum;
  return g;
}

SimulationResult RunVariant(const Variant& v, const RunOptions& options = {}) {
  return Simulator(v.make(), v.kernels).Simulate(options);
}

void ExpectClose(double expected, double actual, double rel, const std::string& what) {
  if (std::isnan(expected)) {
    EXPECT_TRUE(std::isnan(actual)) << what;
    return;
  }
  EXPECT_LE(std::abs(actual - expected), rel * std::abs(expected) + 1e-300)
      << what << ": expected " << expected << ", got " << actual;
}

// Every fingerprint entry equal, bit for bit.
void ExpectIdentical(const Fingerprint& a, const Fingerprint& b, const std::string& name) {
  EXPECT_EQ(a.counts, b.counts) << name;
  EXPECT_EQ(a.time_sums, b.time_sums) << name;
  EXPECT_EQ(a.time_sums2, b.time_sums2) << name;
  EXPECT_EQ(a.messages, b.messages) << name;
  for (auto [x, y, what] : {std::tuple{a.convergence_time, b.convergence_time, "convergence"},
                            std::tuple{a.final_error, b.final_error, "final_error"},
                            std::tuple{a.max_error, b.max_error, "max_error"},
                            std::tuple{a.iae, b.iae, "iae"}, std::tuple{a.ise, b.ise, "ise"},
                            std::tuple{a.control_effort, b.control_effort, "control_effort"},
                            std::tuple{a.state_sum, b.state_sum, "state_sum"}}) {
    EXPECT_TRUE(x == y || (std::isnan(x) && std::isnan(y))) << name << " " << what;
  }
}

TEST(Variants, LaneKernelsAreTheSameInEveryInstructionSet) {
  // AVX-512VL, AVX2 and generic lane code do the same operations in the same
  // order: the same numbers (on a CPU without them, the generic code twice).
  for (Variant v : Variants()) {
    if (v.kernels != KernelPath::kFastest) continue;
    const Fingerprint fastest = Measure(v.name, RunVariant(v));
    for (KernelPath path : {KernelPath::kGenericLanes, KernelPath::kAvx2Lanes}) {
      v.kernels = path;
      ExpectIdentical(fastest, Measure(v.name, RunVariant(v)), v.name);
    }
  }
}

TEST(Variants, StructuredLaneKernelsGiveTheDenseKernelsNumbers) {
  // A group whose constants have a known structure (the paper's companion
  // followers) gets a kernel that skips the products with exact zeros and
  // ±1: the dense lane kernel's numbers (a zero's sign aside, which == does
  // not see).
  int structured = 0;
  for (Variant v : Variants()) {
    if (v.kernels != KernelPath::kFastest) continue;
    structured += Simulator(v.make(), v.kernels).kernel_info().structured_groups;
    const Fingerprint fastest = Measure(v.name, RunVariant(v));
    v.kernels = KernelPath::kDenseLanes;
    ExpectIdentical(fastest, Measure(v.name, RunVariant(v)), std::string(v.name) + " (dense)");
  }
  EXPECT_GT(structured, 0);
  EXPECT_EQ(Simulator(PaperExampleProblem()).kernel_info().structured_groups, 1);
  EXPECT_EQ(
      Simulator(PaperExampleProblem(), KernelPath::kDenseLanes).kernel_info().structured_groups,
      0);
  // E, D, Dm, Fm not zero in one lane: that group stays dense.
  Problem dense = PaperExampleProblem();
  dense.system.followers[2].E = (Eigen::MatrixXd(2, 2) << 0.0, 0.1, -0.05, 0.02).finished();
  EXPECT_EQ(Simulator(dense).kernel_info().structured_groups, 0);
}

TEST(Variants, EveryKernelPathMatchesTheDynamicKernels) {
  for (Variant v : Variants()) {
    if (v.kernels != KernelPath::kFastest) continue;  // the Dynamic variants are references
    v.kernels = KernelPath::kDynamic;
    const Fingerprint dynamic = Measure(v.name, RunVariant(v));
    for (KernelPath path : {KernelPath::kFastest, KernelPath::kPerFollower}) {
      v.kernels = path;
      const std::string name =
          std::string(v.name) + (path == KernelPath::kFastest ? " (lanes)" : " (per follower)");
      const Fingerprint fixed = Measure(v.name, RunVariant(v));
      EXPECT_EQ(fixed.counts, dynamic.counts) << name;
      EXPECT_EQ(fixed.messages, dynamic.messages) << name;
      for (size_t j = 0; j < dynamic.time_sums.size() && j < fixed.time_sums.size(); ++j) {
        ExpectClose(dynamic.time_sums[j], fixed.time_sums[j], 1e-12, name + " Σt");
        ExpectClose(dynamic.time_sums2[j], fixed.time_sums2[j], 1e-12, name + " Σt²");
      }
      // Round-off accumulated over 1500+ RK4 steps; a changed trigger decision
      // would move these by far more.
      const double rel = 1e-10;
      ExpectClose(dynamic.convergence_time, fixed.convergence_time, rel,
                  name + " convergence_time");
      ExpectClose(dynamic.final_error, fixed.final_error, 1e-8, name + " final_error");
      ExpectClose(dynamic.max_error, fixed.max_error, rel, name + " max_error");
      ExpectClose(dynamic.iae, fixed.iae, rel, name + " iae");
      ExpectClose(dynamic.ise, fixed.ise, rel, name + " ise");
      ExpectClose(dynamic.control_effort, fixed.control_effort, rel, name + " control_effort");
      ExpectClose(dynamic.state_sum, fixed.state_sum, rel, name + " state_sum");
    }
  }
}

TEST(Variants, LaneGroupsAreFourFollowersOfEqualDimensions) {
  struct Case {
    const char* name;
    Problem problem;
    KernelPath path;
    int groups, own;
  };
  const Case cases[] = {
      {"paper", PaperExampleProblem(), KernelPath::kFastest, 1, 0},
      {"paper, per follower", PaperExampleProblem(), KernelPath::kPerFollower, 0, 4},
      {"paper, dynamic", PaperExampleProblem(), KernelPath::kDynamic, 0, 4},
      {"nine followers", NineFollowerProblem(), KernelPath::kFastest, 2, 1},
      // Three followers of 2 states and one of 3: no four of a kind.
      {"heterogeneous", HeterogeneousProblem(), KernelPath::kFastest, 0, 4},
  };
  for (const Case& k : cases) {
    const KernelInfo info = Simulator(k.problem, k.path).kernel_info();
    EXPECT_EQ(info.lane_groups, k.groups) << k.name;
    EXPECT_EQ(info.own_kernels, k.own) << k.name;
    EXPECT_EQ(info.lane_instruction_set.empty(), k.groups == 0) << k.name;
  }
  EXPECT_EQ(Simulator(NineFollowerProblem(), KernelPath::kGenericLanes)
                .kernel_info()
                .lane_instruction_set,
            "generic");
}

TEST(Variants, DivergenceEndsTheRunAtTheSameStepOnEveryPath) {
  // The lane kernels' states are checked like every other state: the same
  // step ends the run (an unstable design: K = (5, 5)).
  for (const Problem& base : {PaperExampleProblem(), NineFollowerProblem()}) {
    Problem p = base;
    for (auto& f : p.design.followers) f.K = (Eigen::MatrixXd(1, 2) << 5, 5).finished();
    const SimulationResult lanes = Simulator(p, KernelPath::kFastest).Simulate();
    ASSERT_EQ(lanes.status, SimulationStatus::kDiverged);
    for (KernelPath path : {KernelPath::kGenericLanes, KernelPath::kAvx2Lanes,
                            KernelPath::kDenseLanes, KernelPath::kPerFollower,
                            KernelPath::kDynamic}) {
      const SimulationResult r = Simulator(p, path).Simulate();
      EXPECT_EQ(r.status, SimulationStatus::kDiverged);
      EXPECT_EQ(r.end_time, lanes.end_time);
    }
  }
  // Without a limit the first NaN ends it (∞ is within an infinite limit):
  // a gain far outside RK4's stability region overflows within steps.
  Problem p = PaperExampleProblem();
  for (auto& f : p.design.followers) f.K = (Eigen::MatrixXd(1, 2) << 1e6, 1e6).finished();
  RunOptions unlimited;
  unlimited.divergence_limit = std::numeric_limits<double>::infinity();
  const SimulationResult lanes = Simulator(p, KernelPath::kFastest).Simulate(unlimited);
  ASSERT_EQ(lanes.status, SimulationStatus::kDiverged);
  EXPECT_LT(lanes.end_time, 1.0);
  for (KernelPath path : {KernelPath::kGenericLanes, KernelPath::kDenseLanes,
                          KernelPath::kPerFollower, KernelPath::kDynamic}) {
    const SimulationResult r = Simulator(p, path).Simulate(unlimited);
    EXPECT_EQ(r.status, SimulationStatus::kDiverged);
    EXPECT_EQ(r.end_time, lanes.end_time);
  }
}

TEST(Variants, SummaryModeEqualsRecordedMode) {
  // Summary mode (what tuners run) must make the same decisions and compute
  // the same metrics, bit for bit, as the fully recorded run.
  for (const Variant& v : Variants()) {
    const SimulationResult full = RunVariant(v);
    const SimulationResult summary = RunVariant(v, RunOptions{false, false});
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(full.events[c].counts, summary.events[c].counts) << v.name;
      const double a = full.events[c].min_inter_event, b = summary.events[c].min_inter_event;
      EXPECT_TRUE(a == b || (std::isnan(a) && std::isnan(b))) << v.name;
    }
    EXPECT_EQ(full.iae, summary.iae) << v.name;
    EXPECT_EQ(full.ise, summary.ise) << v.name;
    EXPECT_EQ(full.control_effort, summary.control_effort) << v.name;
    EXPECT_EQ(full.final_v, summary.final_v) << v.name;
    const double a = full.convergence_time, b = summary.convergence_time;
    EXPECT_TRUE(a == b || (std::isnan(a) && std::isnan(b))) << v.name;
  }
}

// A random network of n followers: the paper's plants with random δ_i, x0_i,
// gains and trigger parameters (decay rates shared or not, floors or not),
// a fifth of them (with `mixed`) of three states and two inputs (followers of
// their own among lane groups), on a random tree plus cross edges.
Problem RandomNetwork(int n, unsigned seed, bool mixed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Problem paper = PaperExampleProblem();
  const Problem hetero = HeterogeneousProblem();
  Problem p = paper;
  p.system.followers.clear();
  p.design.followers.clear();
  p.system.graph.edges.clear();
  for (int i = 0; i < n; ++i) {
    if (mixed && u(rng) < 0.2) {
      p.system.followers.push_back(hetero.system.followers[1]);
      p.design.followers.push_back(hetero.design.followers[1]);
    } else {
      FollowerModel f = paper.system.followers[0];
      f.A(1, 1) = -0.2 - 0.4 * u(rng);
      f.x0 = (Eigen::VectorXd(2) << u(rng) - 0.5, u(rng) - 0.5).finished();
      p.system.followers.push_back(f);
      FollowerDesign d = paper.design.followers[0];
      d.K(0, 1) = -4.0 - 2.0 * u(rng);
      p.design.followers.push_back(d);
    }
    FollowerDesign& d = p.design.followers.back();
    d.iota_S = 0.5 + 2.0 * u(rng);
    d.iota_v = 0.5 + 2.0 * u(rng);
    d.iota_psi = 0.5 + 2.0 * u(rng);
    d.gamma_S = u(rng) < 0.5 ? 1.0 : 0.5 + u(rng);
    d.gamma_psi = u(rng) < 0.5 ? 1.0 : 0.5 + u(rng);
    d.iota_psi_bar = u(rng) < 0.5 ? 0.0 : 0.01 * u(rng);
    d.iota_omega_bar = 0.001 + 0.01 * u(rng);
    if (i > 0) {
      const int parent = 1 + static_cast<int>(u(rng) * i);
      p.system.graph.edges.push_back({parent, i + 1});
      const int other = 1 + static_cast<int>(u(rng) * i);
      if (i > 2 && u(rng) < 0.3 && other != parent) p.system.graph.edges.push_back({other, i + 1});
    }
  }
  p.system.graph.leader_to = {1};
  p.simulation.horizon = 6.0;
  return p;
}

TEST(Variants, LaneGroupsDecideAsTheScalarChecksOnRandomNetworks) {
  // The lane groups decide PETM-A, PETM-B (with the observer corrections)
  // and PETM-C in their last RK4 stage, mostly without square roots; the
  // per-follower path decides each follower with the scalar checks. Over
  // random networks and options the two make the same decisions at the same
  // instants (the arithmetic differs by round-off only).
  const std::vector<std::pair<const char*, std::function<void(Problem&)>>> options = {
      {"default", [](Problem&) {}},
      {"petm_c", [](Problem& p) { p.design.petm_c = true; }},
      {"and_rule", [](Problem& p) { p.simulation.trigger_rule = TriggerRule::kAnd; }},
      {"output_b", [](Problem& p) { p.simulation.petm_b_signal = PetmBSignal::kOutput; }},
      {"loss_b_c",
       [](Problem& p) {
         p.design.petm_c = true;
         p.simulation.loss_b = 0.2;
         p.simulation.loss_c = 0.2;
       }},
      {"zero_thresholds",
       [](Problem& p) {
         p.simulation.horizon = 1.0;
         for (auto& f : p.design.followers) f.iota_S = f.iota_psi = 0.0;
       }},
  };
  int decisions = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    for (const auto& [what, apply] : options) {
      Problem p = RandomNetwork(seed % 2 == 0 ? 23 : 12, seed, seed % 3 != 0);
      apply(p);
      const std::string name = "seed " + std::to_string(seed) + " " + what;
      const Simulator lanes(p, KernelPath::kFastest);
      ASSERT_GT(lanes.kernel_info().lane_groups, 0) << name;
      const SimulationResult a = lanes.Simulate();
      const SimulationResult b = Simulator(p, KernelPath::kPerFollower).Simulate();
      ASSERT_EQ(a.status, SimulationStatus::kCompleted) << name;
      for (int c = 0; c < kChannelCount; ++c) {
        EXPECT_EQ(a.events[c].counts, b.events[c].counts) << name << " channel " << c;
        EXPECT_EQ(a.events[c].times, b.events[c].times) << name << " channel " << c;
        EXPECT_EQ(a.events[c].lost, b.events[c].lost) << name << " channel " << c;
        for (int k : a.events[c].counts) decisions += k;
      }
      EXPECT_EQ(a.messages, b.messages) << name;
      ExpectClose(b.iae, a.iae, 1e-10, name + " iae");
      ExpectClose(b.control_effort, a.control_effort, 1e-10, name + " control_effort");
      ExpectClose(b.max_error, a.max_error, 1e-10, name + " max_error");
    }
  }
  EXPECT_GT(decisions, 1000);  // the comparison saw triggers, not silence
}

}  // namespace
}  // namespace petune
