// Private to petune::core: the per-follower arithmetic of the simulator.
//
// The right-hand side is evaluated 4 times per RK4 step for every follower,
// on matrices of a handful of entries, and each evaluation is followed at
// once by that stage's update of the follower's states (FollowerKernel::Stage).
// Eigen's dynamic-size products cost more in dispatch than in arithmetic at
// these sizes, so the kernel is a template over the follower's dimensions:
// common small sizes are instantiated with fixed-size (fully unrolled,
// stack-only) Eigen types and everything else falls back to the
// Eigen::Dynamic instantiation.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "petune/core/channels.hpp"
#include "petune/core/model.hpp"
#include "rk4_stage.hpp"

namespace petune::internal {

// Values held between sampling instants, and outputs, of one follower. All
// buffers are sized once by the context; nothing here allocates during a run.
struct FollowerHeld {
  Eigen::MatrixXd S_b;       // Ŝ_i(t̄_i), the last broadcast (eq:5-1-1, eq:6-1)
  Eigen::MatrixXd dS;        // Ŝ_i' on the current interval (piecewise constant)
  Eigen::VectorXd corr;      // observer correction of eq:11, held on [τ_p, τ_{p+1})
  Eigen::VectorXd u_held;    // ω_i(ς̄_m), PETM-C (eq:10-2)
  Eigen::VectorXd psi_held;  // ψ_i(τ̄_q), PETM-B
  Eigen::VectorXd ym_held;   // y_mi(τ̄_q), PETM-B on the output (eq:17-2-2)
  // What the senders last sent (they compare against it): the held values
  // above unless a message was lost (SimulationOptions::loss_b, loss_c).
  Eigen::VectorXd u_sent, psi_sent, ym_sent;
  Eigen::VectorXd noise;          // ny: the current sensor instant's noise (zero when off)
  std::uint64_t noise_draws = 0;  // draws so far (the noise's counter)
  std::uint64_t loss_draws[kChannelCount] = {};  // per channel
  // Outputs of the last Omega()/Outputs()/Psi() call.
  Eigen::VectorXd omega, e, ym, psi;
  double e_norm = 0, u_squared_norm = 0;  // ‖e_i‖, ‖u_i‖² of the last Outputs()
  // Temporaries of the Eigen::Dynamic kernel (FollowerKernel::ScratchSize()
  // entries) so that it never allocates; fixed-size kernels use the stack.
  Eigen::VectorXd scratch;
  double last_event[kChannelCount] = {};  // per channel (petune/core/channels.hpp)
  bool warned[kChannelCount] = {};
};

// Layout of follower i's states in the stacked state vector: entry j of x_i
// is at off_x + j stride, and so on (Ẑ_i and Ŝ_i column-major). stride is 1
// for a follower of its own, kLanes in a lane group (lane_kernel.hpp),
// whose states are interleaved; `end` is one past the last entry when the
// stride is 1.
struct FollowerLayout {
  Eigen::Index off_x = 0, off_xh = 0, off_vh = 0, off_vb = 0, off_Z = 0, off_Sh = 0, end = 0;
  Eigen::Index stride = 1;
};

struct KernelSettings {
  double mu2 = 0, kappa = 0;
  bool petm_c = false;          // u_i is the held ω_i(ς̄_m)
  bool observer_omega = false;  // x̂_i driven by ω_i instead of the applied u_i
};

class FollowerKernel {
 public:
  virtual ~FollowerKernel() = default;
  // Entries of FollowerHeld::scratch this kernel needs.
  virtual Eigen::Index ScratchSize() const = 0;
  // Derivatives k_s of this follower's states at the stage point `in`
  // (a follower of its own: layout stride 1; lane groups have their own)
  // (eq:5-1-1, eq:6-1, eq:7-2-1, eq:5, eq:2-1, eq:11), then the stage update
  // of its segment of `out`, `y`, `acc` (see StageStep). All four are whole
  // stacked vectors; the leader state is in[0..nv). `out` is unused by kLast,
  // which updates `y` in place (the other followers read `in`, not `y`).
  virtual void Stage(const double* in, double* out, double* y, double* acc, const StageStep& step,
                     FollowerHeld& h) const = 0;
  // PETM-A's distances (eq:26) at y: ‖Ŝ_i − Ŝ_i(t̄_i)‖_F and ‖v̂_i − v̄_i‖.
  virtual void PetmADistances(const double* y, const FollowerHeld& h, double& dS,
                              double& dv) const = 0;
  // ω_i (eq:12-2) into h.omega.
  virtual void Omega(const double* y, FollowerHeld& h) const = 0;
  // e_i and y_mi (eq:2, eq:2-2) for input u into h.e, h.ym; ‖e_i‖, ‖u‖² too.
  virtual void Outputs(const double* y, const Eigen::VectorXd& u, FollowerHeld& h) const = 0;
  // Omega(), then Outputs() for the applied input (h.u_held under PETM-C,
  // else ω_i): what the simulator evaluates after every RK4 step.
  virtual void EvaluateOutputs(const double* y, FollowerHeld& h) const = 0;
  // ψ_i = σ Fm v̄_i − ρ F v̄_i − y_mi (eq:12) into h.psi; needs h.ym.
  virtual void Psi(const double* y, FollowerHeld& h) const = 0;
  // Held observer correction of eq:11 at a sensor instant into h.corr:
  // L (Cm x̂ + Dm u_obs + ρ F v̄ + (1 − σ) Fm v̄ + ψ(τ̄_q)).
  virtual void Correction(const double* y, const Eigen::VectorXd& u_obs, FollowerHeld& h) const = 0;
};

struct KernelInputs {
  const FollowerModel* model;
  const FollowerDesign* design;
  Eigen::Index nv;
  FollowerLayout layout;
  // v̄_j of the in-neighbours: component r at offset + r stride.
  std::vector<Eigen::Index> neighbour_vb_offsets, neighbour_vb_strides;
  double a_i0;    // hears the leader
  double degree;  // Σ_j a_ij + a_i0
  KernelSettings settings;
};

// The fastest kernel available for these dimensions.
std::unique_ptr<FollowerKernel> MakeFollowerKernel(const KernelInputs& inputs);
// Always the Eigen::Dynamic instantiation (tests compare the two).
std::unique_ptr<FollowerKernel> MakeDynamicFollowerKernel(const KernelInputs& inputs);

}  // namespace petune::internal
