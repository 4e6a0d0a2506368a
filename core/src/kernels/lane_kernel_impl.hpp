// Private to petune::core: the lane kernel template behind lane_kernel.hpp,
// included once per instruction set (lane_kernel_generic.cpp,
// lane_kernel_avx2.cpp, lane_kernel_avx512.cpp) inside a namespace of its
// own, with everything in an unnamed namespace: nothing compiled for AVX can
// be merged with generic code at link time. Only lane_kernel.hpp is
// included: no Eigen, no standard headers with templates.
//
// Every lane computes the operations of the scalar formulas below, in their
// order, with one rounding each: core/CMakeLists.txt compiles these files
// with -ffp-contract=off, so a * b + c is never fused into one operation.
#ifndef PETUNE_LANE_NAMESPACE
#error "define PETUNE_LANE_NAMESPACE before including lane_kernel_impl.hpp"
#endif

#include "lane_kernel.hpp"

// Without AVX a 32-byte vector passes in memory, which GCC warns of as an ABI
// change: here every function taking one is internal and inlined.
#if defined(__clang__)
#pragma clang diagnostic ignored "-Wpsabi"
#elif defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace petune::internal::PETUNE_LANE_NAMESPACE {
namespace {

// kLanes doubles (GCC's vector extension: +, −, * lane by lane; a scalar
// operand is broadcast).
typedef double V __attribute__((vector_size(kLanes * sizeof(double))));

[[gnu::always_inline]] inline V Load(const double* p) {
  V v;
  __builtin_memcpy(&v, p, sizeof v);  // unaligned
  return v;
}
[[gnu::always_inline]] inline void Store(double* p, const V& v) {
  __builtin_memcpy(p, &v, sizeof v);
}
[[gnu::always_inline]] inline V Splat(double s) { return V{} + s; }

// The constant matrices of a group (LaneConstLayout).
enum class Mat { kA, kB, kAPlant, kBPlant, kC, kD, kE, kF, kCm, kDm, kFm, kK, kL };
// What a kernel knows of an entry of a constant matrix before the run, the
// same in all four lanes: nothing, or that it is exactly 0, 1 or −1.
enum class Entry { kAny, kZero, kOne, kMinusOne };
// The structures of the constants the kernels are specialised for. A
// product with an exact 0 adds ±0 to a finite sum, which leaves it as it is
// (up to the sign of a zero, which no comparison sees), and x · 1 = x,
// x · (−1) = −x exactly: skipping them gives the dense kernel's numbers.
//   kDense: nothing known (the terms of LaneTerms off when all zero).
//   kCompanion (m = ne = 1): A and the plant's A in companion form (row r <
//     n − 1 is e_{r+1}ᵀ), B = e_n, C = Cm = e_1ᵀ, F = −e_1ᵀ (e = y − v_1),
//     D = Dm = E = Fm = 0; K, L anything. The paper's followers, and
//     petune::generate's.
enum class Structure { kDense, kCompanion };

// Kernel for n states, m inputs, ne = ny outputs, nv = dim v, and the
// structure of the constants.
template <int kN, int kM, int kNE, int kNV, Structure kSt = Structure::kDense>
struct Lanes {
  static constexpr LaneDims kDims{kN, kM, kNE, kNE, kNV};
  static constexpr LaneConstLayout kC = ConstLayoutOf(kDims);
  static constexpr LaneHeldLayout kH = HeldLayoutOf(kDims);
  static constexpr LaneStateLayout kS = StateLayoutOf(kDims);
  static constexpr LaneOutLayout kO = OutLayoutOf(kDims);
  static constexpr int kZ = kN + kM;   // rows of Ẑ = col(X̂, Û)
  static constexpr int kR = kN + kNE;  // rows of the residual R

  // Entry (r, c) of a column-major matrix of `rows` rows at entry `at`.
  [[gnu::always_inline]] static V Const(const LaneGroupArgs& g, int at, int rows, int r, int c) {
    return Load(g.consts + kLanes * (at + c * rows + r));
  }
  static constexpr int RowsOf(Mat m) {
    switch (m) {
      case Mat::kC:
      case Mat::kD:
      case Mat::kF:
      case Mat::kCm:
      case Mat::kDm:
      case Mat::kFm:
        return kNE;
      case Mat::kK:
        return kM;
      default:
        return kN;
    }
  }
  static constexpr int ColsOf(Mat m) {
    switch (m) {
      case Mat::kB:
      case Mat::kBPlant:
      case Mat::kD:
      case Mat::kDm:
        return kM;
      case Mat::kE:
      case Mat::kF:
      case Mat::kFm:
        return kNV;
      case Mat::kL:
        return kNE;
      default:
        return kN;
    }
  }
  [[gnu::always_inline]] static int AtOf(const LaneGroupArgs& g, Mat m) {
    switch (m) {
      case Mat::kA:
        return kC.A;
      case Mat::kB:
        return kC.B;
      case Mat::kAPlant:
        return g.A_plant;
      case Mat::kBPlant:
        return g.B_plant;
      case Mat::kC:
        return kC.C;
      case Mat::kD:
        return kC.D;
      case Mat::kE:
        return kC.E;
      case Mat::kF:
        return kC.F;
      case Mat::kCm:
        return kC.Cm;
      case Mat::kDm:
        return kC.Dm;
      case Mat::kFm:
        return kC.Fm;
      case Mat::kK:
        return kC.K;
      case Mat::kL:
        return kC.L;
    }
    return 0;
  }
  // What the structure says of entry (r, c) of m.
  static constexpr Entry EntryOf(Mat m, int r, int c) {
    if constexpr (kSt == Structure::kCompanion) {
      switch (m) {
        case Mat::kA:
        case Mat::kAPlant:
          if (r == kN - 1) return Entry::kAny;
          return c == r + 1 ? Entry::kOne : Entry::kZero;
        case Mat::kB:
        case Mat::kBPlant:
          return r == kN - 1 ? Entry::kOne : Entry::kZero;
        case Mat::kC:
        case Mat::kCm:
          return c == 0 ? Entry::kOne : Entry::kZero;
        case Mat::kF:
          return c == 0 ? Entry::kMinusOne : Entry::kZero;
        case Mat::kD:
        case Mat::kDm:
        case Mat::kE:
        case Mat::kFm:
          return Entry::kZero;
        default:
          return Entry::kAny;
      }
    }
    return Entry::kAny;
  }
  static constexpr bool AllZero(Mat m) {
    for (int c = 0; c < ColsOf(m); ++c)
      for (int r = 0; r < RowsOf(m); ++r)
        if (EntryOf(m, r, c) != Entry::kZero) return false;
    return true;
  }
  // Whether the group has m's term: not when the structure or LaneTerms
  // says that every lane's m is zero.
  [[gnu::always_inline]] static bool Has(const LaneGroupArgs& g, Mat m) {
    if (AllZero(m)) return false;
    switch (m) {
      case Mat::kD:
        return g.terms.D;
      case Mat::kE:
        return g.terms.E;
      case Mat::kF:
        return g.terms.F;
      case Mat::kDm:
        return g.terms.Dm;
      case Mat::kFm:
        return g.terms.Fm;
      default:
        return true;
    }
  }
  // Whether the group's constants have the structure (every lane).
  static bool Fits(const LaneGroupArgs& g) {
    for (int k = 0; k <= static_cast<int>(Mat::kL); ++k) {
      const Mat m = static_cast<Mat>(k);
      for (int c = 0; c < ColsOf(m); ++c) {
        for (int r = 0; r < RowsOf(m); ++r) {
          const Entry e = EntryOf(m, r, c);
          if (e == Entry::kAny) continue;
          const double want = e == Entry::kZero ? 0.0 : e == Entry::kOne ? 1.0 : -1.0;
          const double* at = g.consts + kLanes * (AtOf(g, m) + c * RowsOf(m) + r);
          for (int l = 0; l < kLanes; ++l)
            if (at[l] != want) return false;
        }
      }
    }
    return true;
  }

  // A sum formed term by term in a fixed order, 0 before the first term;
  // `any` false: no term yet (once the loops are unrolled, mostly a
  // compile-time constant).
  struct Sum {
    V v{};
    bool any = false;
  };
  [[gnu::always_inline]] static V Value(const Sum& s) { return s.v; }
  // s + m(r, c) x, with what the structure knows of m(r, c): nothing for a
  // 0 (or a term the group lacks), no product for ±1.
  [[gnu::always_inline]] static void Add(Sum& s, const LaneGroupArgs& g, Mat m, int r, int c,
                                         const V& x) {
    if (!Has(g, m)) return;
    switch (EntryOf(m, r, c)) {
      case Entry::kZero:
        return;
      case Entry::kOne:
        s.v = s.any ? s.v + x : x;
        break;
      case Entry::kMinusOne:
        s.v = s.any ? s.v - x : -x;
        break;
      case Entry::kAny: {
        const V p = Const(g, AtOf(g, m), RowsOf(m), r, c) * x;
        s.v = s.any ? s.v + p : p;
        break;
      }
    }
    s.any = true;
  }
  // s + row r of m times x (ColsOf(m) entries), term by term.
  template <int kCols>
  [[gnu::always_inline]] static void AddRow(Sum& s, const LaneGroupArgs& g, Mat m, int r,
                                            const V* x) {
    static_assert(kCols > 0);
    for (int j = 0; j < kCols; ++j) Add(s, g, m, r, j, x[j]);
  }
  // s + entry (r, c) of M = [A B; C D] (eq:5) times x.
  [[gnu::always_inline]] static void AddM(Sum& s, const LaneGroupArgs& g, int r, int c,
                                          const V& x) {
    if (r < kN) {
      if (c < kN)
        Add(s, g, Mat::kA, r, c, x);
      else
        Add(s, g, Mat::kB, r, c - kN, x);
    } else {
      if (c < kN)
        Add(s, g, Mat::kC, r - kN, c, x);
      else
        Add(s, g, Mat::kD, r - kN, c - kN, x);
    }
  }
  // s − entry (r, c) of W = [E; F] (nothing for a 0).
  [[gnu::always_inline]] static V SubW(const LaneGroupArgs& g, int r, int c, const V& s) {
    const Mat m = r < kN ? Mat::kE : Mat::kF;
    const int rm = r < kN ? r : r - kN;
    if (!Has(g, m) || EntryOf(m, rm, c) == Entry::kZero) return s;
    return s - Const(g, AtOf(g, m), RowsOf(m), rm, c);
  }
  // Row r of the matrix at `at` (kRows × kCols) times x: M(r, 0) x[0] + …,
  // in that order (K and L, of no structure).
  template <int kRows, int kCols>
  [[gnu::always_inline]] static V Row(const LaneGroupArgs& g, int at, int r, const V* x) {
    V s = Const(g, at, kRows, r, 0) * x[0];
    for (int j = 1; j < kCols; ++j) s = s + Const(g, at, kRows, r, j) * x[j];
    return s;
  }
  // Row r of C x + D u + F v (eq:2), or of Cm x + Dm u + Fm v (eq:2-2).
  [[gnu::always_inline]] static V OutputRow(const LaneGroupArgs& g, Mat c, Mat d, Mat f, int r,
                                            const V* x, const V* u, const V* v) {
    Sum s;
    AddRow<kN>(s, g, c, r, x);
    AddRow<kM>(s, g, d, r, u);
    AddRow<kNV>(s, g, f, r, v);
    return Value(s);
  }
  [[gnu::always_inline]] static V Held(const LaneGroupArgs& g, int at) {
    return Load(g.held + kLanes * at);
  }

  // The lanes' states at `s` (the group's block of a stacked vector).
  struct States {
    V x[kN], xh[kN], vh[kNV], vb[kNV], Z[kZ * kNV], Sh[kNV * kNV];
  };
  [[gnu::always_inline]] static void LoadStates(const double* s, States& st) {
    for (int j = 0; j < kN; ++j) st.x[j] = Load(s + kLanes * (kS.x + j));
    for (int j = 0; j < kN; ++j) st.xh[j] = Load(s + kLanes * (kS.xh + j));
    for (int j = 0; j < kNV; ++j) st.vh[j] = Load(s + kLanes * (kS.vh + j));
    for (int j = 0; j < kNV; ++j) st.vb[j] = Load(s + kLanes * (kS.vb + j));
    for (int j = 0; j < kZ * kNV; ++j) st.Z[j] = Load(s + kLanes * (kS.Z + j));
  }

  // ω = K x̂ + (Û − K X̂) v̂ (eq:12-2).
  [[gnu::always_inline]] static void Omega(const LaneGroupArgs& g, const States& st, V* omega) {
    V G[kM * kNV];
    for (int c = 0; c < kNV; ++c) {
      for (int r = 0; r < kM; ++r) {
        V s = Const(g, kC.K, kM, r, 0) * st.Z[c * kZ + 0];
        for (int j = 1; j < kN; ++j) s = s + Const(g, kC.K, kM, r, j) * st.Z[c * kZ + j];
        G[c * kM + r] = st.Z[c * kZ + kN + r] - s;
      }
    }
    for (int r = 0; r < kM; ++r) {
      V s = Row<kM, kN>(g, kC.K, r, st.xh);
      for (int c = 0; c < kNV; ++c) s = s + G[c * kM + r] * st.vh[c];
      omega[r] = s;
    }
  }

  // The stage update of entry j of the block (see StageStep); kLast
  // returns the entry's new value.
  template <int kKind>
  [[gnu::always_inline]] static V Update(int j, const V& k, double a, double h6, double* out,
                                         double* y, double* acc) {
    double* const acc_j = acc + kLanes * j;
    double* const y_j = y + kLanes * j;
    if constexpr (kKind == static_cast<int>(StageKind::kFirst)) {
      Store(acc_j, k);
      Store(out + kLanes * j, Load(y_j) + a * k);
      return k;
    } else if constexpr (kKind == static_cast<int>(StageKind::kMiddle)) {
      Store(acc_j, Load(acc_j) + 2.0 * k);
      Store(out + kLanes * j, Load(y_j) + a * k);
      return k;
    } else {
      const V next = Load(y_j) + h6 * (Load(acc_j) + k);
      Store(y_j, next);
      return next;
    }
  }

  // One RK4 stage: the derivatives at `in` (eq:7-2-1, eq:6-1, eq:5, eq:12-2,
  // eq:2-1, eq:11, eq:5-1-1), each applied to out, y, acc at once; the last
  // stage then evaluates the outputs at the new y from its registers.
  template <int kKind>
  [[gnu::flatten]] static void Stage(const LaneGroupArgs& g, const double* in, double* out,
                                     double* y, double* acc, const StageStep& step,
                                     const LaneFollowerHeld* outputs, LaneInstant* instant) {
    const double a = step.a, h6 = step.h6;
    constexpr bool kFirstStage = kKind == static_cast<int>(StageKind::kFirst);
    constexpr bool kLast = kKind == static_cast<int>(StageKind::kLast);
    if (g.leader_S != nullptr) {
      // eq:1, v' = S v, with the operations of the simulator's LinearStage
      // (stacked_stage.hpp): one call fewer per stage.
      for (int r = 0; r < kNV; ++r) {
        double k = 0.0;
        for (int j = 0; j < kNV; ++j) k += g.leader_S[j * kNV + r] * in[j];
        if constexpr (kFirstStage) {
          acc[r] = k;
          out[r] = y[r] + a * k;
        } else if constexpr (!kLast) {
          acc[r] = acc[r] + 2.0 * k;
          out[r] = y[r] + a * k;
        } else {
          y[r] = y[r] + h6 * (acc[r] + k);
        }
      }
    }
    States next;  // kLast: the new states
    States st;
    LoadStates(in + g.block, st);
    double* const out_b = kLast ? nullptr : out + g.block;
    double* const y_b = y + g.block;
    double* const acc_b = acc + g.block;
    V v[kNV];
    for (int j = 0; j < kNV; ++j) v[j] = Splat(in[j]);

    // Ŝ(t̄), read once (the stores below may alias the held values for the
    // compiler, which would otherwise load it twice).
    V S_b[kNV * kNV];
    for (int j = 0; j < kNV * kNV; ++j) S_b[j] = Held(g, kH.S_b + j);
    // eq:7-2-1: v̄' = Ŝ(t̄) v̄.
    for (int r = 0; r < kNV; ++r) {
      V s = S_b[r] * st.vb[0];
      for (int j = 1; j < kNV; ++j) s = s + S_b[j * kNV + r] * st.vb[j];
      next.vb[r] = Update<kKind>(kS.vb + r, s, a, h6, out_b, y_b, acc_b);
    }
    // eq:6-1: v̂' = Ŝ(t̄) v̂ + μ2 (−degree v̄ + a_i0 v + Σ_j a_ij v̄_j), the
    // in-neighbours gathered slot by slot (a vector built from four loads:
    // four scalar stores read back as one vector would stall).
    V coupling[kNV];
    for (int r = 0; r < kNV; ++r)
      coupling[r] = Const(g, kC.neg_degree, 1, 0, 0) * st.vb[r] + Const(g, kC.a_i0, 1, 0, 0) * v[r];
    for (int k = 0; k < g.neighbour_slots; ++k) {
      for (int r = 0; r < kNV; ++r) {
        static_assert(kLanes == 4);
        const std::ptrdiff_t* at = g.neighbour_index + kLanes * (kNV * k + r);
        coupling[r] = coupling[r] + V{in[at[0]], in[at[1]], in[at[2]], in[at[3]]};
      }
    }
    for (int r = 0; r < kNV; ++r) {
      V s = S_b[r] * st.vh[0];
      for (int j = 1; j < kNV; ++j) s = s + S_b[j * kNV + r] * st.vh[j];
      next.vh[r] = Update<kKind>(kS.vh + r, s + g.mu2 * coupling[r], a, h6, out_b, y_b, acc_b);
    }

    // Ŝ' = Ŝ_i' is constant on the interval (eq:5-1-1), so RK4's stage points
    // are y + a_in Ŝ' and its step y + h/6 (((Ŝ' + 2 Ŝ') + 2 Ŝ') + Ŝ'): formed
    // here with exactly those operations (the same numbers as writing them to
    // `out` and `acc`, which nothing else reads for a lane group's Ŝ_i).
    V dSh[kNV * kNV], y_Sh[kNV * kNV];
    for (int j = 0; j < kNV * kNV; ++j) {
      dSh[j] = Held(g, kH.dS + j);
      y_Sh[j] = Load(y_b + kLanes * (kS.Sh + j));
      st.Sh[j] = kFirstStage ? y_Sh[j] : y_Sh[j] + step.a_in * dSh[j];
    }
    // eq:5 without Kronecker products: R = J Ẑ Ŝ − M Ẑ − W and
    // Ẑ' = −κ (Jᵀ R Ŝᵀ − Mᵀ R), J = [I 0; 0 0].
    V R[kR * kNV];
    for (int c = 0; c < kNV; ++c) {
      for (int r = 0; r < kR; ++r) {
        Sum MZ;
        for (int k = 0; k < kZ; ++k) AddM(MZ, g, r, k, st.Z[c * kZ + k]);
        V s;
        if (r < kN) {
          // −M Ẑ + (Ẑ Ŝ)(r, c): p − MZ is the number (−MZ) + p, one operation fewer.
          s = st.Z[r] * st.Sh[c * kNV];
          if (MZ.any) s = s - MZ.v;
          for (int j = 1; j < kNV; ++j) s = s + st.Z[j * kZ + r] * st.Sh[c * kNV + j];
        } else {
          s = -Value(MZ);
        }
        R[c * kR + r] = SubW(g, r, c, s);
      }
    }
    for (int c = 0; c < kNV; ++c) {
      for (int r = 0; r < kZ; ++r) {
        Sum MR;  // (Mᵀ R)(r, c)
        for (int k = 0; k < kR; ++k) AddM(MR, g, k, r, R[c * kR + k]);
        V s = Value(MR);
        if (r < kN) {
          for (int j = 0; j < kNV; ++j) s = s - R[j * kR + r] * st.Sh[j * kNV + c];
        }
        next.Z[c * kZ + r] =
            Update<kKind>(kS.Z + c * kZ + r, g.kappa * s, a, h6, out_b, y_b, acc_b);
      }
    }

    // eq:12-2, eq:10 / eq:10-2: the applied input and the observer's.
    V omega[kM], u[kM], u_obs[kM];
    Omega(g, st, omega);
    for (int j = 0; j < kM; ++j) {
      u[j] = g.petm_c ? Held(g, kH.u_held + j) : omega[j];
      u_obs[j] = g.petm_c ? (g.observer_omega ? omega[j] : Held(g, kH.u_sent + j)) : u[j];
    }
    // eq:2-1: x' = A x + B u + E v (the simulated plant's A, B).
    for (int r = 0; r < kN; ++r) {
      Sum s;
      AddRow<kN>(s, g, Mat::kAPlant, r, st.x);
      AddRow<kM>(s, g, Mat::kBPlant, r, u);
      AddRow<kNV>(s, g, Mat::kE, r, v);
      next.x[r] = Update<kKind>(kS.x + r, Value(s), a, h6, out_b, y_b, acc_b);
    }
    // eq:11: x̂' = A x̂ + B u_obs + E v̂ + (the correction held since τ_p).
    for (int r = 0; r < kN; ++r) {
      Sum s;
      AddRow<kN>(s, g, Mat::kA, r, st.xh);
      AddRow<kM>(s, g, Mat::kB, r, u_obs);
      AddRow<kNV>(s, g, Mat::kE, r, st.vh);
      next.xh[r] =
          Update<kKind>(kS.xh + r, Value(s) + Held(g, kH.corr + r), a, h6, out_b, y_b, acc_b);
    }
    if constexpr (kLast) {
      for (int j = 0; j < kNV * kNV; ++j) {
        const V sum = (dSh[j] + 2.0 * dSh[j]) + 2.0 * dSh[j];  // acc after three stages
        next.Sh[j] = y_Sh[j] + h6 * (sum + dSh[j]);
        Store(y_b + kLanes * (kS.Sh + j), next.Sh[j]);
      }
      // The leader's states are updated before the followers'.
      V v_next[kNV];
      for (int j = 0; j < kNV; ++j) v_next[j] = Splat(y[j]);
      V omega_next[kM], ym_next[kNE];
      OutputsOf(g, next, v_next, *outputs, omega_next, ym_next);
      AtInstant(g, next, S_b, omega_next, ym_next, *outputs, *instant);
    }
  }

  // What a comparison of two V gives: −1 in the lanes where it holds.
  using Mask = decltype(V{} <= V{});
  [[gnu::always_inline]] static bool AllOf(const Mask& m) {
    static_assert(kLanes == 4);
#if defined(__AVX__)
    // The lanes' sign bits in one instruction (GCC extracts each lane).
    return __builtin_ia32_movmskpd256(reinterpret_cast<V>(m)) == 0xf;
#else
    return (m[0] & m[1] & m[2] & m[3]) != 0;
#endif
  }
  // A sure "no" to sqrt(d2) > thr without the square root (it is long on the
  // path from one step to the next): true in the lanes where d2 < thr² with
  // a margin for the rounding of thr² (2^-48 ≫ the 2^-52 of two roundings);
  // then the exact sqrt(d2) < thr, and so is its rounding. Thresholds too
  // small to square without underflow (and negative ones) are never "no".
  [[gnu::always_inline]] static Mask SurelyBelow(const V& d2, const V& thr) {
    const V q = (thr * thr) * (1.0 - 0x1p-48);
    return (thr > Splat(0x1p-500)) & (d2 < q);
  }
  // sqrt of each lane (vector square roots: -fno-math-errno).
  [[gnu::always_inline]] static void Roots(const V& d2, double* d) {
    for (int l = 0; l < kLanes; ++l) d[l] = __builtin_sqrt(d2[l]);
  }

  // Every new state finite and at most `limit` in size (a NaN fails the
  // comparison), then LaneInstant's decisions at the instant, with the
  // operations of PetmA, PetmB, Correction and PetmC. The path where nothing
  // fires needs no square root and no selection: ψ_i and the corrections
  // are formed for it, and again only when a lane fires.
  [[gnu::always_inline]] static void AtInstant(const LaneGroupArgs& g, const States& st,
                                               const V* S_b, const V* omega, const V* ym,
                                               const LaneFollowerHeld& o, LaneInstant& in) {
    // The largest |x| of each lane, taken on the bit patterns without the
    // sign (non-negative integers ordered as the doubles they are, a NaN
    // above ∞; one instruction per state with AVX-512), then one
    // comparison: false for a NaN, else max |x| <= limit.
    const Mask kNoSign = Mask{} + 0x7fffffffffffffffLL;
    Mask big[2] = {reinterpret_cast<Mask>(st.x[0]) & kNoSign, Mask{}};
    int n = 1;
    const auto take = [&big, &n, &kNoSign](const V& x) {
      const Mask b = reinterpret_cast<Mask>(x) & kNoSign;
      Mask& m = big[n++ & 1];  // two chains
      m = m > b ? m : b;
    };
    for (int j = 1; j < kN; ++j) take(st.x[j]);
    for (int j = 0; j < kN; ++j) take(st.xh[j]);
    for (int j = 0; j < kNV; ++j) take(st.vh[j]), take(st.vb[j]);
    for (int j = 0; j < kZ * kNV; ++j) take(st.Z[j]);
    for (int j = 0; j < kNV * kNV; ++j) take(st.Sh[j]);
    const Mask largest = big[0] > big[1] ? big[0] : big[1];
    in.within = AllOf(reinterpret_cast<V>(largest) <= Splat(in.limit));
    if (in.decay == nullptr) return;
    // PETM-A (eq:26), as PetmADistances and PetmA.
    in.fire_a = 0;
    if (in.petm_a) {
      const V S2 = SquaredDistance<kNV * kNV>(st.Sh, S_b);
      const V v2 = SquaredDistance<kNV>(st.vh, st.vb);
      const V thr_S = Thresholds(g, kC.iota_S, kC.iota_S_bar, in.decay, g.decay_S);
      const V thr_v = Thresholds(g, kC.iota_v, kC.iota_v_bar, in.decay, g.decay_v);
      const Mask quiet_S = SurelyBelow(S2, thr_S), quiet_v = SurelyBelow(v2, thr_v);
      if (!AllOf(in.and_rule ? (quiet_S | quiet_v) : (quiet_S & quiet_v))) {
        Roots(S2, in.dS);
        Roots(v2, in.dv);
        const int fire_S = Above(in.dS, thr_S), fire_v = Above(in.dv, thr_v);
        in.fire_a = in.and_rule ? (fire_S & fire_v) : (fire_S | fire_v);
      }
    }
    // PETM-B (eq:26-1-1) on ψ = σ Fm v̄ − ρ F v̄ − y_m (eq:12), v̄ after the
    // broadcasts (which reset v̄_i to v̂_i), as Psi and PetmB.
    in.fire_b = 0;
    if (in.petm_b) {
      V vb[kNV];
      for (int j = 0; j < kNV; ++j) vb[j] = st.vb[j];
      if (in.fire_a != 0) {
        const Mask broadcast = MaskOf(in.fire_a);
        for (int j = 0; j < kNV; ++j) vb[j] = broadcast ? st.vh[j] : st.vb[j];
      }
      V psi[kNE];
      const V d2 = PsiOf(g, vb, ym, in.output_b, o, psi);
      const V thr = Thresholds(g, kC.iota_psi, kC.iota_psi_bar, in.decay, g.decay_psi);
      if (!AllOf(SurelyBelow(d2, thr))) {
        Roots(d2, in.distance_b);
        in.fire_b = Above(in.distance_b, thr);
        Scatter<kNE>(psi, o.psi);  // what CheckPetmB sends
      }
      if (in.correction) {
        // A sensor that fires sends ψ_i, and the observer holds it at once.
        V psi_held[kNE], u_obs[kM];
        Gather<kNE>(o.psi_held, psi_held);
        if (in.fire_b != 0) {
          const Mask sends = MaskOf(in.fire_b);
          for (int r = 0; r < kNE; ++r) psi_held[r] = sends ? psi[r] : psi_held[r];
        }
        if (in.from_omega) {
          for (int j = 0; j < kM; ++j) u_obs[j] = omega[j];
        } else {
          Gather<kM>(o.u_sent, u_obs);
        }
        CorrectionOf(g, st.xh, vb, u_obs, psi_held, in.held_corr);
      }
    }
    // PETM-C (eq:26-1-1-1), as PetmC.
    in.fire_c = 0;
    if (in.petm_c) {
      V sent[kM];
      Gather<kM>(o.u_sent, sent);
      const V d2 = SquaredDistance<kM>(omega, sent);
      const V thr = Thresholds(g, kC.iota_omega, kC.iota_omega_bar, in.decay, g.decay_omega);
      if (!AllOf(SurelyBelow(d2, thr))) {
        double distance[kLanes];
        Roots(d2, distance);
        in.fire_c = Above(distance, thr);
      }
    }
  }

  // ω, then e = C x + D u + F v and y_m = Cm x + Dm u + Fm v (eq:2, eq:2-2)
  // for the applied input u, ‖e‖ and ‖u‖².
  [[gnu::flatten]] static void EvaluateOutputs(const LaneGroupArgs& g, const double* y,
                                               const LaneFollowerHeld& o) {
    States st;
    LoadStates(y + g.block, st);
    V v[kNV];
    for (int j = 0; j < kNV; ++j) v[j] = Splat(y[j]);
    V omega[kM], ym[kNE];
    OutputsOf(g, st, v, o, omega, ym);
  }
  [[gnu::always_inline]] static void OutputsOf(const LaneGroupArgs& g, const States& st, const V* v,
                                               const LaneFollowerHeld& o, V* omega, V* ym) {
    V u[kM];
    Omega(g, st, omega);
    for (int j = 0; j < kM; ++j) u[j] = g.petm_c ? Held(g, kH.u_held + j) : omega[j];
    V e[kNE];
    V e2 = Splat(0.0), u2 = Splat(0.0);
    for (int r = 0; r < kNE; ++r) {
      e[r] = OutputRow(g, Mat::kC, Mat::kD, Mat::kF, r, st.x, u, v);
      e2 = r == 0 ? e[r] * e[r] : e2 + e[r] * e[r];
      ym[r] = OutputRow(g, Mat::kCm, Mat::kDm, Mat::kFm, r, st.x, u, v);
    }
    for (int j = 0; j < kM; ++j) u2 = j == 0 ? u[j] * u[j] : u2 + u[j] * u[j];
    // One vector square root for the four ‖e_i‖ (four scalar ones were a
    // twentieth of the run: each waits for the last).
    V e_norm;
    for (int l = 0; l < kLanes; ++l) e_norm[l] = __builtin_sqrt(e2[l]);
    for (int j = 0; j < kM; ++j) Store(o.out + kLanes * (kO.omega + j), omega[j]);
    for (int r = 0; r < kNE; ++r) {
      Store(o.out + kLanes * (kO.e + r), e[r]);
      Store(o.out + kLanes * (kO.ym + r), ym[r]);
    }
    Store(o.out + kLanes * kO.e_norm, e_norm);
    Store(o.out + kLanes * kO.u_squared_norm, u2);
  }

  // e^{−γt} of each lane's rate (LaneGroupArgs::decay_*).
  [[gnu::always_inline]] static V Decays(const double* decay, const int* index) {
    static_assert(kLanes == 4);
    return V{decay[index[0]], decay[index[1]], decay[index[2]], decay[index[3]]};
  }
  // The threshold ι e^{−γt} + ῑ of each lane (the scalar Threshold's operations).
  [[gnu::always_inline]] static V Thresholds(const LaneGroupArgs& g, int iota, int floor,
                                             const double* decay, const int* index) {
    return Const(g, iota, 1, 0, 0) * Decays(decay, index) + Const(g, floor, 1, 0, 0);
  }
  // Σ_r (a_r − b_r)², the sum in r order (as the scalar checks' norms).
  template <int kRows>
  [[gnu::always_inline]] static V SquaredDistance(const V* a, const V* b) {
    V d2 = Splat(0.0);
    for (int r = 0; r < kRows; ++r) {
      const V d = a[r] - b[r];
      d2 = r == 0 ? d * d : d2 + d * d;
    }
    return d2;
  }
  // All ones in lane l where bit l of `bits` is set.
  [[gnu::always_inline]] static Mask MaskOf(int bits) {
    Mask m;
    for (int l = 0; l < kLanes; ++l) m[l] = -((bits >> l) & 1);
    return m;
  }
  // Bit l set where a[l] > b[l].
  [[gnu::always_inline]] static int Above(const double* a, const V& b) {
    int bits = 0;
    for (int l = 0; l < kLanes; ++l) bits |= (a[l] > b[l] ? 1 : 0) << l;
    return bits;
  }

  // Entries 0..rows−1 of each lane's vector at p[l], as lanes.
  template <int kRows>
  [[gnu::always_inline]] static void Gather(double* const* p, V* out) {
    static_assert(kLanes == 4);
    for (int r = 0; r < kRows; ++r) out[r] = V{p[0][r], p[1][r], p[2][r], p[3][r]};
  }
  template <int kRows>
  [[gnu::always_inline]] static void Scatter(const V* in, double* const* p) {
    for (int l = 0; l < kLanes; ++l)
      for (int r = 0; r < kRows; ++r) p[l][r] = in[r][l];
  }

  // F v̄ and Fm v̄ (zero when the group has no such term).
  [[gnu::always_inline]] static void OutputMaps(const LaneGroupArgs& g, const V* vb, V* Fvb,
                                                V* Fmvb) {
    for (int r = 0; r < kNE; ++r) {
      Sum f, fm;
      AddRow<kNV>(f, g, Mat::kF, r, vb);
      AddRow<kNV>(fm, g, Mat::kFm, r, vb);
      Fvb[r] = Value(f);
      Fmvb[r] = Value(fm);
    }
  }

  // ψ = σ Fm v̄ − ρ F v̄ − y_m (eq:12) into psi, and PETM-B's squared
  // distance without noise: ‖ψ − ψ sent‖², or ‖y_m − y_m sent‖² (`output`).
  [[gnu::always_inline]] static V PsiOf(const LaneGroupArgs& g, const V* vb, const V* ym,
                                        bool output, const LaneFollowerHeld& o, V* psi) {
    V Fvb[kNE], Fmvb[kNE];
    OutputMaps(g, vb, Fvb, Fmvb);
    const V sigma = Const(g, kC.sigma, 1, 0, 0), rho = Const(g, kC.rho, 1, 0, 0);
    for (int r = 0; r < kNE; ++r) {
      V s = -ym[r];
      if (Has(g, Mat::kFm)) s = s + sigma * Fmvb[r];
      if (Has(g, Mat::kF)) s = s - rho * Fvb[r];
      psi[r] = s;
    }
    V sent[kNE];
    Gather<kNE>(output ? o.ym_sent : o.psi_sent, sent);
    return SquaredDistance<kNE>(output ? ym : psi, sent);
  }
  // ψ_i at y into each lane's FollowerHeld, and the distance.
  [[gnu::flatten]] static void Psi(const LaneGroupArgs& g, const double* y, bool output,
                                   const LaneFollowerHeld& o, double* distance) {
    const double* const b = y + g.block;
    V vb[kNV], ym[kNE], psi[kNE];
    for (int j = 0; j < kNV; ++j) vb[j] = Load(b + kLanes * (kS.vb + j));
    for (int r = 0; r < kNE; ++r) ym[r] = Load(o.out + kLanes * (kO.ym + r));
    const V d2 = PsiOf(g, vb, ym, output, o, psi);
    Scatter<kNE>(psi, o.psi);
    Roots(d2, distance);
  }

  // L (Cm x̂ + Dm u_obs + ρ F v̄ + (1 − σ) Fm v̄ + ψ(τ̄_q)) (eq:11).
  [[gnu::flatten]] static void Correction(const LaneGroupArgs& g, const double* y, bool from_omega,
                                          const LaneFollowerHeld& o, double* held_corr) {
    const double* const b = y + g.block;
    V xh[kN], vb[kNV], u_obs[kM], psi_held[kNE];
    for (int j = 0; j < kN; ++j) xh[j] = Load(b + kLanes * (kS.xh + j));
    for (int j = 0; j < kNV; ++j) vb[j] = Load(b + kLanes * (kS.vb + j));
    if (from_omega) {
      for (int j = 0; j < kM; ++j) u_obs[j] = Load(o.out + kLanes * (kO.omega + j));
    } else {
      Gather<kM>(o.u_sent, u_obs);
    }
    Gather<kNE>(o.psi_held, psi_held);
    CorrectionOf(g, xh, vb, u_obs, psi_held, held_corr);
  }
  [[gnu::always_inline]] static void CorrectionOf(const LaneGroupArgs& g, const V* xh, const V* vb,
                                                  const V* u_obs, const V* psi_held,
                                                  double* held_corr) {
    V Fvb[kNE], Fmvb[kNE], innovation[kNE];
    OutputMaps(g, vb, Fvb, Fmvb);
    const V sigma = Const(g, kC.sigma, 1, 0, 0), rho = Const(g, kC.rho, 1, 0, 0);
    for (int r = 0; r < kNE; ++r) {
      Sum Cx;
      AddRow<kN>(Cx, g, Mat::kCm, r, xh);
      AddRow<kM>(Cx, g, Mat::kDm, r, u_obs);
      V s = Value(Cx);
      if (Has(g, Mat::kF)) s = s + rho * Fvb[r];
      if (Has(g, Mat::kFm)) s = s + (1.0 - sigma) * Fmvb[r];
      innovation[r] = s + psi_held[r];
    }
    for (int r = 0; r < kN; ++r) Store(held_corr + kLanes * r, Row<kN, kNE>(g, kC.L, r, innovation));
  }

  // The kernels with a structure for these dimensions (none specialises
  // another's: the dense kernel is the one they are looked up from).
  static constexpr bool kCompanionKernel = kM == 1 && kNE == 1 && (kN == 2 || kN == 3);
  static const LaneKernel* Structured(const LaneGroupArgs& g);
  [[gnu::flatten]] static void Step(const LaneGroupArgs& g, double* y, double* acc,
                                    double* point_a, double* point_b, const StageStep* steps,
                                    const LaneFollowerHeld* outputs, LaneInstant* instant) {
    Stage<static_cast<int>(StageKind::kFirst)>(g, y, point_a, y, acc, steps[0], outputs, instant);
    Stage<static_cast<int>(StageKind::kMiddle)>(g, point_a, point_b, y, acc, steps[1], outputs,
                                                instant);
    Stage<static_cast<int>(StageKind::kMiddle)>(g, point_b, point_a, y, acc, steps[2], outputs,
                                                instant);
    Stage<static_cast<int>(StageKind::kLast)>(g, point_a, nullptr, y, acc, steps[3], outputs,
                                              instant);
  }

  static constexpr LaneKernel kKernel{
      {&Stage<static_cast<int>(StageKind::kFirst)>, &Stage<static_cast<int>(StageKind::kMiddle)>,
       &Stage<static_cast<int>(StageKind::kLast)>},
      &Step,
      &EvaluateOutputs,
      &Psi,
      &Correction,
      &Structured,
      PETUNE_LANE_INSTRUCTION_SET,
      kSt == Structure::kCompanion ? "companion" : "dense"};
};

template <int kN, int kM, int kNE, int kNV, Structure kSt>
const LaneKernel* Lanes<kN, kM, kNE, kNV, kSt>::Structured(const LaneGroupArgs& g) {
  if constexpr (kSt == Structure::kDense && kCompanionKernel) {
    using Companion = Lanes<kN, kM, kNE, kNV, Structure::kCompanion>;
    if (Companion::Fits(g)) return &Companion::kKernel;
  }
  return &kKernel;
}

template <int kNV>
const LaneKernel* FindForNv(const LaneDims& d) {
  const auto by_e = [&]<int kN, int kM>() -> const LaneKernel* {
    if (d.ne == 1) return &Lanes<kN, kM, 1, kNV>::kKernel;
    if constexpr (kN >= 2) {
      if (d.ne == 2) return &Lanes<kN, kM, 2, kNV>::kKernel;
    }
    return nullptr;
  };
  const auto by_m = [&]<int kN>() -> const LaneKernel* {
    if (d.m == 1) return by_e.template operator()<kN, 1>();
    if constexpr (kN >= 2) {
      if (d.m == 2) return by_e.template operator()<kN, 2>();
    }
    return nullptr;
  };
  switch (d.n) {
    case 1:
      return by_m.template operator()<1>();
    case 2:
      return by_m.template operator()<2>();
    case 3:
      return by_m.template operator()<3>();
    case 4:
      return by_m.template operator()<4>();
  }
  return nullptr;
}

}  // namespace

const LaneKernel* Find(const LaneDims& d) {
  if (d.ne != d.ny) return nullptr;
  switch (d.nv) {
    case 1:
      return FindForNv<1>(d);
    case 2:
      return FindForNv<2>(d);
    case 3:
      return FindForNv<3>(d);
  }
  return nullptr;
}

}  // namespace petune::internal::PETUNE_LANE_NAMESPACE
