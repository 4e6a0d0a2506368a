// The leader–follower multi-agent system and the PET controller design of
// "Periodic event-triggered output regulation for linear multi-agent systems"
// (labels such as eq:26 refer to the paper's LaTeX source, see docs/design.md).
//
// Plain structs only: no JSON, no I/O. core/io reads and writes them.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace petune {

// Leader / exosystem v' = S v (eq:1).
struct LeaderModel {
  Eigen::MatrixXd S;   // nv x nv
  Eigen::VectorXd v0;  // nv
};

// Follower i (eq:2-1, eq:2, eq:2-2):
//   x' = A x + B u + E v,  e = C x + D u + F v,  y_m = Cm x + Dm u + Fm v.
// Dimensions may differ between followers. E, D, Dm, Fm must be given with
// the right size (core/io fills omitted ones with zeros).
struct FollowerModel {
  Eigen::MatrixXd A, B, C, D, E, F, Cm, Dm, Fm;
  Eigen::VectorXd x0;
  // The simulated plant when it differs from the model the controller is
  // built on (uncertain plants, objectives::ScenarioOptions): eq:2-1 then
  // reads x' = A_plant x + B_plant u + E v, while the observer (eq:11) and
  // the regulator equations' estimate (eq:12) keep A and B. Empty: A, B.
  Eigen::MatrixXd A_plant, B_plant;

  Eigen::Index n() const { return A.rows(); }    // states
  Eigen::Index m() const { return B.cols(); }    // inputs
  Eigen::Index ne() const { return C.rows(); }   // regulated error e_i
  Eigen::Index ny() const { return Cm.rows(); }  // measurement y_mi
};

// Communication graph. Followers are numbered 1..N as in the paper.
struct Graph {
  std::vector<int> leader_to;              // followers i with a_i0 = 1
  std::vector<std::array<int, 2>> edges;   // {j, i}: follower i receives from j (a_ij = 1)
};

struct System {
  LeaderModel leader;
  std::vector<FollowerModel> followers;
  Graph graph;

  int N() const { return static_cast<int>(followers.size()); }
  Eigen::Index nv() const { return leader.S.rows(); }
};

// Per-follower part of the design. Every threshold and decay rate of
// PETM-A/B/C may differ between followers (docs/design.md §5).
struct FollowerDesign {
  Eigen::MatrixXd K;  // m x n, A + B K Hurwitz (eq:12-2)
  Eigen::MatrixXd L;  // n x ny, A + L Cm Hurwitz (eq:11)
  double sigma = 1.0;  // eq:11, eq:12
  double rho = 1.0;    // eq:11, eq:12
  double Ts = 0.01;    // sensor / actuator sampling period 𝒯^i (eq:16-1)
  // PETM-A (eq:9, eq:10-3); the floors ῑ_S, ῑ_v are added to the thresholds
  // as ῑ_ψ is to PETM-B's (eq:17-2-1), so that a long run's thresholds stay
  // above round-off. 0 is the paper's mechanism.
  double iota_S = 2.0, gamma_S = 1.0, iota_S_bar = 0.0;
  double iota_v = 2.0, gamma_v = 1.0, iota_v_bar = 0.0;
  // PETM-B (eq:17-2, eq:17-2-1)
  double iota_psi = 2.0, gamma_psi = 1.0, iota_psi_bar = 0.0;
  // PETM-C (eq:26-1-1-1-1)
  double iota_omega = 2.0, gamma_omega = 1.0, iota_omega_bar = 0.0;
};

struct Design {
  double mu1 = 3.0;    // eq:5-1-1
  double mu2 = 3.0;    // eq:6-1
  double kappa = 30.0; // eq:5
  double T = 0.01;     // PETM-A sampling period (eq:10-1)
  bool petm_c = false; // controller-to-actuator channel event-triggered (eq:10-2)
  std::vector<FollowerDesign> followers;  // one per follower
};

// PETM-A combines its two tests (eq:26). The proof needs both bounds to hold
// between events, so a broadcast happens when either is violated ("or").
enum class TriggerRule { kOr, kAnd };

// What drives the state observer x̂_i (eq:11) when PETM-C is on: the input
// the plant actually receives (held u_i, as Theorem 2's proof assumes) or
// ω_i as eq:11 reads literally.
enum class ObserverInput { kApplied, kOmega };

// What PETM-B monitors: ψ_i (eq:17-2) or, Appendix E, the raw output y_mi
// (eq:17-2-2). In both cases the controller holds ψ_i at the last event.
enum class PetmBSignal { kPsi, kOutput };
// The distribution of the measurement noise (SimulationOptions).
enum class NoiseDistribution { kGaussian, kUniform };
// How transmission delays are drawn (SimulationOptions::delay_a, delay_b,
// delay_c): every message takes the bound, or a uniform draw in [0, bound].
enum class DelayDistribution { kConstant, kUniform };

// Initial estimator states of one follower; an empty matrix means zero.
struct InitialEstimates {
  Eigen::MatrixXd S_hat;  // nv x nv
  Eigen::VectorXd v_hat;  // nv
  Eigen::MatrixXd X_hat;  // n x nv
  Eigen::MatrixXd U_hat;  // m x nv
  Eigen::VectorXd x_hat;  // n
};

struct SimulationOptions {
  double horizon = 15.0;  // s; the instant t = horizon is checked and counted
  TriggerRule trigger_rule = TriggerRule::kOr;
  ObserverInput observer_input = ObserverInput::kApplied;
  PetmBSignal petm_b_signal = PetmBSignal::kPsi;
  // Largest RK4 step (s). Each interval of the merged sampling grid is split
  // into equal steps no longer than this.
  double max_step = 0.01;
  // Metrics: convergence time tolerance on max_i ‖e_i‖ and the final window.
  double convergence_tol = 0.02;
  double final_window = 2.0;
  // Work limit: a run that needs more RK4 steps than this (EstimateWork in
  // simulator.hpp) is refused before it starts (WorkLimitError) instead of
  // running for hours. 1e8 steps take about 3 minutes for the paper's
  // example (1.9 µs per step, Release); the bundled examples need 1500 and
  // the tests at most ~2e4.
  double step_limit = 1e8;
  // Memory limit in bytes (4 GiB): a run whose estimate (EstimateMemory in
  // simulator.hpp: messages in flight, trajectories, event records, the
  // model) exceeds it is refused before it starts (WorkLimitError). Fixed,
  // not the machine's memory, so that a problem (and a tuning run's
  // invalid designs) does not depend on where it runs. The bundled
  // examples need about 1 MB, with trajectories.
  double memory_limit = 4294967296.0;
  // Robustness (docs/robustness.md), all off by default: a run with them
  // off is the paper's. The paper's theory covers none of them.
  // Additive noise n on y_mi at follower i's sensor instants (t = 0
  // included): PETM-B and the observer see y_mi + n (ψ_i − n), per component
  // independent, of standard deviation (gaussian) or half-width (uniform)
  // measurement_noise.
  double measurement_noise = 0.0;
  NoiseDistribution noise_distribution = NoiseDistribution::kGaussian;
  // Probability that a PETM-B (sensor → observer) or PETM-C (controller →
  // actuator) message is lost: its sender counts it and holds it as sent,
  // its receiver keeps the value it held (t = 0's are always delivered).
  double loss_b = 0.0, loss_c = 0.0;
  // Probability that one delivery of a PETM-A broadcast on a link j → i is
  // lost: each receiver keeps its own last delivered copy of Ŝ_j(t̄_j),
  // v̂_j(t̄_j) (and predicts v̄_j from it); the sender compares against what
  // it sent. The leader's link is continuous and never lost.
  double loss_a = 0.0;
  // Transmission delays in s (>= 0) per channel: a message sent at t
  // arrives at t + d and takes effect at the receiver's first instant of
  // the channel's grid at or after t + d (t + d itself included). d is the
  // bound (constant) or uniform in [0, bound]; of the messages arrived on
  // one link the newest sent wins, an older one arriving later is dropped.
  double delay_a = 0.0, delay_b = 0.0, delay_c = 0.0;
  DelayDistribution delay_distribution = DelayDistribution::kConstant;
  // The draws depend on (seed, follower or link, the draw count) alone.
  // Integers in [0, 2^53] (numbers of the parameter table).
  double noise_seed = 1.0, loss_seed = 1.0, delay_seed = 1.0;
  std::vector<InitialEstimates> initial;  // empty, or one per follower
};

// Constants of the ultimate-bound estimate φ_i8 (eq:phi1 … eq:phi8).
struct TheoryOptions {
  double epsilon = 0.01;
  double zeta1 = 0.4;
  double zeta2 = 1.0;  // bound on ‖v(τ_p) − v(t)‖ / 𝒯 (eq:aa)
  double zeta3 = 0.4;
  bool derive_zeta2 = false;  // use max‖S v(t)‖ over the leader orbit instead
};

struct Problem {
  System system;
  Design design;
  SimulationOptions simulation;
  TheoryOptions theory;
};

// Graph matrices (docs/design.md §1): W = [a_ij], a0 = (a_i0), H = L + diag(a0).
Eigen::MatrixXd AdjacencyMatrix(const System& system);
Eigen::VectorXd LeaderAdjacency(const System& system);
Eigen::MatrixXd HMatrix(const System& system);

// One problem in the input, with the path of the offending field in the
// problem file's terms (e.g. "system.followers[2].A").
struct ValidationIssue {
  std::string path;
  std::string message;
};

// Checks sizes against each other, finite numbers, positive periods and
// gains, the graph (followers that exist, no self-loops or duplicates). It
// does not check the paper's assumptions (see petune/theory).
std::vector<ValidationIssue> Validate(const Problem& problem);

}  // namespace petune
