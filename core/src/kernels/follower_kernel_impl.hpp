// Private to petune::core: the kernel template behind follower_kernel.hpp,
// included by the translation units that instantiate it (one per nv, so the
// fixed-size instantiations compile in parallel).
#pragma once

#include <memory>
#include <stdexcept>
#include <utility>

#include "follower_kernel.hpp"

namespace petune::internal {
namespace kernel_impl {

using Eigen::Dynamic;
using Eigen::Index;
using Eigen::Map;

constexpr int Sum(int a, int b) { return (a == Dynamic || b == Dynamic) ? Dynamic : a + b; }

// Rows rounded up to whole SIMD packets of doubles. Eigen vectorizes a
// fixed-size lazy product along the rows only when their number is a
// multiple of the packet size; otherwise every coefficient is a scalar dot
// product with shuffles (for R and Ẑ' below, 3 rows in the paper's example).
constexpr int kPacket = Eigen::internal::packet_traits<double>::size;
constexpr int Pad(int rows) {
  return rows == Dynamic ? Dynamic : (rows + kPacket - 1) / kPacket * kPacket;
}

template <int R, int C>
using Mat = Eigen::Matrix<double, R, C>;
template <int R>
using Vec = Eigen::Matrix<double, R, 1>;
template <int R, int C>
using CMap = Map<const Mat<R, C>>;
template <int R, int C>
using MMap = Map<Mat<R, C>>;
// States of a follower whose layout may have a stride (FollowerLayout).
using AnyStride = Eigen::Stride<Dynamic, Dynamic>;
template <int R, int C>
using SMap = Map<const Mat<R, C>, Eigen::Unaligned, AnyStride>;

// Temporaries of a kernel call: fixed-size ones are locals (on the stack, in
// registers), Eigen::Dynamic ones are carved out of FollowerHeld::scratch
// from `skip` entries on, so that no kernel allocates.
class Scratch {
 public:
  explicit Scratch(Eigen::VectorXd& buffer, Index skip = 0)
      : next_(buffer.data() + skip), end_(buffer.data() + buffer.size()) {}
  template <int R, int C>
  auto Take(Index rows, Index cols) {
    if constexpr (R != Dynamic && C != Dynamic) {
      return Mat<R, C>();
    } else {
      double* p = next_;
      next_ += rows * cols;
      eigen_assert(next_ <= end_);
      return MMap<R, C>(p, rows, cols);
    }
  }

 private:
  double* next_;
  double* end_;
};

// kN states, kM inputs, kNE = dim e_i, kNY = dim y_mi, kNV = dim v; any of
// them may be Eigen::Dynamic (then sizes come from the model at run time).
template <int kN, int kM, int kNE, int kNY, int kNV>
class Kernel final : public FollowerKernel {
  static constexpr int kZ = Sum(kN, kM);   // rows of Z = col(X̂, Û)
  static constexpr int kR = Sum(kN, kNE);  // rows of the residual R
  // The same padded with zero rows (that are computed, never stored).
  static constexpr int kZp = Pad(kZ), kRp = Pad(kR);
  static constexpr bool kFixed =
      kN != Dynamic && kM != Dynamic && kNE != Dynamic && kNY != Dynamic && kNV != Dynamic;

 public:
  explicit Kernel(const KernelInputs& in)
      : n_(in.model->n()),
        m_(in.model->m()),
        ne_(in.model->ne()),
        ny_(in.model->ny()),
        nv_(in.nv),
        lay_(in.layout),
        neighbours_(in.neighbour_vb_offsets),
        neighbour_strides_(in.neighbour_vb_strides),
        a_i0_(in.a_i0),
        degree_(in.degree),
        s_(in.settings),
        sigma_(in.design->sigma),
        rho_(in.design->rho) {
    const FollowerModel& f = *in.model;
    A_ = f.A, B_ = f.B, C_ = f.C, D_ = f.D, E_ = f.E, F_ = f.F;
    A_plant_ = f.A_plant.size() > 0 ? f.A_plant : f.A;
    B_plant_ = f.B_plant.size() > 0 ? f.B_plant : f.B;
    Cm_ = f.Cm, Dm_ = f.Dm, Fm_ = f.Fm;
    K_ = in.design->K;
    L_ = in.design->L;
    // M = [A B; C D], W = [E; F] (eq:5); Mp_, Mtp_, Wp_ padded with zeros.
    const Index zp = kZp == Dynamic ? n_ + m_ : kZp;
    const Index rp = kRp == Dynamic ? n_ + ne_ : kRp;
    Eigen::MatrixXd M(n_ + ne_, n_ + m_), W(n_ + ne_, nv_);
    M << f.A, f.B, f.C, f.D;
    W << f.E, f.F;
    Mp_.setZero(rp, n_ + m_);
    Mp_.topRows(n_ + ne_) = M;
    Mtp_.setZero(zp, n_ + ne_);
    Mtp_.topRows(n_ + m_) = M.transpose();
    Wp_.setZero(rp, nv_);
    Wp_.topRows(n_ + ne_) = W;
    // Zero blocks are common (the paper's E = D = Dm = Fm = 0): skip them.
    has_E_ = !f.E.isZero(0.0);
    has_D_ = !f.D.isZero(0.0);
    has_Dm_ = !f.Dm.isZero(0.0);
    has_Fm_ = !f.Fm.isZero(0.0);
    has_F_ = !f.F.isZero(0.0);
    if (neighbour_strides_.size() != neighbours_.size()) {
      throw std::logic_error("follower kernel: one stride per neighbour offset");
    }
    if (lay_.stride == 1 && !(SegmentOffsets() == LayoutOffsets())) {
      throw std::logic_error("follower kernel: state layout differs from FollowerLayout");
    }
  }

  Index ScratchSize() const override {
    // Stage(): the derivative of the segment, coupling, R, G, ω (Dynamic: no
    // padding); Correction() and Psi() need less.
    return (lay_.end - lay_.off_x) + nv_ + (n_ + ne_) * nv_ + m_ * nv_ + m_ + 2 * ny_;
  }

  [[gnu::flatten]] void Stage(const double* in, double* out, double* y, double* acc,
                              const StageStep& step, FollowerHeld& h) const override {
    if constexpr (kFixed) {
      // One instantiation per kind: the stage update has no branches.
      switch (step.kind) {
        case StageKind::kFirst:
          StageOf<kFirst>(in, out, y, acc, step, h);
          break;
        case StageKind::kMiddle:
          StageOf<kMiddle>(in, out, y, acc, step, h);
          break;
        case StageKind::kLast:
          StageOf<kLast>(in, out, y, acc, step, h);
          break;
      }
    } else {
      // One body for all kinds: its many run-time-sized loops predict
      // better when shared by all stages.
      StageOf<kAnyKind>(in, out, y, acc, step, h);
    }
  }

  [[gnu::flatten]] void PetmADistances(const double* y, const FollowerHeld& h, double& dS,
                                       double& dv) const override {
    const auto Sh = At<kNV, kNV>(y, lay_.off_Sh, nv_, nv_);
    const auto vh = At<kNV, 1>(y, lay_.off_vh, nv_, 1);
    const auto vb = At<kNV, 1>(y, lay_.off_vb, nv_, 1);
    dS = (Sh - CMap<kNV, kNV>(h.S_b.data(), nv_, nv_)).norm();  // Frobenius
    dv = (vh - vb).norm();
  }

  [[gnu::flatten]] void Omega(const double* y, FollowerHeld& h) const override {
    Scratch scratch(h.scratch);
    const auto xh = At<kN, 1>(y, lay_.off_xh, n_, 1);
    const auto vh = At<kNV, 1>(y, lay_.off_vh, nv_, 1);
    const auto Z = At<kZ, kNV>(y, lay_.off_Z, n_ + m_, nv_);
    MMap<kM, 1> omega(h.omega.data(), m_);
    ComputeOmega(xh, vh, Z, omega, scratch);
  }

  [[gnu::flatten]] void Outputs(const double* y, const Eigen::VectorXd& u_in,
                                FollowerHeld& h) const override {
    CMap<kNV, 1> v(y, nv_);
    const auto x = At<kN, 1>(y, lay_.off_x, n_, 1);
    CMap<kM, 1> u(u_in.data(), m_);
    MMap<kNE, 1> e(h.e.data(), ne_);
    e.noalias() = C_.lazyProduct(x);
    if (has_D_) e.noalias() += D_.lazyProduct(u);
    if (has_F_) e.noalias() += F_.lazyProduct(v);
    MMap<kNY, 1> ym(h.ym.data(), ny_);
    ym.noalias() = Cm_.lazyProduct(x);
    if (has_Dm_) ym.noalias() += Dm_.lazyProduct(u);
    if (has_Fm_) ym.noalias() += Fm_.lazyProduct(v);
    h.e_norm = e.norm();
    h.u_squared_norm = u.squaredNorm();
  }

  [[gnu::flatten]] void EvaluateOutputs(const double* y, FollowerHeld& h) const override {
    Omega(y, h);
    Outputs(y, s_.petm_c ? h.u_held : h.omega, h);
  }

  void Psi(const double* y, FollowerHeld& h) const override {
    Scratch scratch(h.scratch);
    const auto vb = At<kNV, 1>(y, lay_.off_vb, nv_, 1);
    MMap<kNY, 1> psi(h.psi.data(), ny_);
    psi = -CMap<kNY, 1>(h.ym.data(), ny_);
    if (sigma_ != 0.0 && has_Fm_) psi.noalias() += sigma_ * Fm_.lazyProduct(vb);
    // ρ F v̄ lives in y_m's space only when ne = ny (Validate enforces ρ = 0 otherwise).
    if (rho_ != 0.0 && has_F_) {
      auto Fvb = scratch.Take<kNY, 1>(ny_, 1);
      Fvb.noalias() = F_.lazyProduct(vb);
      psi -= rho_ * Fvb;
    }
  }

  void Correction(const double* y, const Eigen::VectorXd& u_obs_in,
                  FollowerHeld& h) const override {
    Scratch scratch(h.scratch);
    const auto xh = At<kN, 1>(y, lay_.off_xh, n_, 1);
    const auto vb = At<kNV, 1>(y, lay_.off_vb, nv_, 1);
    CMap<kM, 1> u_obs(u_obs_in.data(), m_);
    auto innovation = scratch.Take<kNY, 1>(ny_, 1);
    innovation.noalias() = Cm_.lazyProduct(xh);
    if (has_Dm_) innovation.noalias() += Dm_.lazyProduct(u_obs);
    if (rho_ != 0.0 && has_F_) {
      auto Fvb = scratch.Take<kNY, 1>(ny_, 1);
      Fvb.noalias() = F_.lazyProduct(vb);
      innovation += rho_ * Fvb;
    }
    if (sigma_ != 1.0 && has_Fm_) innovation.noalias() += (1.0 - sigma_) * Fm_.lazyProduct(vb);
    innovation += CMap<kNY, 1>(h.psi_held.data(), ny_);
    MMap<kN, 1>(h.corr.data(), n_).noalias() = L_.lazyProduct(innovation);
  }

 private:
  // flatten: GCC otherwise leaves Eigen's tiny fixed-size loops as calls.
  // The stage kind as a template argument, or kAnyKind: step.kind.
  static constexpr int kFirst = static_cast<int>(StageKind::kFirst);
  static constexpr int kMiddle = static_cast<int>(StageKind::kMiddle);
  static constexpr int kLast = static_cast<int>(StageKind::kLast);
  static constexpr int kAnyKind = -1;

  template <int kKind>
  [[gnu::flatten]] void StageOf(const double* in, double* out, double* y, double* acc,
                                const StageStep& step, FollowerHeld& h) const {
    eigen_assert(lay_.stride == 1 && "lane groups' followers are integrated by their lane kernel");
    const Offsets o = SegmentOffsets();
    const double* const seg = in + lay_.off_x;  // this follower's states at the stage point
    double* const k = h.scratch.data();         // Eigen::Dynamic: the segment's derivative
    Scratch scratch(h.scratch, o.end);
    CMap<kNV, 1> v(in, nv_);
    CMap<kN, 1> x(seg, n_);
    CMap<kN, 1> xh(seg + o.xh, n_);
    CMap<kNV, 1> vh(seg + o.vh, nv_);
    CMap<kNV, 1> vb(seg + o.vb, nv_);
    CMap<kZ, kNV> Z(seg + o.Z, n_ + m_, nv_);  // col(X̂_i, Û_i), eq:6
    CMap<kNV, kNV> Sh(seg + o.Sh, nv_, nv_);   // Ŝ_i(t)
    CMap<kNV, kNV> S_b(h.S_b.data(), nv_, nv_);

    // eq:7-2-1: v̄_i' = Ŝ_i(t̄_i) v̄_i.
    auto dvb = Derivative<kNV, 1>(k + o.vb, nv_, 1);
    dvb.noalias() = S_b.lazyProduct(vb);
    // eq:6-1: v̂_i' = Ŝ_i(t̄_i) v̂_i + μ2 Σ_j a_ij (v̄_j − v̄_i), j = 0 is v(t).
    auto coupling = scratch.Take<kNV, 1>(nv_, 1);
    coupling = (-degree_) * vb;
    if (a_i0_ != 0.0) coupling += a_i0_ * v;
    for (std::size_t j = 0; j < neighbours_.size(); ++j) {
      if (neighbour_strides_[j] == 1) {
        coupling += CMap<kNV, 1>(in + neighbours_[j], nv_);
      } else {  // a follower of a lane group
        coupling += Map<const Mat<kNV, 1>, Eigen::Unaligned, Eigen::InnerStride<>>(
            in + neighbours_[j], nv_, Eigen::InnerStride<>(neighbour_strides_[j]));
      }
    }
    auto dvh = Derivative<kNV, 1>(k + o.vh, nv_, 1);
    dvh.noalias() = S_b.lazyProduct(vh);
    dvh += s_.mu2 * coupling;

    // eq:5 without Kronecker products: R = J Z Ŝ − M Z − W and
    // χ̂' = −κ vec(Jᵀ R Ŝᵀ − Mᵀ R), J = [I 0; 0 0].
    // (Padded: rows ≥ n + ne of R and ≥ n + m of Ẑ' are zero.)
    auto R = scratch.Take<kRp, kNV>(Mp_.rows(), nv_);
    R.noalias() = -Mp_.lazyProduct(Z);
    R.template topRows<kN>(n_).noalias() += Z.template topRows<kN>(n_).lazyProduct(Sh);
    R -= Wp_;
    auto dZp = Derivative<kZp, kNV>(k + o.Z, Mtp_.rows(), nv_);
    dZp.noalias() = Mtp_.lazyProduct(R.template topRows<kR>(n_ + ne_));
    dZp.template topRows<kN>(n_).noalias() -=
        R.template topRows<kN>(n_).lazyProduct(Sh.transpose());
    dZp *= s_.kappa;
    const auto dZ = dZp.template topRows<kZ>(n_ + m_);

    // eq:12-2, eq:10 / eq:10-2.
    auto omega = scratch.Take<kM, 1>(m_, 1);
    ComputeOmega(xh, vh, Z, omega, scratch);
    CMap<kM, 1> u(s_.petm_c ? h.u_held.data() : omega.data(), m_);
    // The observer's input: ω_i, or what the controller last sent (u_i
    // unless a PETM-C message was lost).
    CMap<kM, 1> u_obs(s_.petm_c ? (s_.observer_omega ? omega.data() : h.u_sent.data()) : u.data(),
                      m_);

    // eq:2-1: x' = A x + B u + E v (the simulated plant's A, B).
    auto dx = Derivative<kN, 1>(k, n_, 1);
    dx.noalias() = A_plant_.lazyProduct(x);
    dx.noalias() += B_plant_.lazyProduct(u);
    if (has_E_) dx.noalias() += E_.lazyProduct(v);
    // eq:11: x̂' = A x̂ + B ω + E v̂ + (correction held since τ_p).
    auto dxh = Derivative<kN, 1>(k + o.xh, n_, 1);
    dxh.noalias() = A_.lazyProduct(xh);
    dxh.noalias() += B_.lazyProduct(u_obs);
    if (has_E_) dxh.noalias() += E_.lazyProduct(vh);
    dxh += CMap<kN, 1>(h.corr.data(), n_);

    // eq:5-1-1: Ŝ_i' is constant between events.
    CMap<kNV, kNV> dSh(h.dS.data(), nv_, nv_);
    // The stage update of this follower's segment.
    const StageKind kind = kKind == kAnyKind ? step.kind : static_cast<StageKind>(kKind);
    const double a = step.a, h6 = step.h6;
    double* const out_seg = kind == StageKind::kLast ? nullptr : out + lay_.off_x;
    double* const y_seg = y + lay_.off_x;
    double* const acc_seg = acc + lay_.off_x;
    if constexpr (kFixed) {
      // Piece by piece, while the derivatives are in registers.
      Update(kind, a, h6, 0, dx, out_seg, y_seg, acc_seg);
      Update(kind, a, h6, o.xh, dxh, out_seg, y_seg, acc_seg);
      Update(kind, a, h6, o.vh, dvh, out_seg, y_seg, acc_seg);
      Update(kind, a, h6, o.vb, dvb, out_seg, y_seg, acc_seg);
      Update(kind, a, h6, o.Z, dZ, out_seg, y_seg, acc_seg);
      Update(kind, a, h6, o.Sh, dSh, out_seg, y_seg, acc_seg);
    } else {
      // The whole segment at once (k holds it in layout order).
      MMap<Dynamic, Dynamic>(k + o.Sh, nv_, nv_) = dSh;
      Update(kind, a, h6, 0, CMap<Dynamic, 1>(k, o.end), out_seg, y_seg, acc_seg);
    }
  }

  // Offsets of x̂_i, v̂_i, v̄_i, Ẑ_i, Ŝ_i and the end of this follower's
  // segment relative to x_i (FollowerLayout); compile-time constants for
  // fixed sizes, so the kernel needs no address arithmetic.
  struct Offsets {
    Index xh, vh, vb, Z, Sh, end;
    bool operator==(const Offsets&) const = default;
  };
  Offsets SegmentOffsets() const {
    if constexpr (kFixed) {
      constexpr int kVh = 2 * kN, kVb = kVh + kNV, kZo = kVb + kNV, kSh = kZo + kZ * kNV;
      return {kN, kVh, kVb, kZo, kSh, kSh + kNV * kNV};
    } else {
      return LayoutOffsets();
    }
  }
  Offsets LayoutOffsets() const {
    const Index x = lay_.off_x;
    return {lay_.off_xh - x, lay_.off_vh - x, lay_.off_vb - x,
            lay_.off_Z - x,  lay_.off_Sh - x, lay_.end - x};
  }

  // The derivative of some states: a local for fixed sizes; for
  // Eigen::Dynamic, the place `at` in the segment's derivative.
  template <int R, int C>
  auto Derivative(double* at, Index rows, Index cols) const {
    if constexpr (kFixed) {
      return Mat<R, C>();
    } else {
      return MMap<R, C>(at, rows, cols);
    }
  }

  // States of this follower at y: block (rows × cols, column-major) at
  // `off` of its layout, with its stride.
  template <int R, int C>
  SMap<R, C> At(const double* y, Index off, Index rows, Index cols) const {
    return SMap<R, C>(y + off, rows, cols, AnyStride(rows * lay_.stride, lay_.stride));
  }

  // ω = K x̂ + (Û − K X̂) v̂ (eq:12-2)
  template <typename XHat, typename VHat, typename ZHat, typename Out>
  void ComputeOmega(const XHat& xh, const VHat& vh, const ZHat& Z, Out& omega,
                    Scratch& scratch) const {
    auto G = scratch.Take<kM, kNV>(m_, nv_);
    G = Z.template bottomRows<kM>(m_);
    G.noalias() -= K_.lazyProduct(Z.template topRows<kN>(n_));
    omega.noalias() = K_.lazyProduct(xh);
    omega.noalias() += G.lazyProduct(vh);
  }

  // The stage update (StageStep: kind, a, h6) of the states at `off` of the
  // segments `out`, `y`, `acc`, whose derivative is k. (`kind` is a constant
  // in the fixed-size instantiations: the branches fold away.)
  template <typename Derived>
  static void Update(StageKind kind, double a, double h6, Index off,
                     const Eigen::MatrixBase<Derived>& k, double* out, double* y, double* acc) {
    using Block = Mat<Derived::RowsAtCompileTime, Derived::ColsAtCompileTime>;
    const Index rows = k.rows(), cols = k.cols();
    Map<Block> sum(acc + off, rows, cols);
    Map<Block> yk(y + off, rows, cols);
    if (kind == StageKind::kFirst) {
      sum = k;
      Map<Block>(out + off, rows, cols) = yk + a * k;
    } else if (kind == StageKind::kMiddle) {
      sum = sum + 2.0 * k;
      Map<Block>(out + off, rows, cols) = yk + a * k;
    } else {
      yk = yk + h6 * (sum + k);
    }
  }

  Index n_, m_, ne_, ny_, nv_;
  FollowerLayout lay_;
  std::vector<Index> neighbours_, neighbour_strides_;
  double a_i0_, degree_;
  KernelSettings s_;
  double sigma_, rho_;
  Mat<kN, kN> A_;
  Mat<kN, kM> B_;
  Mat<kN, kN> A_plant_;  // FollowerModel::A_plant (A when the plant is the model)
  Mat<kN, kM> B_plant_;
  Mat<kNE, kN> C_;
  Mat<kNE, kM> D_;
  Mat<kN, kNV> E_;
  Mat<kNE, kNV> F_;
  Mat<kNY, kN> Cm_;
  Mat<kNY, kM> Dm_;
  Mat<kNY, kNV> Fm_;
  Mat<kM, kN> K_;
  Mat<kN, kNY> L_;
  Mat<kRp, kZ> Mp_;
  Mat<kZp, kR> Mtp_;
  Mat<kRp, kNV> Wp_;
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
    case 1:
      return pick_m.template operator()<1>();
    case 2:
      return pick_m.template operator()<2>();
    case 3:
      return pick_m.template operator()<3>();
    case 4:
      return pick_m.template operator()<4>();
  }
  return nullptr;
}

}  // namespace kernel_impl
}  // namespace petune::internal
