// Private to petune::core: the simulator's precomputed model (Simulator::Impl),
// its per-run buffers (SimulationContext::Buffers) and the helpers shared by
// the integration loop (simulate.cpp), the channel checks (trigger/) and the
// work limits (work_limits.cpp).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "kernels/follower_kernel.hpp"
#include "kernels/lane_kernel.hpp"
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
  double degree = 0.0;             // Σ_j a_ij + a_i0
  int out_degree = 0;              // receivers of this follower's PETM-A broadcasts
  std::vector<int> out_neighbors;  // 0-based i with a_ij = 1 (j this follower)
  int group = -1;                  // its lane group (Simulator::Impl::groups), or −1
  // With PETM-A links (Simulator::Impl::links_a): the links j → i into this
  // follower are Impl::links[first_in_link + k] for in_neighbors[k], and
  // the links out of it are out_links.
  int first_in_link = 0;
  std::vector<int> out_links;
  FollowerDesign design;
  // Indices into Simulator::Impl::decay_rates of γ_S, γ_v, γ_ψ, γ_ω.
  int decay_S = 0, decay_v = 0, decay_psi = 0, decay_omega = 0;
  InitialEstimates initial;
  std::unique_ptr<internal::FollowerKernel> kernel;
};

// What the trigger decisions of follower i read at every sampling instant
// (eq:26, eq:26-1-1), packed: a large network's decisions then stream
// through one array instead of every follower's FollowerData.
struct TriggerParams {
  double iota_S = 0, iota_v = 0, iota_psi = 0, iota_psi_bar = 0;
  double iota_S_bar = 0, iota_v_bar = 0;  // PETM-A floors (0: the paper's eq:9, eq:10-3)
  int decay_S = 0, decay_v = 0, decay_psi = 0;
  bool delayed_b = false;  // PETM-B messages in flight (SimulationOptions::delay_b)
};

// Four followers of equal dimensions integrated by one lane kernel
// (kernels/lane_kernel.hpp): their states interleaved from `block` on,
// follower members[l] in lane l (its FollowerLayout has stride kLanes).
struct LaneGroup {
  int members[kLanes] = {};
  LaneDims dims;
  const LaneKernel* kernel = nullptr;
  std::vector<double> consts;                   // LaneConstLayout
  std::vector<std::ptrdiff_t> neighbour_index;  // LaneGroupArgs::neighbour_index
  LaneGroupArgs args;                           // all but `held` (per context)
  // What the group's last RK4 stage can decide at an instant where all four
  // are on their sensor grids (LaneInstant): PETM-B without measurement
  // noise and without a member's PETM-B messages in flight (delay_b: the
  // checks then run at every sensor instant, fired or not), the observer
  // corrections too without PETM-B loss, PETM-C (when on) without delay_c.
  bool decides_b = false, corrects = false, decides_c = false;
  // The lane of follower i (a member).
  int LaneOf(int i) const {
    int l = 0;
    while (members[l] != i) ++l;
    return l;
  }
};

// A follower's states with its layout's stride (FollowerLayout): `size`
// entries from `off`, or a rows × cols column-major block.
using StridedVector = Eigen::Map<Eigen::VectorXd, 0, Eigen::InnerStride<>>;
using ConstStridedVector = Eigen::Map<const Eigen::VectorXd, 0, Eigen::InnerStride<>>;
using StridedMatrix = Eigen::Map<Eigen::MatrixXd, 0, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>>;
using ConstStridedMatrix =
    Eigen::Map<const Eigen::MatrixXd, 0, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>>;
inline StridedVector States(Eigen::VectorXd& y, Index off, Index size, Index stride) {
  return StridedVector(y.data() + off, size, Eigen::InnerStride<>(stride));
}
inline ConstStridedVector States(const Eigen::VectorXd& y, Index off, Index size, Index stride) {
  return ConstStridedVector(y.data() + off, size, Eigen::InnerStride<>(stride));
}
inline StridedMatrix StateBlock(Eigen::VectorXd& y, Index off, Index rows, Index cols,
                                Index stride) {
  return StridedMatrix(y.data() + off, rows, cols,
                       Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>(rows * stride, stride));
}
inline ConstStridedMatrix StateBlock(const Eigen::VectorXd& y, Index off, Index rows, Index cols,
                                     Index stride) {
  return ConstStridedMatrix(y.data() + off, rows, cols,
                            Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>(rows * stride, stride));
}

// A directed PETM-A link j → i when each delivery is modelled
// (SimulationOptions::loss_a, delay_a): the receiver's copy of the sender's
// v̄_j is a state of the stacked vector at off_copy (nv entries), and the
// messages in flight carry their own predicted v̄_j from off_slots
// (capacity x nv entries), all integrated as v̄' = Ŝ_j(t̄) v̄ (eq:7-2-1).
struct Link {
  int from = 0, to = 0;  // 0-based followers
  Index off_copy = 0, off_slots = 0;
};

// The messages in flight on one link (a PETM-A link, or follower i's
// sensor → observer or controller → actuator link) and what its receiver
// holds: a fixed pool of `capacity` slots sized before the run, so that no
// message allocates. held_sent is the send time of the message the receiver
// holds (an older one arriving later is dropped).
struct InFlight {
  int capacity = 0;
  std::vector<char> active;
  std::vector<double> sent, arrive;
  std::vector<Eigen::VectorXd> value, value2;  // per slot: the message (PETM-B: ψ_i, y_mi)
  Eigen::VectorXd held;                        // PETM-A: the receiver's copy of Ŝ_j(t̄_j)
  double held_sent = 0.0;
  std::uint64_t loss_draws = 0, delay_draws = 0;
};

}  // namespace internal

struct Simulator::Impl {
  Problem problem;
  Eigen::Index nv = 0;
  Eigen::Index state_size = 0;
  Eigen::Index zero_entry = 0;  // the last entry of the stacked vector: always 0
  std::vector<internal::FollowerData> followers;
  std::vector<internal::TriggerParams> triggers;  // per follower
  // The distinct decay rates γ of all thresholds: followers and channels
  // usually share them, and e^{−γt} is then evaluated once per instant.
  std::vector<double> decay_rates;
  // Per-link PETM-A deliveries (loss_a or delay_a on): every receiver holds
  // its own copy of each in-neighbour's broadcast; off, every receiver reads
  // the sender's own Ŝ_j(t̄_j) and v̄_j (the paper's model, bit for bit).
  bool links_a = false;
  std::vector<internal::Link> links;
  // Slots in flight per link: InFlightSlots (0: no delay).
  int capacity_a = 0;
  std::vector<int> capacity_b, capacity_c;  // per follower
  // Two instants closer than this are one (SamplingGrid); a message arrived
  // at t + d takes effect at the first instant >= t + d − instant_tol.
  double instant_tol = 0.0;
  // Lane groups, and the followers integrated by their own kernel.
  std::vector<internal::LaneGroup> groups;
  std::vector<int> solo;
  // The lane groups' blocks are entries [nv, lanes_end) of the stacked vector.
  Eigen::Index lanes_end = 0;
  // One lane group, no other follower, no PETM-A link states: its kernel's
  // step integrates everything (LaneKernel::step).
  bool one_group = false;
  // The decay rates (indices into decay_rates) of PETM-A's thresholds.
  std::vector<int> rates_a;

  // One RK4 stage of the whole stacked state (see internal::StageStep).
  template <internal::StageKind kKind>
  void Stage(SimulationContext::Buffers& c, const double* in, double* out,
             const internal::StageStep& step) const;
};

struct SimulationContext::Buffers {
  const Simulator::Impl* owner = nullptr;  // the simulator whose CreateContext made it
  Eigen::VectorXd y;
  Eigen::VectorXd acc;               // k1 + 2 k2 + 2 k3 of the current RK4 step
  Eigen::VectorXd stage_a, stage_b;  // the stage points y + (h/2) k1, y + (h/2) k2, y + h k3
  std::vector<internal::FollowerHeld> held;
  // Per lane group: its arguments (with `held` pointing at lane_held), the
  // held values its stages read (LaneHeldLayout) and where its outputs go.
  std::vector<internal::LaneGroupArgs> lane_args;
  std::vector<std::vector<double>> lane_held;
  std::vector<internal::LaneFollowerHeld> lane_followers;
  std::vector<std::vector<double>> lane_out;  // per group: its outputs (LaneOutLayout)
  // Per follower: where its ‖e_i‖ and ‖u_i‖² of the last step are (its
  // FollowerHeld, or its lane of its group's lane_out).
  std::vector<const double*> e_norm_of, u_squared_norm_of;
  // What each group's last RK4 stage of a step evaluates at its new states
  // (the divergence check; at an instant, the channels' decisions).
  std::vector<internal::LaneInstant> lane_instant;
  // Per group: Ŝ_i(t̄_i) or Ŝ_i' of a follower changed since RefreshLaneHeld.
  std::vector<char> lane_slopes_stale;
  std::vector<int> fired_a;  // the agents whose PETM-A fires at one instant (capacity N)
  // The followers whose Ŝ_i' an instant's broadcasts change (marked once).
  std::vector<char> slope_marked;
  std::vector<int> slope_followers;
  std::vector<double> distance_S, distance_v;  // and their distances (eq:26)
  std::vector<double> decay;                   // e^{−γ t} per decay rate, at decay_time
  std::vector<double> decay_time;
  // Messages in flight: per PETM-A link (Impl::links), per follower for
  // PETM-B and PETM-C (capacity 0 when the channel has no delay).
  std::vector<internal::InFlight> flight_a, flight_b, flight_c;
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

// Lane group k's outputs of the last step (LaneOutLayout) into its
// followers' FollowerHeld, for what reads them there: the scalar checks, the
// recorded trajectories.
void SyncLaneOutputs(const Simulator::Impl& s, SimulationContext::Buffers& c, size_t k);
// And back: follower i's outputs, evaluated by its own kernel (a new input
// held), into its lane of its group's outputs, if it is in a group.
void StoreLaneOutputs(const Simulator::Impl& s, SimulationContext::Buffers& c, int i);

// Ŝ_i' on the next interval from the broadcasts held (eq:5-1-1), of every
// follower.
void UpdateObserverSlopes(const Simulator::Impl& s, SimulationContext::Buffers& c);

// The slots of a pool of messages in flight (work_limits.cpp) on a channel
// of delay bound `bound` sampled every `period`: 0 without a delay, else
// min(ceil(bound / period), the instants in (0, horizon] + 1) + 1. At an
// instant, before its deliveries, the messages in flight were sent at most
// ceil(bound / period) instants earlier, one per instant at most: a delay
// longer than the horizon needs no more slots than the horizon sends.
double InFlightSlots(double bound, double period, double horizon);

// The divergence hint for RK4 step h (work_limits.cpp): "" unless h is
// outside RK4's stability region for the problem's fastest mode.
std::string StepHint(const Problem& problem, double h);

}  // namespace internal
}  // namespace petune
