// Private to petune::core: the per-follower arithmetic of the simulator.
//
// The right-hand side is evaluated 4 times per RK4 step for every follower,
// on matrices of a handful of entries. Eigen's dynamic-size products cost
// more in dispatch than in arithmetic at these sizes, so the kernel is a
// template over the follower's dimensions: common small sizes are
// instantiated with fixed-size (fully unrolled, stack-only) Eigen types and
// everything else falls back to the Eigen::Dynamic instantiation.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "petune/core/model.hpp"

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
  // Outputs of the last Omega()/Outputs()/Psi() call.
  Eigen::VectorXd omega, e, ym, psi;
  // Scratch of the kernels (so the Eigen::Dynamic kernel never allocates).
  Eigen::VectorXd scratch_coupling, scratch_y, scratch_y2;
  Eigen::MatrixXd scratch_R, scratch_G;
  double last_event[3] = {0, 0, 0};
  bool warned[3] = {false, false, false};
};

// Layout of follower i's states in the stacked state vector.
struct FollowerLayout {
  Eigen::Index off_x = 0, off_xh = 0, off_vh = 0, off_vb = 0, off_Z = 0, off_Sh = 0, end = 0;
};

struct KernelSettings {
  double mu2 = 0, kappa = 0;
  bool petm_c = false;          // u_i is the held ω_i(ς̄_m)
  bool observer_omega = false;  // x̂_i driven by ω_i instead of the applied u_i
};

class FollowerKernel {
 public:
  virtual ~FollowerKernel() = default;
  // Derivatives of this follower's states (eq:5-1-1, eq:6-1, eq:7-2-1, eq:5,
  // eq:2-1, eq:11). `y` and `dy` are the whole stacked vectors; the leader
  // state is y[0..nv).
  virtual void Rhs(const double* y, double* dy, FollowerHeld& h) const = 0;
  // ω_i (eq:12-2) into h.omega.
  virtual void Omega(const double* y, FollowerHeld& h) const = 0;
  // e_i and y_mi (eq:2, eq:2-2) for input u into h.e, h.ym.
  virtual void Outputs(const double* y, const Eigen::VectorXd& u, FollowerHeld& h) const = 0;
  // ψ_i = σ Fm v̄_i − ρ F v̄_i − y_mi (eq:12) into h.psi; needs h.ym.
  virtual void Psi(const double* y, FollowerHeld& h) const = 0;
  // Held observer correction of eq:11 at a sensor instant into h.corr:
  // L (Cm x̂ + Dm u_obs + ρ F v̄ + (1 − σ) Fm v̄ + ψ(τ̄_q)).
  virtual void Correction(const double* y, const Eigen::VectorXd& u_obs,
                          FollowerHeld& h) const = 0;
};

struct KernelInputs {
  const FollowerModel* model;
  const FollowerDesign* design;
  Eigen::Index nv;
  FollowerLayout layout;
  std::vector<Eigen::Index> neighbour_vb_offsets;  // v̄_j of the in-neighbours
  double a_i0;    // hears the leader
  double degree;  // Σ_j a_ij + a_i0
  KernelSettings settings;
};

// The fastest kernel available for these dimensions.
std::unique_ptr<FollowerKernel> MakeFollowerKernel(const KernelInputs& inputs);
// Always the Eigen::Dynamic instantiation (tests compare the two).
std::unique_ptr<FollowerKernel> MakeDynamicFollowerKernel(const KernelInputs& inputs);

}  // namespace petune::internal
