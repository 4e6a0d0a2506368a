// The theory of "Periodic event-triggered output regulation for linear
// multi-agent systems" (docs/design.md §2): assumption checks, the sampling-period
// bounds, the ultimate-bound estimate φ_i8 and the verdict "certified".
// Equation labels (eq:10-1, …) are the paper's LaTeX \label's.
//
// Plain result structs, no printing (the CLI formats them). Invalid input
// (sizes, non-positive constants) throws petune::InputError; a failed
// assumption or a meaningless bound (δ ≥ 1, a singular Lyapunov equation, a
// non-positive denominator) is *reported* in the result, never thrown.
//
// Norms are spectral (2-norm) throughout, as the paper's Notations say;
// Frobenius only where the paper writes ‖·‖_F.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include "petune/core/model.hpp"
#include "petune/theory/graph_algebra.hpp"

namespace petune::theory {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------
// Tolerances of the numerical tests (all relative to the size of the data).

// PBH rank test: mode λ is uncontrollable when
// σ_min([A − λI, B]) ≤ kPbhTolerance · max(1, ‖[A B]‖) (dually for (Cm, A)).
inline constexpr double kPbhTolerance = 1e-8;
// A mode must be controllable / observable unless it is asymptotically
// stable: Re λ < −kModeStabilityTolerance · max(1, ‖A‖).
inline constexpr double kModeStabilityTolerance = 1e-9;
// Leader (Assumption 2): λ(S) is on the imaginary axis when
// |Re λ| ≤ kImaginaryAxisTolerance · max(1, ‖S‖). Eigenvalues closer than
// kEigenvalueClusterTolerance · max(1, ‖S‖) are one multiple eigenvalue; its
// geometric multiplicity counts singular values of S − λI below
// kRankTolerance · max(1, ‖S‖).
inline constexpr double kImaginaryAxisTolerance = 1e-8;
inline constexpr double kEigenvalueClusterTolerance = 1e-6;
inline constexpr double kRankTolerance = 1e-8;
// S is skew-symmetric when ‖S + Sᵀ‖_F ≤ kSkewTolerance · max(1, ‖S‖_F).
inline constexpr double kSkewTolerance = 1e-12;
// Regulator equations (eq:4-1) are solvable when the least-squares residual
// satisfies ‖𝒜χ − β‖ ≤ kRegulatorTolerance · max(1, ‖𝒜‖‖χ‖ + ‖β‖).
inline constexpr double kRegulatorTolerance = 1e-9;

// ---------------------------------------------------------------------------
// One named assumption or bound, as reported by `petune check`.
//
// Names (stable identifiers; `follower` 0 = global):
//   spanning_tree            graph has a directed spanning tree rooted at the
//                            leader (Assumption 1, −H Hurwitz)
//   leader_neutrally_stable  S neutrally stable (Assumption 2)
//   leader_skew_symmetric    note: Sᵀ = −S, used by Appendix A, step 5
//   stabilisable, detectable (A_i, B_i), (C_mi, A_i) — PBH tests
//   regulator_equations      eq:4-1 solvable
//   A_BK_hurwitz, A_LCm_hurwitz   A_i + B_i K_i, A_i + L_i C_mi Hurwitz
//   T_max                    T < T_max (eq:10-1)
//   Ts_max                   𝒯^i below the eq:16-1 bound
//   Ts_max_petm_c            PETM-C on: 𝒯^i below min(eq:16-1, eq:16-1-2-1)
//   phi8                     PETM-C on, note: φ_i8 (eq:phi8) is meaningful
struct Check {
  std::string name;
  int follower = 0;  // 1..N; 0 = global
  bool passed = false;
  bool required = true;  // false: a note, reported but not part of the verdict
  double value = kNaN;   // the number tested (for bounds: the design's value)
  double limit = kNaN;   // what it is tested against (for bounds: the bound)
  double margin = kNaN;  // bounds: 1 − value/limit (a fraction); NaN otherwise
  std::string label;     // what is tested, e.g. "T < T_max (eq:10-1)"
  std::string message;   // one line with the numbers; names the follower
};

// ---------------------------------------------------------------------------
// Assumptions.

// PBH test of one pair. Stabilisability of (A, B): rank [A − λI, B] = n for
// every eigenvalue λ of A that is not asymptotically stable.
struct PbhTest {
  bool passed = true;
  double min_sigma = kInf;  // smallest σ_min over the tested modes (inf: none tested)
  double tolerance = 0.0;   // absolute threshold used (kPbhTolerance · scale)
  std::vector<std::complex<double>> failing_modes;  // uncontrollable / unobservable
};
PbhTest StabilisabilityTest(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);
// Detectability of (C_m, A): rank [A − λI; C_m] = n, the dual test.
PbhTest DetectabilityTest(const Eigen::MatrixXd& Cm, const Eigen::MatrixXd& A);

struct GraphTest {
  bool spanning_tree = false;
  std::vector<int> unreachable;    // followers (1-based) the leader cannot reach
  double abscissa_minus_H = kNaN;  // max Re λ(−H): < 0 iff −H Hurwitz (Lemma 1)
};
GraphTest GraphSpanningTreeTest(const System& system);
// The same with the path of max Re λ(−H) chosen by `algebra` (graph_algebra.hpp).
GraphTest GraphSpanningTreeTest(const System& system, const GraphAlgebraOptions& algebra);

struct LeaderTest {
  bool neutrally_stable = false;  // both of the following
  bool on_imaginary_axis = false;
  bool semi_simple = false;
  double max_abs_real_part = kNaN;  // max |Re λ(S)|
  bool skew_symmetric = false;
  double skew_residual = kNaN;  // ‖S + Sᵀ‖_F
  std::string detail;           // why S is not neutrally stable ("" when it is)
};
LeaderTest LeaderNeutralStabilityTest(const Eigen::MatrixXd& S);

// Solution of the regulator equations (eq:4-1)
//   X S = A X + B U + E,  0 = C X + D U + F,
// written as 𝒜χ = β with 𝒜 = Sᵀ ⊗ [I 0; 0 0] − I ⊗ [A B; C D],
// χ = vec(col(X, U)), β = vec(col(E, F)) and solved in the least-squares
// sense (minimum norm when the solution is not unique).
struct RegulatorSolution {
  Eigen::MatrixXd X;  // n × nv
  Eigen::MatrixXd U;  // m × nv
  bool solvable = false;
  bool unique = false;
  double residual = kNaN;  // ‖𝒜χ − β‖ / max(1, ‖𝒜‖‖χ‖ + ‖β‖)
};
RegulatorSolution SolveRegulatorEquations(const Eigen::MatrixXd& S, const Eigen::MatrixXd& A,
                                          const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                                          const Eigen::MatrixXd& D, const Eigen::MatrixXd& E,
                                          const Eigen::MatrixXd& F);
RegulatorSolution SolveRegulatorEquations(const Eigen::MatrixXd& S, const FollowerModel& follower);

struct FollowerAssumptions {
  PbhTest stabilisability;  // (A_i, B_i)
  PbhTest detectability;    // (C_mi, A_i)
  RegulatorSolution regulator;
  double abscissa_A_BK = kNaN;   // spectral abscissa of A_i + B_i K_i
  double abscissa_A_LCm = kNaN;  // spectral abscissa of A_i + L_i C_mi
};

struct AssumptionReport {
  GraphTest graph;
  LeaderTest leader;
  std::vector<FollowerAssumptions> followers;
  std::vector<Check> checks;  // one per assumption (per follower where it applies)
  bool passed() const;        // every required check passed
};
AssumptionReport CheckAssumptions(const Problem& problem);
AssumptionReport CheckAssumptions(const Problem& problem, const GraphAlgebraOptions& algebra);

// ---------------------------------------------------------------------------
// Sampling-period bounds.

// eq:10-1: T_max = 1 / (μ_max (‖P H‖ + 1) ‖H‖), P H + Hᵀ P = 2I, on the
// dense H (for large graphs: ComputeTMax(system, ...), graph_algebra.hpp).
// Throws NumericalError when −H is not Hurwitz (no positive definite P).
double TMax(const Eigen::MatrixXd& H, double mu_max);

// δ(𝒯) = 𝒯 ‖A_cl‖ e^{‖A‖𝒯}: δ_i3 (A_cl = A + L C_m, eq:16-1) and
// δ_i4 (A_cl = A + B K, eq:16-1-2-1, eq:64-1).
double SamplingDelta(double Ts, double norm_A, double norm_A_cl);
// Left side of eq:16-1 / eq:16-1-2-1: gain · δ/(1 − δ) (+inf when δ ≥ 1),
// gain = ‖Q_i L_i C_mi‖ or ‖R_i B_i K_i‖.
double SamplingCondition(double Ts, double norm_A, double norm_A_cl, double gain);
// The supremum of the 𝒯 with SamplingCondition(𝒯) < rhs, in closed form:
//   gain·δ/(1−δ) < rhs ⇔ δ < c = rhs/(rhs + gain)
//   ⇔ ‖A‖𝒯 e^{‖A‖𝒯} < ‖A‖c/‖A_cl‖ ⇔ 𝒯 < W0(‖A‖ c/‖A_cl‖)/‖A‖,
// with the limit c/‖A_cl‖ for ‖A‖ = 0 (W0 = principal Lambert W).
double SamplingPeriodMax(double norm_A, double norm_A_cl, double gain, double rhs = 1.0);

struct SamplingBound {
  double Ts_max = kNaN;
  double norm_A = kNaN;      // ‖A_i‖
  double norm_A_cl = kNaN;   // ‖A_i + L_i C_mi‖ or ‖A_i + B_i K_i‖
  double gain = kNaN;        // ‖Q_i L_i C_mi‖ or ‖R_i B_i K_i‖
  Eigen::MatrixXd lyapunov;  // Q_i or R_i (… = −2I)
};
// eq:16-1. Throws NumericalError when A + L Cm is not Hurwitz.
SamplingBound SensorSamplingBound(const Eigen::MatrixXd& A, const Eigen::MatrixXd& L,
                                  const Eigen::MatrixXd& Cm);
// eq:16-1-2-1. Throws NumericalError when A + B K is not Hurwitz.
SamplingBound ActuatorSamplingBound(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                    const Eigen::MatrixXd& K);
double SensorPeriodMax(const Eigen::MatrixXd& A, const Eigen::MatrixXd& L,
                       const Eigen::MatrixXd& Cm);
double ActuatorPeriodMax(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                         const Eigen::MatrixXd& K);

// ---------------------------------------------------------------------------
// Ultimate bound φ_i8 (eq:phi1 … eq:phi8, Appendix D), PETM-C on.
//
// The printed formulas and the number the paper reports (max_i φ_i8 ≤ 0.43
// for its example) disagree; docs/theory.md has the investigation:
//  * eq:phi3 is printed without a square root, but eq:61-2 and eq:63-2 give
//    ‖x̃_i‖² ≤ λmax(Q)φ_i2 / (λmin(Q)(1 − ‖QLC_m‖δ_x̃ − ζ1 − ε)), so φ_i3
//    bounds ‖x̃_i‖ only with the √ (as eq:phi7 has). With the √ the example
//    gives 0.4307 (the paper's 0.43); as printed 0.1125.
//  * eq:phi6 has ‖R_i φ_i4‖ where eq:62 (ẋ̄ = … + B_i 𝒰_i) gives ‖R_i B_i‖φ_i4.
//  * Appendix D writes R_i(A+BK) + (A+BK)ᵀR_i = 2I; eq:16-1-2-1's remark has
//    −2I, the only sign that gives R_i > 0 and V̇ = −‖x̄‖² + …; −2I is used.
enum class PhiReading {
  kPaper,    // reproduces the paper's 0.43: φ_i3 with the √, eq:phi6 as printed
  kPrinted,  // every formula exactly as typeset (φ_i3 without √)
  kDerived,  // kPaper with ‖R_i B_i‖φ_i4 in φ_i6, as the proof's steps give
};
const char* ToString(PhiReading reading);
// Every reading, in the order --help and error messages list them.
inline constexpr PhiReading kPhiReadings[] = {PhiReading::kPaper, PhiReading::kPrinted,
                                              PhiReading::kDerived};

// The knobs behind the readings (also used to investigate further readings).
struct PhiOptions {
  bool phi3_sqrt = true;       // φ_i3 = √(…) (eq:61-2, eq:63-2) vs as printed
  bool phi6_RB = false;        // ‖R_i B_i‖φ_i4 vs ‖R_i‖φ_i4 (printed)
  double lyapunov_rhs = -2.0;  // Q_i(A+LC) + (A+LC)ᵀQ_i = rhs·I, same for R_i
};
PhiOptions OptionsFor(PhiReading reading);

struct UltimateBoundInputs {
  double Ts = kNaN;             // 𝒯^i
  double iota_psi_bar = 0.0;    // ῑ_ψ (eq:17-2-1)
  double iota_omega_bar = 0.0;  // ῑ_ω (eq:26-1-1-1-1)
  double epsilon = 0.01;        // ε
  double zeta1 = 0.4;           // ζ1 (Young's inequality, eq:62-2)
  double zeta2 = 1.0;           // ζ2: ‖v(τ_p) − v(t)‖ ≤ ζ2 𝒯 (eq:aa)
  double zeta3 = 0.4;           // ζ3 (Young's inequality, eq:74)
};

struct UltimateBound {
  bool meaningful = false;
  std::string message;                              // why not, when not meaningful
  double delta_3 = kNaN, delta_4 = kNaN;            // eq:16-1 / eq:64-1 at 𝒯^i
  double delta_x_tilde = kNaN, delta_x_bar = kNaN;  // eq:34-1-1, eq:34-1-1-1
  double denominator_tilde = kNaN;  // 1 − ‖QLCm‖δ_x̃ − ζ1 − ε (must be > 0)
  double denominator_bar = kNaN;    // 1 − ‖RBK‖δ_x̄ − ζ3 − ε (must be > 0)
  double phi_1 = kNaN, phi_2 = kNaN, phi_3 = kNaN, phi_4 = kNaN;
  double phi_5 = kNaN, phi_6 = kNaN, phi_7 = kNaN, phi_8 = kNaN;
};
// φ_i8 for one follower; U is its regulator solution U_i (m × nv).
UltimateBound UltimateBoundEstimate(const FollowerModel& follower, const Eigen::MatrixXd& K,
                                    const Eigen::MatrixXd& L, const Eigen::MatrixXd& U,
                                    const UltimateBoundInputs& inputs,
                                    const PhiOptions& options = {});

// ζ2 derived from the leader: an upper bound of sup_t ‖S v(t)‖ ≥ ‖v̇‖, so that
// ‖v(τ_p) − v(t)‖ ≤ ζ2 𝒯 (eq:aa). Exact (‖S v0‖) for skew-symmetric S;
// otherwise ‖V‖·‖Λ V⁻¹ v0‖ from S = V Λ V⁻¹. +inf when S is not neutrally stable.
double DeriveZeta2(const LeaderModel& leader);

// ---------------------------------------------------------------------------
// All bounds of a problem.

struct FollowerBounds {
  double Ts = kNaN;               // the design's 𝒯^i
  SamplingBound sensor;           // eq:16-1
  SamplingBound actuator;         // eq:16-1-2-1
  double Ts_max = kNaN;           // eq:16-1
  double Ts_max_actuator = kNaN;  // eq:16-1-2-1 alone
  double Ts_max_petm_c = kNaN;    // min of both (PETM-C on)
  std::string petm_c_binding;     // "eq:16-1" or "eq:16-1-2-1": which one binds
  double delta_3 = kNaN;          // δ_i3(𝒯^i)
  double delta_4 = kNaN;          // δ_i4(𝒯^i)
  std::string sensor_error;       // why eq:16-1 has no value ("" when it has)
  std::string actuator_error;     // why eq:16-1-2-1 has no value
  UltimateBound phi;              // eq:phi1 … eq:phi8
};

struct BoundsReport {
  double T = kNaN;       // the design's PETM-A period
  double mu_max = kNaN;  // max(μ1, μ2)
  double T_max = kNaN;   // eq:10-1
  double norm_H = kNaN, norm_PH = kNaN;
  Eigen::MatrixXd P;    // P H + Hᵀ P = 2I: dense path only (empty on the structured path)
  std::string T_error;  // why T_max has no value ("" when it has)
  // How T_max was computed: the path, the method and its tolerance
  // (TMaxDetails::Method; "" when T_max has no value).
  std::string T_method;
  AlgebraPath T_path = AlgebraPath::kAuto;  // kDense or kStructured once computed
  double T_lyapunov_residual = kNaN;        // TMaxDetails::lyapunov_residual
  bool petm_c = false;
  double zeta2 = kNaN;  // the ζ2 used (given or derived)
  PhiReading reading = PhiReading::kPaper;
  std::vector<FollowerBounds> followers;
  double phi8_max = kNaN;  // max_i φ_i8 (NaN when any is meaningless)
  std::vector<Check> checks;
  bool passed() const;  // every required check passed
};
BoundsReport ComputeBounds(const Problem& problem, PhiReading reading = PhiReading::kPaper);
// `algebra` picks the dense or structured path of the graph's quantities
// (T_max, ‖H‖, ‖PH‖, P); the default picks by N.
BoundsReport ComputeBounds(const Problem& problem, PhiReading reading,
                           const GraphAlgebraOptions& algebra);

// ---------------------------------------------------------------------------
// The verdict.

struct CertificationReport {
  AssumptionReport assumptions;
  BoundsReport bounds;
  std::vector<Check> checks;  // assumptions' checks, then the bounds'
  bool certified = false;     // every required check passed
  // Outside the verdict: designs the paper's bounds allow that behave
  // badly (ThresholdDecayWarnings); one line each.
  std::vector<std::string> warnings;

  // The required checks that failed (empty when certified).
  std::vector<Check> Failures() const;
  // One line: "certified" or "not certified: <message>; <message>; …".
  std::string BriefReport() const;
};
CertificationReport Certify(const Problem& problem, PhiReading reading = PhiReading::kPaper);

// PETM-A's thresholds ι_S e^{−γ_S t}, ι_v e^{−γ_v t} (eq:9, eq:10-3) shrink
// at rate γ; the distributed observer's errors at most at μ1 · min Re λ(H)
// for Ŝ_i (Appendix A, step 2: s̃' = −μ1 (H ⊗ I) s̃ + event errors) and
// min(μ1, μ2) · min Re λ(H) for v̂_i (eq:6-1, driven by Ŝ_i's error). A γ
// above its rate lets the estimates' changes outgrow the threshold, and
// PETM-A then broadcasts at nearly every instant late in a run (a ring of 6:
// 17 196 messages with γ = 1 against μ λ = 0.36). Theorem 1 holds for any
// γ > 0, so this is a warning, not a check: one line per decay rate that
// some follower exceeds, naming the followers and the rate to stay below.
// `min_re_lambda_H` is −GraphTest::abscissa_minus_H; NaN (not computed)
// gives none.
std::vector<std::string> ThresholdDecayWarnings(const Problem& problem, double min_re_lambda_H);
CertificationReport Certify(const Problem& problem, PhiReading reading,
                            const GraphAlgebraOptions& algebra);

}  // namespace petune::theory
