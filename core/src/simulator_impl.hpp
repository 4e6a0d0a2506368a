// Private to petune::core: the simulator's precomputed model (Simulator::Impl),
// its per-run buffers (SimulationContext::Buffers) and the helpers shared by
// the integration loop (simulator.cpp), the channel checks
// (channel_checks.cpp) and the work limits (work_limits.cpp).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "follower_kernel.hpp"
#include "petune/core/simulator.hpp"

namespace petune {
namespace internal {

using Eigen::Index;

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kEps = std::numeric_limits<double>::epsilon();
// Round-off level of ‖a − b‖ for a, b of size ‖a‖, ‖b‖: a few ulps of each,
// accumulated over the many RK4 additions that produce them.
inline constexpr double kRoundOffUlps = 8.0;

// Everything about follower i that does not change during a run.
struct FollowerData {
  Index n = 0, m = 0, ne = 0, ny = 0;
  internal::FollowerLayout layout;
  std::vector<int> in_neighbors;  // 0-based j with a_ij = 1
  double a_i0 = 0.0;
  double degree = 0.0;  // Σ_j a_ij + a_i0
  int out_degree = 0;   // receivers of this follower's PETM-A broadcasts
  FollowerDesign design;
  // Indices into Simulator::Impl::decay_rates of γ_S, γ_v, γ_ψ, γ_ω.
  int decay_S = 0, decay_v = 0, decay_psi = 0, decay_omega = 0;
  InitialEstimates initial;
  std::unique_ptr<internal::FollowerKernel> kernel;
};

}  // namespace internal

struct Simulator::Impl {
  Problem problem;
  Eigen::Index nv = 0;
  Eigen::Index state_size = 0;
  std::vector<internal::FollowerData> followers;
  // The distinct decay rates γ of all thresholds: followers and channels
  // usually share them, and e^{−γt} is then evaluated once per instant.
  std::vector<double> decay_rates;

  // One RK4 stage of the whole stacked state (see internal::StageStep).
  template <internal::StageKind kKind>
  void Stage(SimulationContext::Buffers& c, const double* in, double* out,
             const internal::StageStep& step) const;
};

struct SimulationContext::Buffers {
  Eigen::VectorXd y;
  Eigen::VectorXd acc;               // k1 + 2 k2 + 2 k3 of the current RK4 step
  Eigen::VectorXd stage_a, stage_b;  // the stage points y + (h/2) k1, y + (h/2) k2, y + h k3
  std::vector<internal::FollowerHeld> held;
  std::vector<char> fire_a;   // PETM-A decisions of all agents at one instant
  std::vector<double> decay;  // e^{−γ t} per decay rate, at decay_time
  std::vector<double> decay_time;
};

namespace internal {

// ‖x‖ of an Eigen expression, safe for empty vectors.
template <typename T>
inline double Norm(const T& x) {
  return x.size() == 0 ? 0.0 : x.norm();
}

// e^{−γ t} for decay rate k of the thresholds (eq:26, eq:26-1-1,
// eq:26-1-1-1-1), computed at most once per instant t.
[[gnu::always_inline]] inline double Decay(const Simulator::Impl& s, SimulationContext::Buffers& c,
                                           int k, double t) {
  if (c.decay_time[k] != t) {
    c.decay[k] = std::exp(-s.decay_rates[k] * t);
    c.decay_time[k] = t;
  }
  return c.decay[k];
}

// The threshold ι e^{−γt} + ῑ, given e^{−γt}.
inline double Threshold(double iota, double decay, double floor) { return iota * decay + floor; }

// Ŝ_i' on the next interval from the broadcasts held (eq:5-1-1).
void UpdateObserverSlopes(const Simulator::Impl& s, SimulationContext::Buffers& c);

// The divergence hint for RK4 step h (work_limits.cpp): "" unless h is
// outside RK4's stability region for the problem's fastest mode.
std::string StepHint(const Problem& problem, double h);

}  // namespace internal
}  // namespace petune
