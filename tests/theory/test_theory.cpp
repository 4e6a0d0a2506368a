// petune::theory: assumption checks, bounds (eq:10-1, eq:16-1, eq:16-1-2-1),
// the φ_i8 readings (eq:phi1 … eq:phi8) and the parameterisations (one
// file: each test is short and against a closed form; splitting it would
// only scatter the shared fixtures).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "petune/core/errors.hpp"
#include "petune/core/internal/eigen_solvers.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/theory/internal/lambert_w.hpp"
#include "petune/theory/internal/lyapunov.hpp"
#include "petune/theory/parameterisation.hpp"
#include "petune/theory/theory.hpp"

namespace petune::theory {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

MatrixXd M(int rows, int cols, std::initializer_list<double> values) {
  MatrixXd out(rows, cols);
  auto it = values.begin();
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) out(i, j) = *it++;
  }
  return out;
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

const Check* Find(const std::vector<Check>& checks, const std::string& name, int follower = 0) {
  for (const Check& c : checks) {
    if (c.name == name && c.follower == follower) return &c;
  }
  return nullptr;
}

// The paper's Section 4.2 run: PETM-C on, ῑ_ψ = ῑ_ω = 0.001, 𝒯 = 0.01 and
// the theory defaults ε = 0.01, ζ1 = 0.4, ζ2 = 1, ζ3 = 0.4.
Problem PaperPetmCProblem() {
  Problem p = PaperExampleProblem();
  p.design.petm_c = true;
  for (FollowerDesign& d : p.design.followers) {
    d.iota_psi_bar = 0.001;
    d.iota_omega_bar = 0.001;
    d.Ts = 0.01;
  }
  return p;
}

double MaxPhi8(const Problem& problem, const PhiOptions& options) {
  double worst = 0.0;
  for (int i = 0; i < problem.system.N(); ++i) {
    const FollowerModel& f = problem.system.followers[i];
    const FollowerDesign& d = problem.design.followers[i];
    const RegulatorSolution reg = SolveRegulatorEquations(problem.system.leader.S, f);
    UltimateBoundInputs in;
    in.Ts = d.Ts;
    in.iota_psi_bar = d.iota_psi_bar;
    in.iota_omega_bar = d.iota_omega_bar;
    in.epsilon = problem.theory.epsilon;
    in.zeta1 = problem.theory.zeta1;
    in.zeta2 =
        problem.theory.derive_zeta2 ? DeriveZeta2(problem.system.leader) : problem.theory.zeta2;
    in.zeta3 = problem.theory.zeta3;
    const UltimateBound b = UltimateBoundEstimate(f, d.K, d.L, reg.U, in, options);
    if (!b.meaningful) return kNaN;
    worst = std::max(worst, b.phi_8);
  }
  return worst;
}

// ---------------------------------------------------------------------------
// Lambert W

TEST(LambertW, KnownValues) {
  EXPECT_DOUBLE_EQ(LambertW0(0.0), 0.0);
  EXPECT_NEAR(LambertW0(1.0), 0.5671432904097838, 1e-15);
  EXPECT_NEAR(LambertW0(std::exp(1.0)), 1.0, 1e-15);
  EXPECT_NEAR(LambertW0(-std::exp(-1.0)), -1.0, 1e-7);  // square-root branch point
  EXPECT_NEAR(LambertW0(10.0), 1.7455280027406994, 1e-14);
  EXPECT_NEAR(LambertW0(-0.2), -0.2591711018190737, 1e-15);
  EXPECT_NEAR(LambertW0(1e10), 20.02868541330495, 1e-12);
  EXPECT_NEAR(LambertW0(1e-12), 1e-12 - 1e-24, 1e-30);
  EXPECT_TRUE(std::isinf(LambertW0(kInf)));
}

TEST(LambertW, InvertsWExpW) {
  for (double x : {-0.36, -0.3, -0.1, 1e-6, 0.01, 0.3, 2.0, 3.0, 7.5, 100.0, 1e5, 1e200}) {
    const double w = LambertW0(x);
    if (x < 10.0) {
      EXPECT_NEAR(w * std::exp(w), x, 2e-15 * std::max(1.0, std::fabs(x))) << "x = " << x;
    } else {  // w e^w amplifies w's rounding by w; compare logarithms instead
      EXPECT_NEAR(w + std::log(w), std::log(x), 1e-15 * std::log(x)) << "x = " << x;
    }
    EXPECT_GE(w, -1.0);
  }
}

TEST(LambertW, RejectsOutsideDomain) {
  EXPECT_THROW(LambertW0(-0.5), InputError);
  EXPECT_THROW(LambertW0(std::nan("")), InputError);
}

// ---------------------------------------------------------------------------
// Lyapunov (SB03MD)

TEST(Lyapunov, RandomStableMatricesSatisfyTheirEquation) {
  std::mt19937 rng(20240611);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + trial % 8;
    MatrixXd A(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) A(i, j) = normal(rng);
    }
    // Shift to make A Hurwitz with some margin.
    A -= (SpectralAbscissa(A) + 0.5) * MatrixXd::Identity(n, n);
    ASSERT_LT(SpectralAbscissa(A), 0.0);
    MatrixXd G(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) G(i, j) = normal(rng);
    }
    const MatrixXd C =
        trial % 2 == 0 ? MatrixXd(-2.0 * MatrixXd::Identity(n, n)) : MatrixXd(G + G.transpose());
    const LyapunovSolution s = SolveLyapunov(A, C);
    EXPECT_LT((A.transpose() * s.X + s.X * A - C).norm(), 1e-10) << "trial " << trial;
    EXPECT_LT(s.residual, 1e-10);
    EXPECT_LT((s.X - s.X.transpose()).norm(), 1e-12);
    if (trial % 2 == 0) {  // −2I with A Hurwitz: X positive definite
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixXd>(s.X).eigenvalues().minCoeff(), 0.0);
    }
  }
}

TEST(Lyapunov, SingularEquationIsANumericalError) {
  // λ = 1 and λ = −1: A and −Aᵀ share eigenvalues.
  const MatrixXd A = M(2, 2, {1, 0, 0, -1});
  EXPECT_THROW(SolveLyapunov(A, MatrixXd::Identity(2, 2)), NumericalError);
  EXPECT_THROW(SolveLyapunov(MatrixXd::Zero(2, 2), MatrixXd::Identity(2, 2)), NumericalError);
  EXPECT_THROW(SolveLyapunov(A, MatrixXd::Identity(3, 3)), InputError);
}

TEST(Lyapunov, AppendixDPlusTwoIGivesANegativeDefiniteR) {
  // Appendix D prints R(A+BK) + (A+BK)ᵀR = 2I; with A + BK Hurwitz that R is
  // negative definite, so the −2I of eq:16-1-2-1's remark is the one meant.
  const Problem p = PaperExampleProblem();
  const MatrixXd A_cl = p.system.followers[0].A + p.system.followers[0].B * p.design.followers[0].K;
  const MatrixXd R_plus = LyapunovMatrix(A_cl, 2.0);
  const MatrixXd R_minus = LyapunovMatrix(A_cl, -2.0);
  EXPECT_LT(Eigen::SelfAdjointEigenSolver<MatrixXd>(R_plus).eigenvalues().maxCoeff(), 0.0);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixXd>(R_minus).eigenvalues().minCoeff(), 0.0);
  EXPECT_LT((R_plus + R_minus).norm(), 1e-12);
}

// ---------------------------------------------------------------------------
// T_max (eq:10-1)

TEST(TMax, PaperExample) {
  const Problem p = PaperExampleProblem();
  const MatrixXd H = HMatrix(p.system);
  const double T_max = TMax(H, 3.0);
  EXPECT_NEAR(T_max, 0.0535, 5e-4);  // the paper's 0.0535 s at μ1 = μ2 = 3
  EXPECT_NEAR(T_max, 0.0535426, 1e-6);
  // It scales as 1/μ_max (Remark after eq:10-1).
  EXPECT_NEAR(TMax(H, 1.5), 2.0 * T_max, 1e-12);

  const BoundsReport b = ComputeBounds(p);
  EXPECT_NEAR(b.T_max, T_max, 1e-15);
  EXPECT_LT((b.P * H + H.transpose() * b.P - 2.0 * MatrixXd::Identity(4, 4)).norm(), 1e-12);
  const Check* c = Find(b.checks, "T_max");
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(c->passed);
  EXPECT_NEAR(c->margin, 1.0 - 0.01 / 0.0535426, 1e-6);  // 81 %
  EXPECT_EQ(std::lround(100.0 * c->margin), 81);
}

TEST(TMax, NoSpanningTreeIsReportedNotThrownByComputeBounds) {
  Problem p = PaperExampleProblem();
  p.system.graph.edges = {{1, 2}};  // 3 and 4 hear nobody
  EXPECT_THROW(TMax(HMatrix(p.system), 3.0), NumericalError);
  const BoundsReport b = ComputeBounds(p);
  EXPECT_TRUE(std::isnan(b.T_max));
  const Check* c = Find(b.checks, "T_max");
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->passed);
  EXPECT_TRUE(Contains(c->message, "not Hurwitz")) << c->message;
}

// ---------------------------------------------------------------------------
// Sensor and actuator periods (eq:16-1, eq:16-1-2-1)

TEST(SamplingBounds, SensorBoundMeetsEq16_1WithEquality) {
  const Problem p = PaperExampleProblem();
  for (int i = 0; i < 4; ++i) {
    const FollowerModel& f = p.system.followers[i];
    const FollowerDesign& d = p.design.followers[i];
    const SamplingBound b = SensorSamplingBound(f.A, d.L, f.Cm);
    const MatrixXd A_cl = f.A + d.L * f.Cm;
    // Q(A + L Cm) + (A + L Cm)ᵀQ = −2I.
    EXPECT_LT(
        (b.lyapunov * A_cl + A_cl.transpose() * b.lyapunov + 2.0 * MatrixXd::Identity(2, 2)).norm(),
        1e-12);
    EXPECT_NEAR(b.gain, SpectralNorm(b.lyapunov * d.L * f.Cm), 1e-15);
    const double at = SamplingCondition(b.Ts_max, b.norm_A, b.norm_A_cl, b.gain);
    EXPECT_NEAR(at, 1.0, 1e-9) << "follower " << i + 1;
    EXPECT_GT(SamplingCondition(b.Ts_max * (1 + 1e-6), b.norm_A, b.norm_A_cl, b.gain), 1.0);
    EXPECT_LT(SamplingCondition(b.Ts_max * (1 - 1e-6), b.norm_A, b.norm_A_cl, b.gain), 1.0);
    // The paper's 𝒯 = 0.01 s is well inside the bound.
    EXPECT_GT(b.Ts_max, 0.05);
    EXPECT_LT(b.Ts_max, 0.1);
    EXPECT_DOUBLE_EQ(SensorPeriodMax(f.A, d.L, f.Cm), b.Ts_max);
  }
}

TEST(SamplingBounds, ActuatorBoundMeetsEq16_1_2_1WithEquality) {
  const Problem p = PaperExampleProblem();
  for (int i = 0; i < 4; ++i) {
    const FollowerModel& f = p.system.followers[i];
    const FollowerDesign& d = p.design.followers[i];
    const SamplingBound b = ActuatorSamplingBound(f.A, f.B, d.K);
    EXPECT_NEAR(SamplingCondition(b.Ts_max, b.norm_A, b.norm_A_cl, b.gain), 1.0, 1e-9);
    EXPECT_GT(SamplingCondition(b.Ts_max * (1 + 1e-6), b.norm_A, b.norm_A_cl, b.gain), 1.0);
  }
}

TEST(SamplingBounds, ZeroNormALimit) {
  // ‖A‖ = 0: Ts_max = c/‖A_cl‖ with c = 1/(1 + gain). A = 0, L = −1, Cm = 1:
  // A_cl = −1, Q = 1, gain = 1, c = 1/2.
  const MatrixXd A = MatrixXd::Zero(1, 1), L = M(1, 1, {-1}), Cm = M(1, 1, {1});
  EXPECT_NEAR(SensorPeriodMax(A, L, Cm), 0.5, 1e-15);
  EXPECT_NEAR(SamplingCondition(0.5, 0.0, 1.0, 1.0), 1.0, 1e-15);
  // Continuity of the closed form as ‖A‖ → 0.
  EXPECT_NEAR(SamplingPeriodMax(1e-9, 1.0, 1.0), 0.5, 1e-9);
  EXPECT_NEAR(SamplingPeriodMax(1e-3, 1.0, 1.0), 0.5 - 1e-3 * 0.25, 1e-6);
}

TEST(SamplingBounds, NonHurwitzLoopIsANumericalError) {
  const Problem p = PaperExampleProblem();
  const FollowerModel& f = p.system.followers[0];
  EXPECT_THROW(SensorSamplingBound(f.A, M(2, 1, {5, 5}), f.Cm), NumericalError);
  EXPECT_THROW(ActuatorSamplingBound(f.A, f.B, M(1, 2, {5, 5})), NumericalError);
}

TEST(SamplingBounds, PetmCNamesTheBindingCondition) {
  const BoundsReport b = ComputeBounds(PaperPetmCProblem());
  for (const FollowerBounds& fb : b.followers) {
    ASSERT_FALSE(fb.petm_c_binding.empty());
    EXPECT_DOUBLE_EQ(fb.Ts_max_petm_c, std::min(fb.Ts_max, fb.Ts_max_actuator));
    EXPECT_EQ(fb.petm_c_binding, fb.Ts_max <= fb.Ts_max_actuator ? "eq:16-1" : "eq:16-1-2-1");
  }
  const Check* c = Find(b.checks, "Ts_max_petm_c", 2);
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(c->passed);
  EXPECT_TRUE(Contains(c->message, "binds")) << c->message;
}

// ---------------------------------------------------------------------------
// φ_i8 (eq:phi1 … eq:phi8): the paper's 0.43 and the printed formulas

TEST(Phi8, PaperReadingReproducesTheReported043) {
  const Problem p = PaperPetmCProblem();
  const BoundsReport b = ComputeBounds(p, PhiReading::kPaper);
  ASSERT_EQ(b.followers.size(), 4u);
  for (const FollowerBounds& fb : b.followers) ASSERT_TRUE(fb.phi.meaningful) << fb.phi.message;
  EXPECT_NEAR(b.phi8_max, 0.43, 0.005);  // "max_i φ_i8 ≤ 0.43" (two decimals)
  EXPECT_NEAR(b.phi8_max, 0.430705, 1e-5);
  // Follower 1 (δ = −0.3) has the largest bound in this reading.
  EXPECT_DOUBLE_EQ(b.followers[0].phi.phi_8, b.phi8_max);
  // Its numbers, for the record (docs/theory.md).
  const UltimateBound& u = b.followers[0].phi;
  EXPECT_NEAR(u.delta_3, 0.0716306, 1e-6);
  EXPECT_NEAR(u.delta_4, 0.0739968, 1e-6);
  EXPECT_NEAR(u.phi_3, std::sqrt(2.70060e-5), 1e-7);
  EXPECT_NEAR(u.phi_7, 0.430705, 1e-5);  // ‖C_i + D_i K_i‖ = 1, D_i = 0: φ8 = φ7
  EXPECT_NEAR(u.denominator_tilde, 0.473454, 1e-5);
  EXPECT_NEAR(u.denominator_bar, 0.419300, 1e-5);
  EXPECT_DOUBLE_EQ(MaxPhi8(p, OptionsFor(PhiReading::kPaper)), b.phi8_max);
}

TEST(Phi8, PrintedReadingGivesASmallerNumber) {
  // eq:phi3 exactly as typeset (no square root): 0.1125, not the reported 0.43.
  const Problem p = PaperPetmCProblem();
  const BoundsReport b = ComputeBounds(p, PhiReading::kPrinted);
  EXPECT_NEAR(b.phi8_max, 0.112457, 1e-5);
  // Here follower 3 (δ = −0.5) has the largest bound.
  EXPECT_DOUBLE_EQ(b.followers[2].phi.phi_8, b.phi8_max);
  EXPECT_NEAR(b.followers[2].phi.phi_3, 2.23005e-5, 1e-9);
  // φ3 is a bound on ‖x̃‖ only with the square root: eq:61-2 and eq:63-2 give
  // ‖x̃‖² ≤ λmax(Q)φ2 / (λmin(Q)·den).
  const BoundsReport paper = ComputeBounds(p, PhiReading::kPaper);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(paper.followers[i].phi.phi_3, std::sqrt(b.followers[i].phi.phi_3), 1e-15);
  }
}

TEST(Phi8, AlternativeReadings) {
  const Problem p = PaperPetmCProblem();
  // ‖R_i B_i‖φ_i4 in φ_i6, as eq:62 gives (B_i 𝒰_i): 0.0627.
  EXPECT_NEAR(MaxPhi8(p, OptionsFor(PhiReading::kDerived)), 0.0626945, 1e-6);
  EXPECT_NEAR(ComputeBounds(p, PhiReading::kDerived).phi8_max, 0.0626945, 1e-6);
  // Q, R normalised to −I instead of −2I: 0.117 with the √, 0.0507 without.
  PhiOptions unit;
  unit.lyapunov_rhs = -1.0;
  EXPECT_NEAR(MaxPhi8(p, unit), 0.117231, 1e-5);
  unit.phi3_sqrt = false;
  EXPECT_NEAR(MaxPhi8(p, unit), 0.0507334, 1e-6);
  // Appendix D's "+2I": R negative definite, no bound.
  PhiOptions plus;
  plus.lyapunov_rhs = +2.0;
  EXPECT_TRUE(std::isnan(MaxPhi8(p, plus)));
  // ζ2 from the leader: sup ‖S v(t)‖ = ‖v0‖ = 1.0296 > the paper's 1; still 0.43.
  Problem derived = p;
  derived.theory.derive_zeta2 = true;
  EXPECT_NEAR(DeriveZeta2(p.system.leader), std::sqrt(0.9 * 0.9 + 0.5 * 0.5), 1e-15);
  EXPECT_NEAR(MaxPhi8(derived, OptionsFor(PhiReading::kPaper)), 0.433463, 1e-5);
  EXPECT_NEAR(ComputeBounds(derived).phi8_max, 0.433463, 1e-5);
  // ‖K_i φ_i3‖ = ‖K_i‖ φ_i3: φ_i3 is a scalar, so there is no other reading.
}

TEST(Phi8, VanishesForConstantLeaderWithoutFloors) {
  // Remark after eq:phi8: ῑ_ψ = ῑ_ω = 0 and constant v (ζ2 = 0) give φ_i8 = 0.
  Problem p = PaperPetmCProblem();
  for (FollowerDesign& d : p.design.followers) d.iota_psi_bar = d.iota_omega_bar = 0.0;
  p.theory.zeta2 = 0.0;
  const BoundsReport b = ComputeBounds(p);
  EXPECT_EQ(b.phi8_max, 0.0);
}

TEST(Phi8, NonPositiveDenominatorIsReported) {
  Problem p = PaperPetmCProblem();
  p.theory.zeta1 = 0.95;  // 1 − ‖QLCm‖δ_x̃ − ζ1 − ε < 0
  const CertificationReport r = Certify(p);
  EXPECT_TRUE(std::isnan(r.bounds.phi8_max));
  const Check* c = Find(r.checks, "phi8", 1);
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->passed);
  EXPECT_FALSE(c->required);
  EXPECT_TRUE(Contains(c->message, "eq:62-2")) << c->message;
  EXPECT_TRUE(Contains(c->message, "follower 1")) << c->message;
  // A meaningless estimate is a note: the periods still certify the design.
  EXPECT_TRUE(r.certified) << r.BriefReport();
}

// ---------------------------------------------------------------------------
// Regulator equations (eq:4-1)

TEST(Regulator, PaperFollowersClosedForm) {
  // C X = −F = [1 0] ⇒ X row 1 = [1 0]; row 1 of X S = [0 1] = row 1 of A X
  // = row 2 of X ⇒ X = I; row 2: X S = [−1 0] = δ[0 1] + U ⇒ U = [−1 −δ].
  const Problem p = PaperExampleProblem();
  const double delta[4] = {-0.3, -0.4, -0.5, -0.4};
  for (int i = 0; i < 4; ++i) {
    const FollowerModel& f = p.system.followers[i];
    const RegulatorSolution r = SolveRegulatorEquations(p.system.leader.S, f);
    EXPECT_TRUE(r.solvable);
    EXPECT_TRUE(r.unique);
    EXPECT_LT((r.X - MatrixXd::Identity(2, 2)).norm(), 1e-12);
    EXPECT_LT((r.U - M(1, 2, {-1, -delta[i]})).norm(), 1e-12);
    const MatrixXd& S = p.system.leader.S;
    EXPECT_LT((r.X * S - f.A * r.X - f.B * r.U - f.E).norm(), 1e-12);
    EXPECT_LT((f.C * r.X + f.D * r.U + f.F).norm(), 1e-12);
  }
}

TEST(Regulator, UnsolvableIsReportedWithTheFollower) {
  Problem p = PaperExampleProblem();
  p.system.followers[2].C = M(1, 2, {0, 0});  // 0 = C X + D U + F = F ≠ 0
  const RegulatorSolution r = SolveRegulatorEquations(p.system.leader.S, p.system.followers[2]);
  EXPECT_FALSE(r.solvable);
  const CertificationReport report = Certify(p);
  EXPECT_FALSE(report.certified);
  const Check* c = Find(report.checks, "regulator_equations", 3);
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->passed);
  EXPECT_TRUE(Contains(c->message, "follower 3")) << c->message;
  EXPECT_TRUE(Contains(c->message, "eq:4-1")) << c->message;
  EXPECT_FALSE(report.bounds.followers[2].phi.meaningful);
}

// ---------------------------------------------------------------------------
// Stabilisability / detectability (PBH)

TEST(Pbh, UncontrollableUnstableModeNamedWithTheFollower) {
  Problem p = PaperExampleProblem();
  p.system.followers[1].A = M(2, 2, {1, 0, 0, -1});  // mode 1 not reached by B = [0; 1]
  const PbhTest t = StabilisabilityTest(p.system.followers[1].A, p.system.followers[1].B);
  EXPECT_FALSE(t.passed);
  ASSERT_EQ(t.failing_modes.size(), 1u);
  EXPECT_NEAR(t.failing_modes[0].real(), 1.0, 1e-12);

  const CertificationReport r = Certify(p);
  EXPECT_FALSE(r.certified);
  const Check* c = Find(r.checks, "stabilisable", 2);
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->passed);
  EXPECT_TRUE(Contains(c->message, "follower 2")) << c->message;
  EXPECT_TRUE(Contains(c->message, "not stabilisable")) << c->message;
  EXPECT_TRUE(Contains(c->message, "uncontrollable mode 1")) << c->message;
  EXPECT_TRUE(Contains(r.BriefReport(), "follower 2: (A_i, B_i) is not stabilisable"))
      << r.BriefReport();
  // Other followers are fine.
  EXPECT_TRUE(Find(r.checks, "stabilisable", 1)->passed);
}

TEST(Pbh, UncontrollableStableModeIsStabilisable) {
  const PbhTest t = StabilisabilityTest(M(2, 2, {-1, 0, 0, 1}), M(2, 1, {0, 1}));
  EXPECT_TRUE(t.passed);
  EXPECT_GT(t.min_sigma, t.tolerance);
}

TEST(Pbh, UnobservableUnstableModeIsNotDetectable) {
  Problem p = PaperExampleProblem();
  p.system.followers[3].Cm = M(1, 2, {0, 1});  // the integrator x1 is not seen
  const PbhTest t = DetectabilityTest(p.system.followers[3].Cm, p.system.followers[3].A);
  EXPECT_FALSE(t.passed);
  ASSERT_EQ(t.failing_modes.size(), 1u);
  EXPECT_NEAR(std::abs(t.failing_modes[0]), 0.0, 1e-12);
  const AssumptionReport report = CheckAssumptions(p);
  const Check* c = Find(report.checks, "detectable", 4);
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->passed);
  EXPECT_TRUE(Contains(c->message, "follower 4: (C_mi, A_i) is not detectable")) << c->message;
}

TEST(Pbh, ComplexUncontrollableModes) {
  // An undamped oscillator that B does not touch.
  MatrixXd A = MatrixXd::Zero(3, 3);
  A(0, 1) = 1;
  A(1, 0) = -1;
  A(2, 2) = -1;
  const PbhTest t = StabilisabilityTest(A, M(3, 1, {0, 0, 1}));
  EXPECT_FALSE(t.passed);
  ASSERT_EQ(t.failing_modes.size(), 1u);  // one of each conjugate pair
  EXPECT_NEAR(std::fabs(t.failing_modes[0].imag()), 1.0, 1e-12);
}

// ---------------------------------------------------------------------------
// Graph and leader

TEST(Graph, NonSpanningTreeNamesUnreachableFollowers) {
  Problem p = PaperExampleProblem();
  p.system.graph.edges = {{1, 2}, {3, 4}};  // 3 and 4 are cut off from the leader
  const GraphTest g = GraphSpanningTreeTest(p.system);
  EXPECT_FALSE(g.spanning_tree);
  EXPECT_EQ(g.unreachable, (std::vector<int>{3, 4}));
  EXPECT_GE(g.abscissa_minus_H, 0.0);
  const CertificationReport r = Certify(p);  // no crash: T_max is reported missing
  EXPECT_FALSE(r.certified);
  const Check* c = Find(r.checks, "spanning_tree");
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->passed);
  EXPECT_TRUE(Contains(c->message, "followers 3 and 4")) << c->message;
  EXPECT_FALSE(Find(r.checks, "T_max")->passed);
}

TEST(Graph, PaperGraphHasASpanningTree) {
  const GraphTest g = GraphSpanningTreeTest(PaperExampleProblem().system);
  EXPECT_TRUE(g.spanning_tree);
  EXPECT_TRUE(g.unreachable.empty());
  EXPECT_NEAR(g.abscissa_minus_H, -1.0, 1e-12);  // H is triangular: eigenvalues 1, 1, 1, 2
}

TEST(Leader, PaperLeaderIsNeutrallyStableAndSkew) {
  const LeaderTest t = LeaderNeutralStabilityTest(PaperExampleProblem().system.leader.S);
  EXPECT_TRUE(t.neutrally_stable);
  EXPECT_TRUE(t.skew_symmetric);
}

TEST(Leader, NonSkewSIsANote) {
  Problem p = PaperExampleProblem();
  p.system.leader.S = M(2, 2, {0, 2, -0.5, 0});  // eigenvalues ±i, not skew
  const LeaderTest t = LeaderNeutralStabilityTest(p.system.leader.S);
  EXPECT_TRUE(t.neutrally_stable);
  EXPECT_FALSE(t.skew_symmetric);
  const CertificationReport r = Certify(p);
  const Check* c = Find(r.checks, "leader_skew_symmetric");
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->passed);
  EXPECT_FALSE(c->required);
  EXPECT_TRUE(Contains(c->message, "not skew-symmetric")) << c->message;
  EXPECT_TRUE(Find(r.checks, "leader_neutrally_stable")->passed);
  // The regulator equations still hold for the new S; the design certifies.
  EXPECT_TRUE(r.certified) << r.BriefReport();
  // ζ2 from a non-skew S bounds sup ‖S v(t)‖ (sampled over a period).
  const double zeta2 = DeriveZeta2(p.system.leader);
  double sampled = 0.0;
  for (int k = 0; k <= 1000; ++k) {
    const double t_k = 2.0 * std::numbers::pi * k / 1000.0;
    const VectorXd v = (p.system.leader.S * t_k).exp() * p.system.leader.v0;
    sampled = std::max(sampled, (p.system.leader.S * v).norm());
  }
  EXPECT_GE(zeta2, sampled - 1e-12);
  EXPECT_LT(zeta2, 5.0 * sampled);
}

TEST(Leader, JordanBlockAndDampedModesAreNotNeutrallyStable) {
  const LeaderTest jordan = LeaderNeutralStabilityTest(M(2, 2, {0, 1, 0, 0}));
  EXPECT_TRUE(jordan.on_imaginary_axis);
  EXPECT_FALSE(jordan.semi_simple);
  EXPECT_FALSE(jordan.neutrally_stable);
  EXPECT_TRUE(Contains(jordan.detail, "semi-simple")) << jordan.detail;
  // The same block in other coordinates (eigenvalues split by ~√ε).
  const MatrixXd T = M(2, 2, {1, 2, 3, 7});
  const LeaderTest hidden = LeaderNeutralStabilityTest(T * M(2, 2, {0, 1, 0, 0}) * T.inverse());
  EXPECT_FALSE(hidden.neutrally_stable);

  const LeaderTest damped = LeaderNeutralStabilityTest(M(2, 2, {0.1, 1, -1, 0.1}));
  EXPECT_FALSE(damped.on_imaginary_axis);
  EXPECT_FALSE(damped.neutrally_stable);
  EXPECT_TRUE(Contains(damped.detail, "imaginary axis")) << damped.detail;
  EXPECT_TRUE(std::isinf(DeriveZeta2({M(2, 2, {0.1, 1, -1, 0.1}), VectorXd::Ones(2)})));

  // S = 0 (constant references): semi-simple double eigenvalue 0.
  EXPECT_TRUE(LeaderNeutralStabilityTest(MatrixXd::Zero(2, 2)).neutrally_stable);

  Problem p = PaperExampleProblem();
  p.system.leader.S = M(2, 2, {0, 1, 0, 0});
  const CertificationReport r = Certify(p);
  EXPECT_FALSE(r.certified);
  EXPECT_TRUE(Contains(r.BriefReport(), "leader: S is not neutrally stable")) << r.BriefReport();
}

// ---------------------------------------------------------------------------
// Certification of whole problems

TEST(Certify, PaperExampleIsCertified) {
  const CertificationReport r = Certify(PaperExampleProblem());
  EXPECT_TRUE(r.certified) << r.BriefReport();
  EXPECT_EQ(r.BriefReport(), "certified");
  EXPECT_TRUE(r.Failures().empty());
  // Every assumption per follower, and every bound.
  for (const char* name : {"stabilisable", "detectable", "regulator_equations", "A_BK_hurwitz",
                           "A_LCm_hurwitz", "Ts_max"}) {
    for (int i = 1; i <= 4; ++i) {
      const Check* c = Find(r.checks, name, i);
      ASSERT_NE(c, nullptr) << name << " " << i;
      EXPECT_TRUE(c->passed) << c->message;
      EXPECT_FALSE(c->message.empty());
    }
  }
  for (const char* name :
       {"spanning_tree", "leader_neutrally_stable", "leader_skew_symmetric", "T_max"}) {
    ASSERT_NE(Find(r.checks, name), nullptr) << name;
  }
  // PETM-C off: no PETM-C entries.
  EXPECT_EQ(Find(r.checks, "Ts_max_petm_c", 1), nullptr);
  EXPECT_EQ(Find(r.checks, "phi8", 1), nullptr);
  EXPECT_GT(Find(r.checks, "Ts_max", 1)->margin, 0.8);
}

TEST(Certify, PaperPetmCRunIsCertified) {
  const CertificationReport r = Certify(PaperPetmCProblem());
  EXPECT_TRUE(r.certified) << r.BriefReport();
  for (int i = 1; i <= 4; ++i) {
    ASSERT_NE(Find(r.checks, "Ts_max_petm_c", i), nullptr);
    const Check* phi = Find(r.checks, "phi8", i);
    ASSERT_NE(phi, nullptr);
    EXPECT_TRUE(phi->passed);
    EXPECT_GT(phi->value, 0.0);
  }
}

TEST(Certify, SensorPeriodTooLongIsReportedNotCrashed) {
  Problem p = PaperPetmCProblem();
  p.design.followers[1].Ts = 1.0;  // δ3 = 𝒯‖A + L C_m‖e^{‖A‖𝒯} ≫ 1
  const CertificationReport r = Certify(p);
  EXPECT_FALSE(r.certified);
  const Check* c = Find(r.checks, "Ts_max", 2);
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->passed);
  EXPECT_LT(c->margin, 0.0);
  EXPECT_GT(r.bounds.followers[1].delta_3, 1.0);
  EXPECT_FALSE(r.bounds.followers[1].phi.meaningful);
  EXPECT_TRUE(Contains(r.bounds.followers[1].phi.message, "delta_3"));
  EXPECT_TRUE(Contains(r.BriefReport(), "follower 2: Ts = 1 s >= Ts_max")) << r.BriefReport();
}

TEST(Certify, NonHurwitzGainsAreReportedNotCrashed) {
  Problem p = PaperPetmCProblem();
  p.design.followers[0].K = M(1, 2, {5, 5});
  p.design.followers[0].L = M(2, 1, {5, 5});
  const CertificationReport r = Certify(p);
  EXPECT_FALSE(r.certified);
  EXPECT_FALSE(Find(r.checks, "A_BK_hurwitz", 1)->passed);
  EXPECT_FALSE(Find(r.checks, "A_LCm_hurwitz", 1)->passed);
  const Check* ts = Find(r.checks, "Ts_max", 1);
  EXPECT_FALSE(ts->passed);
  EXPECT_TRUE(std::isnan(ts->limit));
  EXPECT_TRUE(Contains(ts->message, "not Hurwitz")) << ts->message;
  EXPECT_FALSE(r.bounds.followers[0].phi.meaningful);
  EXPECT_TRUE(Find(r.checks, "Ts_max", 2)->passed);
}

TEST(Certify, PeriodAboveTMaxFails) {
  Problem p = PaperExampleProblem();
  p.design.T = 0.06;
  const CertificationReport r = Certify(p);
  EXPECT_FALSE(r.certified);
  EXPECT_EQ(r.Failures().size(), 1u);
  EXPECT_TRUE(Contains(r.BriefReport(), "T = 0.06 s >= T_max = 0.0535426 s")) << r.BriefReport();
}

TEST(Certify, BadSizesAreInputErrors) {
  Problem p = PaperExampleProblem();
  p.design.followers[1].K = MatrixXd::Zero(1, 3);
  try {
    Certify(p);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "design.followers[1].K");
  }
  Problem q = PaperExampleProblem();
  q.theory.zeta1 = 0.0;
  EXPECT_THROW(Certify(q), InputError);
}

// ---------------------------------------------------------------------------
// Parameterisations

TEST(Parameterisation, PolePlacementDoubleIntegrator) {
  const MatrixXd A = M(2, 2, {0, 1, 0, 0}), B = M(2, 1, {0, 1});
  // A + BK = [0 1; k1 k2], s² − k2 s − k1 = (s + 1)(s + 2) ⇒ K = [−2 −3].
  const MatrixXd K = GainFromPoles(A, B, {-1.0, -2.0});
  EXPECT_LT((K - M(1, 2, {-2, -3})).norm(), 1e-10) << K;
  // Complex pair −1 ± i: s² + 2s + 2 ⇒ K = [−2 −2] (any order of the pair).
  EXPECT_LT((GainFromPoles(A, B, {{-1, -1}, {-1, 1}}) - M(1, 2, {-2, -2})).norm(), 1e-10);
  EXPECT_THROW(GainFromPoles(A, B, {{-1, 1}, -2.0}), InputError);                 // unpaired
  EXPECT_THROW(GainFromPoles(A, B, {-1.0}), InputError);                          // count
  EXPECT_THROW(GainFromPoles(A, M(2, 1, {1, 0}), {-1.0, -2.0}), NumericalError);  // uncontrollable
}

TEST(Parameterisation, ObserverPolesDoubleIntegrator) {
  const MatrixXd A = M(2, 2, {0, 1, 0, 0}), Cm = M(1, 2, {1, 0});
  // A + L Cm = [l1 1; l2 0], s² − l1 s − l2 = s² + 3s + 2 ⇒ L = [−3; −2].
  const MatrixXd L = ObserverGainFromPoles(A, Cm, {-1.0, -2.0});
  EXPECT_LT((L - M(2, 1, {-3, -2})).norm(), 1e-10) << L;
}

TEST(Parameterisation, PaperGainsFromPoles) {
  // K = [−5 −5] on A = [0 1; 0 −0.3] puts A + BK's poles at the roots of
  // s² + 5.3 s + 5; placing those poles gives K back.
  const Problem p = PaperExampleProblem();
  const MatrixXd& A = p.system.followers[0].A;
  const Eigen::VectorXcd poles =
      Eigen::EigenSolver<MatrixXd>(A + p.system.followers[0].B * p.design.followers[0].K)
          .eigenvalues();
  const MatrixXd K = GainFromPoles(A, p.system.followers[0].B, {poles(0), poles(1)});
  EXPECT_LT((K - p.design.followers[0].K).norm(), 1e-9) << K;
}

// Issue 27: a nearly (or exactly) repeated pole of a single-input plant is
// a Jordan-like block whose eigenvalues no solver computes to better than
// about (ε‖A + BK‖)^(1/3): `petune design` on a generated third-order plant
// heads for a triple observer pole, and its placement was refused at
// ~1e-5 from the request. The gain is right (its characteristic polynomial
// is exact to rounding): it is accepted, and a placement that is truly
// ill-conditioned is still refused.
TEST(Parameterisation, NearlyRepeatedPolesOfAThirdOrderPlant) {
  // Follower 1 of `petune generate chain -N 2 --plant third-order`.
  const MatrixXd A = M(3, 3, {0, 1, 0, 0, 0, 1, -0.094, -1.759, -0.314});
  const MatrixXd B = M(3, 1, {0, 0, 1}), Cm = M(1, 3, {1, 0, 0});
  const std::vector<std::vector<double>> requests = {
      // its observer poles in the design (a triple, to 1e-7)
      {-0.9246691183338782, -0.9246690949582711, -0.9246690962511867},
      {-2, -2, -2},      // exactly repeated
      {-20, -20, -20}};  // at the design's pole_limit
  for (const std::vector<double>& poles : requests) {
    const std::vector<std::complex<double>> p(poles.begin(), poles.end());
    for (const bool observer : {false, true}) {
      const MatrixXd closed = observer ? MatrixXd(A + ObserverGainFromPoles(A, Cm, p) * Cm)
                                       : MatrixXd(A + B * GainFromPoles(A, B, p));
      // Independently: s³ + c2 s² + c1 s + c0 from the trace and the minors
      // of the closed loop, against (s − p1)(s − p2)(s − p3).
      const double c2 = -closed.trace();
      double c1 = 0;
      for (int i = 0; i < 3; ++i)
        for (int j = i + 1; j < 3; ++j)
          c1 += closed(i, i) * closed(j, j) - closed(i, j) * closed(j, i);
      const double c0 = -closed.determinant();
      const double s = std::max(1.0, std::abs(poles[0]));
      EXPECT_NEAR(c2 / s, -(poles[0] + poles[1] + poles[2]) / s, 1e-10);
      EXPECT_NEAR(c1 / (s * s),
                  (poles[0] * poles[1] + poles[0] * poles[2] + poles[1] * poles[2]) / (s * s),
                  1e-10);
      EXPECT_NEAR(c0 / (s * s * s), -(poles[0] * poles[1] * poles[2]) / (s * s * s), 1e-10);
      const Eigen::VectorXcd ev = Eigen::EigenSolver<MatrixXd>(closed, false).eigenvalues();
      for (Eigen::Index k = 0; k < 3; ++k) {
        EXPECT_LT(ev[k].real(), 0.0);
        EXPECT_LT(std::abs(ev[k] - poles[0]), 1e-3 * s) << ev[k];  // the cluster's spread
      }
    }
  }
  // Six poles at −20 on a chain of six integrators: K ~ 6.4e7, and the
  // polynomial itself is lost to rounding (1e-8). Still refused.
  MatrixXd A6 = MatrixXd::Zero(6, 6);
  for (int k = 0; k < 5; ++k) A6(k, k + 1) = 1;
  MatrixXd B6 = MatrixXd::Zero(6, 1);
  B6(5, 0) = 1;
  EXPECT_THROW(GainFromPoles(A6, B6, std::vector<std::complex<double>>(6, -20.0)), NumericalError);
  EXPECT_NO_THROW(GainFromPoles(A6, B6, std::vector<std::complex<double>>(6, -1.0)));
}

TEST(Parameterisation, LqrDoubleIntegrator) {
  const MatrixXd A = M(2, 2, {0, 1, 0, 0}), B = M(2, 1, {0, 1});
  // X = [√3 1; 1 √3], K = −R⁻¹BᵀX = −[1 √3].
  const MatrixXd K = LqrGain(A, B, MatrixXd::Identity(2, 2), M(1, 1, {1}));
  EXPECT_LT((K - M(1, 2, {-1, -std::sqrt(3.0)})).norm(), 1e-10) << K;
  EXPECT_LT(SpectralAbscissa(A + B * K), 0.0);
  // R = 4: K = −[1/2, √(2·... )] checked through the Riccati residual instead.
  const MatrixXd K4 = LqrGain(A, B, MatrixXd::Identity(2, 2), M(1, 1, {4}));
  EXPECT_LT(SpectralAbscissa(A + B * K4), 0.0);
  EXPECT_NEAR(K4(0, 0), -0.5, 1e-10);  // −√(q1/r) = −1/2
  EXPECT_THROW(LqrGain(A, B, MatrixXd::Identity(2, 2), M(1, 1, {-1})), InputError);
  EXPECT_THROW(LqrGain(A, M(2, 1, {1, 0}), MatrixXd::Identity(2, 2), M(1, 1, {1})),
               NumericalError);  // not stabilisable
}

TEST(Parameterisation, KalmanDoubleIntegrator) {
  const MatrixXd A = M(2, 2, {0, 1, 0, 0}), Cm = M(1, 2, {1, 0});
  // Dual of the LQR above: A + L Cm = [−√3 1; −1 0], s² + √3 s + 1.
  const MatrixXd L = KalmanGain(A, Cm, MatrixXd::Identity(2, 2), M(1, 1, {1}));
  EXPECT_LT((L - M(2, 1, {-std::sqrt(3.0), -1})).norm(), 1e-10) << L;
  EXPECT_LT(SpectralAbscissa(A + L * Cm), 0.0);
}

TEST(Parameterisation, PeriodFractions) {
  EXPECT_DOUBLE_EQ(PeriodFromFraction(0.5, 0.1), 0.05);
  EXPECT_THROW(PeriodFromFraction(0.0, 0.1), InputError);
  EXPECT_THROW(PeriodFromFraction(1.0, 0.1), InputError);
  EXPECT_THROW(PeriodFromFraction(0.5, kNaN), NumericalError);

  const Problem paper = PaperExampleProblem();
  EXPECT_NEAR(CertifiedT(0.5, paper.system, 3.0), 0.5 * 0.0535426, 1e-7);
  const FollowerModel& f = paper.system.followers[0];
  const FollowerDesign& d = paper.design.followers[0];
  EXPECT_DOUBLE_EQ(CertifiedTs(0.5, f, d.K, d.L, false), 0.5 * SensorPeriodMax(f.A, d.L, f.Cm));
  EXPECT_DOUBLE_EQ(
      CertifiedTs(0.5, f, d.K, d.L, true),
      0.5 * std::min(SensorPeriodMax(f.A, d.L, f.Cm), ActuatorPeriodMax(f.A, f.B, d.K)));
}

TEST(Parameterisation, EveryProposedPointIsCertified) {
  // A tuner's point: random stable poles for K_i and L_i, random θ — always
  // certified by construction.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> decay(0.2, 20.0), frac(0.01, 0.99);
  for (int trial = 0; trial < 30; ++trial) {
    Problem p = PaperExampleProblem();
    p.design.petm_c = trial % 2 == 1;
    p.design.mu1 = decay(rng);
    p.design.mu2 = decay(rng);
    std::vector<double> thetas;
    for (int i = 0; i < 4; ++i) {
      FollowerModel& f = p.system.followers[i];
      FollowerDesign& d = p.design.followers[i];
      if (trial % 3 == 0) {
        d.K = LqrGain(f.A, f.B, decay(rng) * MatrixXd::Identity(2, 2), M(1, 1, {decay(rng)}));
        d.L = KalmanGain(f.A, f.Cm, decay(rng) * MatrixXd::Identity(2, 2), M(1, 1, {decay(rng)}));
      } else {
        const double re = -decay(rng), im = decay(rng);
        d.K = GainFromPoles(f.A, f.B, {{re, im}, {re, -im}});
        d.L = ObserverGainFromPoles(f.A, f.Cm, {-decay(rng), -decay(rng)});
      }
      thetas.push_back(frac(rng));
    }
    ApplyPeriodFractions(p, frac(rng), thetas);
    const CertificationReport r = Certify(p);
    EXPECT_TRUE(r.certified) << "trial " << trial << ": " << r.BriefReport();
  }
  Problem p = PaperExampleProblem();
  EXPECT_THROW(ApplyPeriodFractions(p, 0.5, {0.5, 0.5}), InputError);
}

}  // namespace
}  // namespace petune::theory

namespace petune::theory {
namespace {

// Issue 27, item 4: thresholds that decay faster than the distributed
// observer can follow. The paper's graph has min Re λ(H) = 1 (H is lower
// triangular with diagonal 1, 1, 1, 2), so with μ1 = μ2 = 3 the rates are 3.
TEST(ThresholdDecay, WarnsAboveTheObserverRateOnly) {
  Problem p = PaperExampleProblem();
  const CertificationReport paper = Certify(p);
  EXPECT_TRUE(paper.warnings.empty());  // γ = 1 < 3
  for (FollowerDesign& f : p.design.followers) f.gamma_S = 2.9;
  EXPECT_TRUE(Certify(p).warnings.empty());
  p.design.followers[1].gamma_S = 3.1;  // follower 2 only
  p.design.mu2 = 0.5;                   // v: min(μ1, μ2) λ = 0.5 < γ_v = 1
  const CertificationReport r = Certify(p);
  EXPECT_TRUE(r.certified);  // a warning, not a failed check
  ASSERT_EQ(r.warnings.size(), 2u);
  EXPECT_NE(r.warnings[0].find("gamma_S = 3.1 1/s (follower 2)"), std::string::npos)
      << r.warnings[0];
  EXPECT_NE(r.warnings[0].find("= 3 * 1 = 3 1/s"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[1].find("gamma_v = 1 1/s (every follower)"), std::string::npos)
      << r.warnings[1];
  EXPECT_NE(r.warnings[1].find("--set gamma_v=0.497"), std::string::npos) << r.warnings[1];
  EXPECT_NE(r.warnings[1].find("raise mu2"), std::string::npos) << r.warnings[1];
}

}  // namespace
}  // namespace petune::theory
