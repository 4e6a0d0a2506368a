// Private to petune::core: the kernel template behind follower_kernel.hpp,
// included by the translation units that instantiate it (one per nv, so the
// fixed-size instantiations compile in parallel).
#pragma once

#include <memory>
#include <utility>

#include "follower_kernel.hpp"

namespace petune::internal {
namespace kernel_impl {

using Eigen::Dynamic;
using Eigen::Index;
using Eigen::Map;

constexpr int Sum(int a, int b) { return (a == Dynamic || b == Dynamic) ? Dynamic : a + b; }

template <int R, int C>
using Mat = Eigen::Matrix<double, R, C>;
template <int R>
using Vec = Eigen::Matrix<double, R, 1>;
template <int R, int C>
using CMap = Map<const Mat<R, C>>;
template <int R, int C>
using MMap = Map<Mat<R, C>>;

// kN states, kM inputs, kNE = dim e_i, kNY = dim y_mi, kNV = dim v; any of
// them may be Eigen::Dynamic (then sizes come from the model at run time).
template <int kN, int kM, int kNE, int kNY, int kNV>
class Kernel final : public FollowerKernel {
  static constexpr int kZ = Sum(kN, kM);   // rows of Z = col(X̂, Û)
  static constexpr int kR = Sum(kN, kNE);  // rows of the residual R

 public:
  explicit Kernel(const KernelInputs& in)
      : n_(in.model->n()),
        m_(in.model->m()),
        ne_(in.model->ne()),
        ny_(in.model->ny()),
        nv_(in.nv),
        lay_(in.layout),
        neighbours_(in.neighbour_vb_offsets),
        a_i0_(in.a_i0),
        degree_(in.degree),
        s_(in.settings),
        sigma_(in.design->sigma),
        rho_(in.design->rho) {
    const FollowerModel& f = *in.model;
    A_ = f.A, B_ = f.B, C_ = f.C, D_ = f.D, E_ = f.E, F_ = f.F;
    Cm_ = f.Cm, Dm_ = f.Dm, Fm_ = f.Fm;
    K_ = in.design->K;
    L_ = in.design->L;
    M_.resize(n_ + ne_, n_ + m_);
    M_ << f.A, f.B, f.C, f.D;
    Mt_ = M_.transpose();
    W_.resize(n_ + ne_, nv_);
    W_ << f.E, f.F;
    // Zero blocks are common (the paper's E = D = Dm = Fm = 0): skip them.
    has_E_ = !f.E.isZero(0.0);
    has_D_ = !f.D.isZero(0.0);
    has_Dm_ = !f.Dm.isZero(0.0);
    has_Fm_ = !f.Fm.isZero(0.0);
    has_F_ = !f.F.isZero(0.0);
  }

  // flatten: GCC otherwise leaves Eigen's tiny fixed-size loops as calls.
  [[gnu::flatten]] void Rhs(const double* y, double* dy, FollowerHeld& h) const override {
    CMap<kNV, 1> v(y, nv_);
    CMap<kN, 1> x(y + lay_.off_x, n_);
    CMap<kN, 1> xh(y + lay_.off_xh, n_);
    CMap<kNV, 1> vh(y + lay_.off_vh, nv_);
    CMap<kNV, 1> vb(y + lay_.off_vb, nv_);
    CMap<kZ, kNV> Z(y + lay_.off_Z, n_ + m_, nv_);  // col(X̂_i, Û_i), eq:6
    CMap<kNV, kNV> Sh(y + lay_.off_Sh, nv_, nv_);   // Ŝ_i(t)
    CMap<kNV, kNV> S_b(h.S_b.data(), nv_, nv_);

    // eq:5-1-1: Ŝ_i' is constant between events.
    MMap<kNV, kNV>(dy + lay_.off_Sh, nv_, nv_) = CMap<kNV, kNV>(h.dS.data(), nv_, nv_);
    // eq:7-2-1: v̄_i' = Ŝ_i(t̄_i) v̄_i.
    MMap<kNV, 1>(dy + lay_.off_vb, nv_).noalias() = S_b.lazyProduct(vb);
    // eq:6-1: v̂_i' = Ŝ_i(t̄_i) v̂_i + μ2 Σ_j a_ij (v̄_j − v̄_i), j = 0 is v(t).
    MMap<kNV, 1> coupling(h.scratch_coupling.data(), nv_);
    coupling = (-degree_) * vb;
    if (a_i0_ != 0.0) coupling += a_i0_ * v;
    for (Index off : neighbours_) coupling += CMap<kNV, 1>(y + off, nv_);
    MMap<kNV, 1> dvh(dy + lay_.off_vh, nv_);
    dvh.noalias() = S_b.lazyProduct(vh);
    dvh += s_.mu2 * coupling;

    // eq:5 without Kronecker products: R = J Z Ŝ − M Z − W and
    // χ̂' = −κ vec(Jᵀ R Ŝᵀ − Mᵀ R), J = [I 0; 0 0].
    MMap<kR, kNV> R(h.scratch_R.data(), n_ + ne_, nv_);
    R.noalias() = -M_.lazyProduct(Z);
    R.template topRows<kN>(n_).noalias() += Z.template topRows<kN>(n_).lazyProduct(Sh);
    R -= W_;
    MMap<kZ, kNV> dZ(dy + lay_.off_Z, n_ + m_, nv_);
    dZ.noalias() = Mt_.lazyProduct(R);
    dZ.template topRows<kN>(n_).noalias() -= R.template topRows<kN>(n_).lazyProduct(Sh.transpose());
    dZ *= s_.kappa;

    // eq:12-2, eq:10 / eq:10-2.
    Omega(y, h);
    CMap<kM, 1> u(s_.petm_c ? h.u_held.data() : h.omega.data(), m_);
    CMap<kM, 1> u_obs(s_.petm_c && s_.observer_omega ? h.omega.data() : u.data(), m_);

    // eq:2-1: x' = A x + B u + E v.
    MMap<kN, 1> dx(dy + lay_.off_x, n_);
    dx.noalias() = A_.lazyProduct(x);
    dx.noalias() += B_.lazyProduct(u);
    if (has_E_) dx.noalias() += E_.lazyProduct(v);
    // eq:11: x̂' = A x̂ + B ω + E v̂ + (correction held since τ_p).
    MMap<kN, 1> dxh(dy + lay_.off_xh, n_);
    dxh.noalias() = A_.lazyProduct(xh);
    dxh.noalias() += B_.lazyProduct(u_obs);
    if (has_E_) dxh.noalias() += E_.lazyProduct(vh);
    dxh += CMap<kN, 1>(h.corr.data(), n_);
  }

  [[gnu::flatten]] void Omega(const double* y, FollowerHeld& h) const override {
    CMap<kN, 1> xh(y + lay_.off_xh, n_);
    CMap<kNV, 1> vh(y + lay_.off_vh, nv_);
    CMap<kZ, kNV> Z(y + lay_.off_Z, n_ + m_, nv_);
    // ω = K x̂ + (Û − K X̂) v̂ (eq:12-2)
    MMap<kM, kNV> G(h.scratch_G.data(), m_, nv_);
    G = Z.template bottomRows<kM>(m_);
    G.noalias() -= K_.lazyProduct(Z.template topRows<kN>(n_));
    MMap<kM, 1> omega(h.omega.data(), m_);
    omega.noalias() = K_.lazyProduct(xh);
    omega.noalias() += G.lazyProduct(vh);
  }

  [[gnu::flatten]] void Outputs(const double* y, const Eigen::VectorXd& u_in,
                                FollowerHeld& h) const override {
    CMap<kNV, 1> v(y, nv_);
    CMap<kN, 1> x(y + lay_.off_x, n_);
    CMap<kM, 1> u(u_in.data(), m_);
    MMap<kNE, 1> e(h.e.data(), ne_);
    e.noalias() = C_.lazyProduct(x);
    if (has_D_) e.noalias() += D_.lazyProduct(u);
    if (has_F_) e.noalias() += F_.lazyProduct(v);
    MMap<kNY, 1> ym(h.ym.data(), ny_);
    ym.noalias() = Cm_.lazyProduct(x);
    if (has_Dm_) ym.noalias() += Dm_.lazyProduct(u);
    if (has_Fm_) ym.noalias() += Fm_.lazyProduct(v);
  }

  void Psi(const double* y, FollowerHeld& h) const override {
    CMap<kNV, 1> vb(y + lay_.off_vb, nv_);
    MMap<kNY, 1> psi(h.psi.data(), ny_);
    psi = -CMap<kNY, 1>(h.ym.data(), ny_);
    if (sigma_ != 0.0 && has_Fm_) psi.noalias() += sigma_ * Fm_.lazyProduct(vb);
    // ρ F v̄ lives in y_m's space only when ne = ny (Validate enforces ρ = 0 otherwise).
    if (rho_ != 0.0 && has_F_) {
      MMap<kNY, 1>(h.scratch_y.data(), ny_).noalias() = F_.lazyProduct(vb);
      psi -= rho_ * CMap<kNY, 1>(h.scratch_y.data(), ny_);
    }
  }

  void Correction(const double* y, const Eigen::VectorXd& u_obs_in,
                  FollowerHeld& h) const override {
    CMap<kN, 1> xh(y + lay_.off_xh, n_);
    CMap<kNV, 1> vb(y + lay_.off_vb, nv_);
    CMap<kM, 1> u_obs(u_obs_in.data(), m_);
    MMap<kNY, 1> innovation(h.scratch_y.data(), ny_);
    innovation.noalias() = Cm_.lazyProduct(xh);
    if (has_Dm_) innovation.noalias() += Dm_.lazyProduct(u_obs);
    if (rho_ != 0.0 && has_F_) {
      MMap<kNY, 1>(h.scratch_y2.data(), ny_).noalias() = F_.lazyProduct(vb);
      innovation += rho_ * CMap<kNY, 1>(h.scratch_y2.data(), ny_);
    }
    if (sigma_ != 1.0 && has_Fm_) innovation.noalias() += (1.0 - sigma_) * Fm_.lazyProduct(vb);
    innovation += CMap<kNY, 1>(h.psi_held.data(), ny_);
    MMap<kN, 1>(h.corr.data(), n_).noalias() = L_.lazyProduct(innovation);
  }

 private:
  Index n_, m_, ne_, ny_, nv_;
  FollowerLayout lay_;
  std::vector<Index> neighbours_;
  double a_i0_, degree_;
  KernelSettings s_;
  double sigma_, rho_;
  Mat<kN, kN> A_;
  Mat<kN, kM> B_;
  Mat<kNE, kN> C_;
  Mat<kNE, kM> D_;
  Mat<kN, kNV> E_;
  Mat<kNE, kNV> F_;
  Mat<kNY, kN> Cm_;
  Mat<kNY, kM> Dm_;
  Mat<kNY, kNV> Fm_;
  Mat<kM, kN> K_;
  Mat<kN, kNY> L_;
  Mat<kR, kZ> M_;
  Mat<kZ, kR> Mt_;
  Mat<kR, kNV> W_;
  bool has_E_ = true, has_D_ = true, has_Dm_ = true, has_Fm_ = true, has_F_ = true;
};

using Factory = std::unique_ptr<FollowerKernel> (*)(const KernelInputs&);

template <int kN, int kM, int kNE, int kNY, int kNV>
std::unique_ptr<FollowerKernel> Make(const KernelInputs& in) {
  return std::make_unique<Kernel<kN, kM, kNE, kNY, kNV>>(in);
}

// Fixed-size factories for one nv: n ≤ 4 states, m ≤ min(n, 2) inputs,
// ne = ny ≤ min(n, 2) outputs. nullptr when the sizes are not covered.
template <int kNV>
Factory PickFixed(Eigen::Index n, Eigen::Index m, Eigen::Index ne) {
  const auto pick_e = [&]<int kN, int kM>() -> Factory {
    if (ne == 1) return &Make<kN, kM, 1, 1, kNV>;
    if constexpr (kN >= 2) {
      if (ne == 2) return &Make<kN, kM, 2, 2, kNV>;
    }
    return nullptr;
  };
  const auto pick_m = [&]<int kN>() -> Factory {
    if (m == 1) return pick_e.template operator()<kN, 1>();
    if constexpr (kN >= 2) {
      if (m == 2) return pick_e.template operator()<kN, 2>();
    }
    return nullptr;
  };
  switch (n) {
    case 1: return pick_m.template operator()<1>();
    case 2: return pick_m.template operator()<2>();
    case 3: return pick_m.template operator()<3>();
    case 4: return pick_m.template operator()<4>();
  }
  return nullptr;
}

}  // namespace kernel_impl
}  // namespace petune::internal
