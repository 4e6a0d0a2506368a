// Private to petune::core: lane kernels, the RK4 stages and outputs of four
// followers of equal dimensions at once, one follower per SIMD lane.
//
// A follower kernel (follower_kernel.hpp) spends most of its time on
// products of matrices of a handful of entries, too small to fill SIMD
// registers. Four followers of the same dimensions do the same arithmetic
// on different numbers, so a group of them (a lane group) keeps its states
// interleaved in the stacked vector, entry j of lane l at block + 4 j + l,
// and every operation of the kernel is one 4-wide vector operation
// (docs/design.md §1.4, "Simulator speed: lane kernels"). Each lane computes
// exactly the operations of a scalar evaluation in a fixed order, without
// fused multiply-adds, so the results do not depend on the instruction set
// the kernel was compiled for (AVX-512VL, AVX2, or generic code).
//
// No Eigen here: the AVX translation units include only this header and
// rk4_stage.hpp, so that no template instantiation of them can be merged
// with a generic one at link time. Matrices are column-major, like Eigen's.
#pragma once

#include <cstddef>

#include "rk4_stage.hpp"

namespace petune::internal {

inline constexpr int kLanes = 4;

struct LaneDims {
  int n = 0, m = 0, ne = 0, ny = 0, nv = 0;
};

// Where each constant of a group is, in entries of kLanes doubles (lane l of
// entry k at consts[kLanes k + l]); matrices column-major. Each matrix once
// (M = [A B; C D] and W = [E; F] of eq:5 are read from their blocks), so
// that a large network's constants stay in cache.
struct LaneConstLayout {
  int A, B, A_plant, B_plant, C, D, E, F, Cm, Dm, Fm, K, L, neg_degree, a_i0, sigma, rho;
  // The thresholds' ι and floors ῑ (eq:9, eq:10-3, eq:17-2-1, eq:26-1-1-1-1).
  int iota_S, iota_S_bar, iota_v, iota_v_bar, iota_psi, iota_psi_bar, iota_omega, iota_omega_bar;
  int size;
};
constexpr LaneConstLayout ConstLayoutOf(const LaneDims& d) {
  LaneConstLayout o{};
  int at = 0;
  const auto take = [&at](int entries) {
    const int here = at;
    at += entries;
    return here;
  };
  // What every RK4 stage reads first, then what the sensor instants read,
  // then the blocks that are often zero or aliased (LaneTerms,
  // LaneGroupArgs::A_plant): a stage then streams through as few cache
  // lines as it can.
  o.A = take(d.n * d.n);
  o.B = take(d.n * d.m);
  o.C = take(d.ne * d.n);
  o.K = take(d.m * d.n);
  o.neg_degree = take(1);  // −(Σ_j a_ij + a_i0)
  o.a_i0 = take(1);
  o.Cm = take(d.ny * d.n);
  o.L = take(d.n * d.ny);
  o.sigma = take(1);
  o.rho = take(1);
  o.D = take(d.ne * d.m);
  o.E = take(d.n * d.nv);
  o.F = take(d.ne * d.nv);
  o.Dm = take(d.ny * d.m);
  o.Fm = take(d.ny * d.nv);
  o.A_plant = take(d.n * d.n);
  o.B_plant = take(d.n * d.m);
  o.iota_S = take(1);
  o.iota_S_bar = take(1);
  o.iota_v = take(1);
  o.iota_v_bar = take(1);
  o.iota_psi = take(1);
  o.iota_psi_bar = take(1);
  o.iota_omega = take(1);
  o.iota_omega_bar = take(1);
  o.size = at;
  return o;
}

// The held values of a group that the stages read, refreshed from the
// followers' FollowerHeld before each interval of the sampling grid (they
// are constant on it).
struct LaneHeldLayout {
  int S_b, dS, corr, u_held, u_sent, size;
};
constexpr LaneHeldLayout HeldLayoutOf(const LaneDims& d) {
  LaneHeldLayout o{};
  o.S_b = 0;
  o.dS = o.S_b + d.nv * d.nv;
  o.corr = o.dS + d.nv * d.nv;
  o.u_held = o.corr + d.n;
  o.u_sent = o.u_held + d.m;
  o.size = o.u_sent + d.m;
  return o;
}

// A lane's states, as in a follower's segment (FollowerLayout): x, x̂, v̂, v̄,
// Ẑ = col(X̂, Û) and Ŝ, in entries from the group's block.
struct LaneStateLayout {
  int x, xh, vh, vb, Z, Sh, size;
};
constexpr LaneStateLayout StateLayoutOf(const LaneDims& d) {
  LaneStateLayout o{};
  o.x = 0;
  o.xh = d.n;
  o.vh = 2 * d.n;
  o.vb = o.vh + d.nv;
  o.Z = o.vb + d.nv;
  o.Sh = o.Z + (d.n + d.m) * d.nv;
  o.size = o.Sh + d.nv * d.nv;
  return o;
}

// The terms some followers lack (the paper's E = D = Dm = Fm = 0): off when
// every lane's matrix is zero.
struct LaneTerms {
  bool E = true, D = true, F = true, Dm = true, Fm = true;
};

// What a lane kernel reads of its group.
struct LaneGroupArgs {
  const double* consts = nullptr;  // LaneConstLayout
  // Where the simulated plant's A and B are: LaneConstLayout::A_plant and
  // B_plant, or A and B when every lane's plant is its model.
  int A_plant = 0, B_plant = 0;
  const double* held = nullptr;  // LaneHeldLayout (the run's context)
  std::ptrdiff_t block = 0;      // the group's states in the stacked vector
  // The v̄_j each lane couples to (eq:6-1), in `neighbour_slots` slots:
  // component r of lane l's k-th in-neighbour is entry
  // neighbour_index[kLanes (nv k + r) + l] of the stacked vector. A lane with
  // fewer neighbours reads a zero entry in its last slots: whole vectors are
  // gathered, and x + 0 = x.
  int neighbour_slots = 0;
  const std::ptrdiff_t* neighbour_index = nullptr;
  double mu2 = 0, kappa = 0;
  // The leader's S (nv × nv, column-major) when this group's stages also
  // integrate the leader (eq:1; the first group does, before its own part),
  // else nullptr.
  const double* leader_S = nullptr;
  bool petm_c = false;          // u_i is the held ω_i(ς̄_m)
  bool observer_omega = false;  // x̂_i driven by ω_i instead of what was sent
  LaneTerms terms;
  // Per lane, the index of its thresholds' decay rates γ_S, γ_v, γ_ψ, γ_ω in
  // the per-instant e^{−γt} values the decisions below are given.
  int decay_S[kLanes] = {}, decay_v[kLanes] = {}, decay_psi[kLanes] = {}, decay_omega[kLanes] = {};
};

// The outputs a group's last RK4 stage evaluates (ω_i, e_i, y_mi, ‖e_i‖,
// ‖u_i‖²), in lanes: entry j of lane l at kLanes j + l. They stay there
// (the metrics read ‖e_i‖, ‖u_i‖² from there) and are copied into the
// followers' FollowerHeld only when a scalar check or a recorded trajectory
// reads them (SyncLaneOutputs): four followers' outputs are four scattered
// cache lines each.
struct LaneOutLayout {
  int omega, e, ym, e_norm, u_squared_norm, size;
};
constexpr LaneOutLayout OutLayoutOf(const LaneDims& d) {
  LaneOutLayout o{};
  o.omega = 0;
  o.e = o.omega + d.m;
  o.ym = o.e + d.ne;
  o.e_norm = o.ym + d.ny;
  o.u_squared_norm = o.e_norm + 1;
  o.size = o.u_squared_norm + 1;
  return o;
}

// Where a lane kernel's outputs go (LaneOutLayout), and the entries of each
// lane's FollowerHeld that it reads or writes.
struct LaneFollowerHeld {
  double* out;
  double* psi[kLanes];
  double* psi_sent[kLanes];
  double* ym_sent[kLanes];
  double* psi_held[kLanes];
  double* u_sent[kLanes];
};

// What the last RK4 stage of a step also evaluates at the states it reaches
// (LaneKernel::stage[kLast]): the divergence check, and at the instant that
// ends an interval the channels' decisions, from the registers that hold the
// new states (the loop fills the inputs before the step).
struct LaneInstant {
  double limit = 0;  // RunOptions::divergence_limit
  // The decisions at the instant: e^{−γt} of every decay rate at it (the
  // decay_* indices of LaneGroupArgs), or nullptr for none (a step inside
  // an interval).
  const double* decay = nullptr;
  bool petm_a = false;  // on PETM-A's grid
  bool and_rule = false;
  // PETM-B of all four (on their sensor grids, no noise, no PETM-B delay;
  // the input and ψ_i after PETM-A, whose broadcasts reset v̄_i to v̂_i).
  bool petm_b = false;
  bool output_b = false;  // PetmBSignal::kOutput
  // The observer corrections too, when a firing sensor's ψ_i is held at
  // once (no PETM-B loss): into the held copy at held_corr and h.corr.
  bool correction = false;
  bool from_omega = false;      // u_obs = ω_i (else what the controller sent)
  double* held_corr = nullptr;  // LaneHeldLayout::corr of the group's held values
  bool petm_c = false;          // PETM-C (no PETM-C delay)
  // Results: every new state finite and within the limit; per channel bit
  // l set when lane l fires; the distances (of the lanes that fire).
  bool within = true;
  int fire_a = 0, fire_b = 0, fire_c = 0;
  double dS[kLanes] = {}, dv[kLanes] = {}, distance_b[kLanes] = {};
};

struct LaneKernel {
  // One RK4 stage (StageStep) of the group's states, as FollowerKernel::Stage;
  // the last also evaluates the outputs at the new states into `outputs`, as
  // evaluate_outputs, and what `instant` asks for (the others ignore both).
  // Ŝ_i, whose slope is constant on the interval, is not written to `out`
  // and `acc`: each stage forms it from y and a_in with the operations RK4
  // would (see lane_kernel_impl.hpp).
  using StageFn = void (*)(const LaneGroupArgs& g, const double* in, double* out, double* y,
                           double* acc, const StageStep& step, const LaneFollowerHeld* outputs,
                           LaneInstant* instant);
  StageFn stage[3];  // by StageKind
  // A whole RK4 step, the four stages above in one call (k1 at y into
  // point_a, k2 into point_b, k3 into point_a, k4 into y; `steps` the four
  // StageStep), when this group is all the stacked state has besides the
  // leader: no stage waits for another group's.
  void (*step)(const LaneGroupArgs& g, double* y, double* acc, double* point_a, double* point_b,
               const StageStep* steps, const LaneFollowerHeld* outputs, LaneInstant* instant);
  // ω_i, e_i, y_mi, ‖e_i‖, ‖u_i‖² at y, as FollowerKernel::EvaluateOutputs
  // (into h.out).
  void (*evaluate_outputs)(const LaneGroupArgs& g, const double* y, const LaneFollowerHeld& h);
  // ψ_i from y and the last step's y_mi (h.out), as FollowerKernel::Psi, and PETM-B's
  // distance without measurement noise (eq:26-1-1): ‖ψ_i − ψ_i sent‖, or
  // ‖y_mi − y_mi sent‖ with `output` (PetmBSignal::kOutput), into distance[l].
  void (*psi)(const LaneGroupArgs& g, const double* y, bool output, const LaneFollowerHeld& h,
              double* distance);
  // The observer correction of eq:11 at a sensor instant, as
  // FollowerKernel::Correction, for the observer input ω_i (from_omega) or
  // what the controller last sent: into the group's held copy (`held_corr`,
  // LaneHeldLayout::corr of the context's held values; the followers'
  // FollowerHeld::corr are not read for a lane group's followers).
  void (*correction)(const LaneGroupArgs& g, const double* y, bool from_omega,
                     const LaneFollowerHeld& h, double* held_corr);
  // (PETM-A and, without noise and delays, PETM-B and PETM-C are decided
  // by the last stage: LaneInstant.)
  // The kernel of the same instruction set and dimensions specialised for
  // the structure of this group's constants (g.consts, A_plant, B_plant),
  // or this one when no structure fits: it skips the products with entries
  // that are exactly 0 in every lane, and multiplies by none for ±1
  // (lane_kernel_impl.hpp, Structure).
  const LaneKernel* (*structured)(const LaneGroupArgs& g);
  const char* instruction_set;  // "avx512", "avx2" or "generic"
  const char* structure;        // "dense" or "companion"
};

// The lane kernel for these dimensions, nullptr when there is none (n ≤ 4,
// m ≤ min(n, 2), ne = ny ≤ min(n, 2), nv ≤ 3 are covered, as the fixed-size
// follower kernels): AVX-512VL code when the CPU has it (the same 256-bit
// operations with 32 registers), else AVX2 code, else generic code.
const LaneKernel* FindLaneKernel(const LaneDims& dims);
// The generic code, and the AVX2 code (generic without AVX2): tests compare
// them with FindLaneKernel's.
const LaneKernel* FindLaneKernelGeneric(const LaneDims& dims);
const LaneKernel* FindLaneKernelAvx2(const LaneDims& dims);

}  // namespace petune::internal
