// Sampling-period bounds (eq:10-1, eq:16-1, eq:16-1-2-1) and the
// ultimate-bound estimate φ_i8 (eq:phi1 … eq:phi8).
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "internal.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/internal/eigen_solvers.hpp"
#include "petune/theory/graph_algebra.hpp"
#include "petune/theory/internal/lambert_w.hpp"
#include "petune/theory/internal/lyapunov.hpp"
#include "petune/theory/theory.hpp"

namespace petune::theory {

using internal::Fmt;
using internal::Who;

namespace {

SamplingBound MakeSamplingBound(const Eigen::MatrixXd& A, const Eigen::MatrixXd& A_cl,
                                const Eigen::MatrixXd& gain_factor, const std::string& what,
                                const std::string& equation) {
  const double abscissa = SpectralAbscissa(A_cl);
  if (!(abscissa < 0.0)) {
    throw NumericalError(what + " is not Hurwitz (spectral abscissa " + Fmt(abscissa) +
                         "): " + equation + " has no positive definite Lyapunov matrix");
  }
  SamplingBound b;
  b.lyapunov = LyapunovMatrix(A_cl, -2.0);  // Q (or R) A_cl + A_clᵀ Q = −2I
  b.norm_A = SpectralNorm(A);
  b.norm_A_cl = SpectralNorm(A_cl);
  b.gain = SpectralNorm(b.lyapunov * gain_factor);
  b.Ts_max = SamplingPeriodMax(b.norm_A, b.norm_A_cl, b.gain);
  return b;
}

// A "value < limit" bound check (message filled in by the caller).
Check UpperBoundCheck(const char* name, int follower, double value, double limit,
                      const char* label) {
  Check c;
  c.name = name;
  c.follower = follower;
  c.value = value;
  c.limit = limit;
  c.passed = value < limit;
  c.margin = internal::Margin(value, limit);
  c.label = label;
  return c;
}

}  // namespace

double SamplingDelta(double Ts, double norm_A, double norm_A_cl) {
  return Ts * norm_A_cl * std::exp(norm_A * Ts);
}

double SamplingCondition(double Ts, double norm_A, double norm_A_cl, double gain) {
  const double delta = SamplingDelta(Ts, norm_A, norm_A_cl);
  if (!(delta < 1.0)) return kInf;
  return gain * delta / (1.0 - delta);
}

double SamplingPeriodMax(double norm_A, double norm_A_cl, double gain, double rhs) {
  if (!(norm_A >= 0.0) || !(norm_A_cl > 0.0) || !(gain >= 0.0) || !(rhs > 0.0)) {
    throw NumericalError("sampling bound: needs ||A|| >= 0, ||A_cl|| > 0, gain >= 0, rhs > 0");
  }
  // gain·δ/(1 − δ) < rhs ⇔ δ < c; δ(𝒯) = 𝒯‖A_cl‖e^{‖A‖𝒯} is increasing.
  const double c = rhs / (rhs + gain);
  if (norm_A == 0.0) return c / norm_A_cl;  // δ = 𝒯‖A_cl‖
  // ‖A‖𝒯 e^{‖A‖𝒯} < ‖A‖c/‖A_cl‖  ⇔  ‖A‖𝒯 < W0(‖A‖c/‖A_cl‖).
  return LambertW0(norm_A * c / norm_A_cl) / norm_A;
}

SamplingBound SensorSamplingBound(const Eigen::MatrixXd& A, const Eigen::MatrixXd& L,
                                  const Eigen::MatrixXd& Cm) {
  // eq:16-1: ‖Q L Cm‖ δ3/(1 − δ3) < 1.
  return MakeSamplingBound(A, A + L * Cm, L * Cm, "A_i + L_i C_mi", "eq:16-1");
}

SamplingBound ActuatorSamplingBound(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                    const Eigen::MatrixXd& K) {
  // eq:16-1-2-1: ‖R B K‖ δ4/(1 − δ4) < 1.
  return MakeSamplingBound(A, A + B * K, B * K, "A_i + B_i K_i", "eq:16-1-2-1");
}

double SensorPeriodMax(const Eigen::MatrixXd& A, const Eigen::MatrixXd& L,
                       const Eigen::MatrixXd& Cm) {
  return SensorSamplingBound(A, L, Cm).Ts_max;
}

double ActuatorPeriodMax(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                         const Eigen::MatrixXd& K) {
  return ActuatorSamplingBound(A, B, K).Ts_max;
}

UltimateBound UltimateBoundEstimate(const FollowerModel& f, const Eigen::MatrixXd& K,
                                    const Eigen::MatrixXd& L, const Eigen::MatrixXd& U,
                                    const UltimateBoundInputs& in, const PhiOptions& options) {
  UltimateBound b;
  auto fail = [&b](const std::string& why) {
    b.meaningful = false;
    b.message = why;
    return b;
  };
  if (!(in.Ts > 0.0) || !(in.zeta1 > 0.0) || !(in.zeta3 > 0.0) || !(in.epsilon > 0.0) ||
      !(in.zeta2 >= 0.0) || !(in.iota_psi_bar >= 0.0) || !(in.iota_omega_bar >= 0.0)) {
    return fail("needs Ts, epsilon, zeta1, zeta3 > 0 and zeta2, iota bars >= 0");
  }
  const Eigen::MatrixXd A_o = f.A + L * f.Cm;  // observer error dynamics (eq:14)
  const Eigen::MatrixXd A_c = f.A + f.B * K;   // x̄ dynamics (eq:62)
  if (!(SpectralAbscissa(A_o) < 0.0)) return fail("A_i + L_i C_mi is not Hurwitz");
  if (!(SpectralAbscissa(A_c) < 0.0)) return fail("A_i + B_i K_i is not Hurwitz");
  Eigen::MatrixXd Q, R;
  try {
    Q = LyapunovMatrix(A_o, options.lyapunov_rhs);
    R = LyapunovMatrix(A_c, options.lyapunov_rhs);
  } catch (const NumericalError& e) {
    return fail(std::string("Lyapunov equation: ") + e.what());
  }
  const Eigen::VectorXd lambda_Q = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Q).eigenvalues();
  const Eigen::VectorXd lambda_R = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(R).eigenvalues();
  if (!(lambda_Q.minCoeff() > 0.0) || !(lambda_R.minCoeff() > 0.0)) {
    // The "= 2I" printed in Appendix D makes R_i negative definite.
    return fail("Q_i or R_i is not positive definite (Lyapunov right-hand side " +
                Fmt(options.lyapunov_rhs) + "I; the proof needs -2I)");
  }
  const double Ts = in.Ts;
  const double norm_A = SpectralNorm(f.A);
  const double growth = std::exp(norm_A * Ts);  // e^{‖A_i‖𝒯^i}

  // Step 1: x̃(t) − x̃(τ_p) (eq:60).
  b.delta_3 = SamplingDelta(Ts, norm_A, SpectralNorm(A_o));
  if (!(b.delta_3 < 1.0)) return fail("delta_3 = " + Fmt(b.delta_3) + " >= 1 (eq:16-1)");
  b.delta_x_tilde = b.delta_3 / (1.0 - b.delta_3);                                // eq:34-1-1
  b.phi_1 = Ts * SpectralNorm(L) * in.iota_psi_bar * growth / (1.0 - b.delta_3);  // eq:phi1

  // Step 2: ultimate bound of ‖x̃_i‖.
  const double norm_QLC = SpectralNorm(Q * L * f.Cm);
  const double norm_QL = SpectralNorm(Q * L);
  b.phi_2 =
      std::pow(norm_QLC * b.phi_1 + norm_QL * in.iota_psi_bar, 2) / (4.0 * in.zeta1);  // eq:phi2
  b.denominator_tilde = 1.0 - norm_QLC * b.delta_x_tilde - in.zeta1 - in.epsilon;      // eq:62-2
  if (!(b.denominator_tilde > 0.0)) {
    return fail("1 - ||Q_i L_i C_mi|| delta_x~ - zeta1 - epsilon = " + Fmt(b.denominator_tilde) +
                " <= 0 (eq:62-2)");
  }
  // eq:phi3. From eq:61-2 and eq:63-2, ‖x̃‖² ≤ λmax φ2 / (λmin ·den), so the
  // bound on ‖x̃‖ carries a square root; the typeset eq:phi3 drops it, and
  // only the √ reproduces the paper's reported max φ_i8 = 0.43.
  const double phi3_squared =
      lambda_Q.maxCoeff() * b.phi_2 / (lambda_Q.minCoeff() * b.denominator_tilde);
  b.phi_3 = options.phi3_sqrt ? std::sqrt(phi3_squared) : phi3_squared;

  // Step 3: 𝒰_i and x̄(t) − x̄(τ_p). φ_i3 is a scalar, so ‖K_i φ_i3‖ = ‖K_i‖φ_i3.
  b.phi_4 =
      SpectralNorm(K) * b.phi_3 + in.iota_omega_bar + SpectralNorm(U) * in.zeta2 * Ts;  // eq:phi4
  b.delta_4 = SamplingDelta(Ts, norm_A, SpectralNorm(A_c));                             // eq:64-1
  if (!(b.delta_4 < 1.0)) return fail("delta_4 = " + Fmt(b.delta_4) + " >= 1 (eq:64-1)");
  b.delta_x_bar = b.delta_4 / (1.0 - b.delta_4);        // eq:34-1-1-1
  b.phi_5 = Ts * growth * b.phi_4 / (1.0 - b.delta_4);  // eq:phi5

  // Step 4: ultimate bound of ‖x̄_i‖ and of ‖e_i‖.
  const double norm_RBK = SpectralNorm(R * f.B * K);
  // eq:phi6 prints ‖R_i φ_i4‖; eq:62 (ẋ̄ = … + B_i 𝒰_i) gives ‖R_i B_i‖φ_i4.
  const double norm_R_U = options.phi6_RB ? SpectralNorm(R * f.B) : SpectralNorm(R);
  b.phi_6 = std::pow(norm_RBK * b.phi_5 + norm_R_U * b.phi_4, 2) / (4.0 * in.zeta3);  // eq:phi6
  b.denominator_bar = 1.0 - norm_RBK * b.delta_x_bar - in.zeta3 - in.epsilon;         // eq:74
  if (!(b.denominator_bar > 0.0)) {
    return fail("1 - ||R_i B_i K_i|| delta_x- - zeta3 - epsilon = " + Fmt(b.denominator_bar) +
                " <= 0 (eq:74)");
  }
  b.phi_7 = std::sqrt(lambda_R.maxCoeff() * b.phi_6 /
                      (lambda_R.minCoeff() * b.denominator_bar));                     // eq:phi7
  b.phi_8 = SpectralNorm(f.C + f.D * K) * b.phi_7 + SpectralNorm(f.D * K) * b.phi_3;  // eq:phi8
  b.meaningful = std::isfinite(b.phi_8);
  if (!b.meaningful) b.message = "phi_8 is not finite";
  return b;
}

double DeriveZeta2(const LeaderModel& leader) {
  const LeaderTest test = LeaderNeutralStabilityTest(leader.S);
  if (!test.neutrally_stable) return kInf;
  // Skew-symmetric S: ‖S v(t)‖ is constant (d/dt ‖Sv‖² = −2 vᵀS³v = 0).
  if (test.skew_symmetric) return SpectralNorm(leader.S * leader.v0);
  // S = V Λ V⁻¹ with Re Λ = 0: ‖S e^{St} v0‖ = ‖V Λ e^{Λt} V⁻¹ v0‖ ≤ ‖V‖ ‖Λ V⁻¹ v0‖.
  const Eigen::ComplexEigenSolver<Eigen::MatrixXcd> eig(leader.S.cast<std::complex<double>>());
  const Eigen::MatrixXcd& V = eig.eigenvectors();
  const Eigen::VectorXcd w = V.fullPivLu().solve(leader.v0.cast<std::complex<double>>());
  const double norm_V = Eigen::JacobiSVD<Eigen::MatrixXcd>(V).singularValues()(0);
  return norm_V * (eig.eigenvalues().asDiagonal() * w).norm();
}

BoundsReport ComputeBounds(const Problem& problem, PhiReading reading) {
  return ComputeBounds(problem, reading, GraphAlgebraOptions{});
}

BoundsReport ComputeBounds(const Problem& problem, PhiReading reading,
                           const GraphAlgebraOptions& algebra) {
  internal::ValidateForTheory(problem);
  const System& sys = problem.system;
  const Design& design = problem.design;
  BoundsReport report;
  report.T = design.T;
  report.mu_max = std::max(design.mu1, design.mu2);
  report.petm_c = design.petm_c;
  report.reading = reading;
  const PhiOptions phi_options = OptionsFor(reading);

  // eq:10-1.
  try {
    const TMaxDetails d = ComputeTMax(sys, report.mu_max, algebra);
    report.T_max = d.T_max;
    report.norm_H = d.norm_H;
    report.norm_PH = d.norm_PH;
    report.P = d.P;
    report.T_method = d.Method();
    report.T_path = d.path;
    report.T_lyapunov_residual = d.lyapunov_residual;
  } catch (const NumericalError& e) {
    report.T_error = e.what();
  }
  {
    Check c = UpperBoundCheck("T_max", 0, report.T, report.T_max, "T < T_max (eq:10-1)");
    if (!report.T_error.empty()) {
      c.message = "T_max (eq:10-1) has no value: " + report.T_error;
    } else {
      c.message = "T = " + Fmt(report.T) + " s " + (c.passed ? "<" : ">=") +
                  " T_max = " + Fmt(report.T_max) + " s (eq:10-1, mu_max = " + Fmt(report.mu_max) +
                  ")";
    }
    report.checks.push_back(c);
  }

  report.zeta2 = problem.theory.derive_zeta2 ? DeriveZeta2(sys.leader) : problem.theory.zeta2;

  bool all_phi_meaningful = true;
  report.phi8_max = 0.0;
  for (int i = 0; i < sys.N(); ++i) {
    const int who = i + 1;
    const FollowerModel& f = sys.followers[i];
    const FollowerDesign& d = design.followers[i];
    FollowerBounds fb;
    fb.Ts = d.Ts;
    try {
      fb.sensor = SensorSamplingBound(f.A, d.L, f.Cm);
      fb.Ts_max = fb.sensor.Ts_max;
      fb.delta_3 = SamplingDelta(fb.Ts, fb.sensor.norm_A, fb.sensor.norm_A_cl);
    } catch (const NumericalError& e) {
      fb.sensor_error = e.what();
    }
    try {
      fb.actuator = ActuatorSamplingBound(f.A, f.B, d.K);
      fb.Ts_max_actuator = fb.actuator.Ts_max;
      fb.delta_4 = SamplingDelta(fb.Ts, fb.actuator.norm_A, fb.actuator.norm_A_cl);
    } catch (const NumericalError& e) {
      fb.actuator_error = e.what();
    }
    // With PETM-C both eq:16-1 and eq:16-1-2-1 must hold: the smaller binds.
    if (fb.sensor_error.empty() && fb.actuator_error.empty()) {
      const bool sensor_binds = fb.Ts_max <= fb.Ts_max_actuator;
      fb.Ts_max_petm_c = sensor_binds ? fb.Ts_max : fb.Ts_max_actuator;
      fb.petm_c_binding = sensor_binds ? "eq:16-1" : "eq:16-1-2-1";
    }

    // φ_i8 needs U_i (eq:phi4).
    const RegulatorSolution regulator = SolveRegulatorEquations(sys.leader.S, f);
    if (!regulator.solvable) {
      fb.phi.message = "the regulator equations (eq:4-1) have no solution";
    } else {
      UltimateBoundInputs in;
      in.Ts = d.Ts;
      in.iota_psi_bar = d.iota_psi_bar;
      in.iota_omega_bar = d.iota_omega_bar;
      in.epsilon = problem.theory.epsilon;
      in.zeta1 = problem.theory.zeta1;
      in.zeta2 = report.zeta2;
      in.zeta3 = problem.theory.zeta3;
      fb.phi = UltimateBoundEstimate(f, d.K, d.L, regulator.U, in, phi_options);
    }
    if (fb.phi.meaningful) {
      report.phi8_max = std::max(report.phi8_max, fb.phi.phi_8);
    } else {
      all_phi_meaningful = false;
    }

    {
      Check c = UpperBoundCheck("Ts_max", who, fb.Ts, fb.Ts_max, "Ts < Ts_max (eq:16-1)");
      if (!fb.sensor_error.empty()) {
        c.message = Who(who) + "Ts_max (eq:16-1) has no value: " + fb.sensor_error;
      } else {
        c.message = Who(who) + "Ts = " + Fmt(fb.Ts) + " s " + (c.passed ? "<" : ">=") +
                    " Ts_max = " + Fmt(fb.Ts_max) + " s (eq:16-1, delta_3 = " + Fmt(fb.delta_3) +
                    ")";
      }
      report.checks.push_back(c);
    }
    if (design.petm_c) {
      Check c = UpperBoundCheck("Ts_max_petm_c", who, fb.Ts, fb.Ts_max_petm_c,
                                "Ts < Ts_max, PETM-C (eq:16-1-2-1)");
      if (fb.petm_c_binding.empty()) {
        c.message = Who(who) + "Ts_max with PETM-C has no value: " +
                    (fb.sensor_error.empty() ? fb.actuator_error : fb.sensor_error);
      } else {
        const bool sensor_binds = fb.petm_c_binding == "eq:16-1";
        c.message = Who(who) + "Ts = " + Fmt(fb.Ts) + " s " + (c.passed ? "<" : ">=") +
                    " Ts_max = " + Fmt(fb.Ts_max_petm_c) + " s (" + fb.petm_c_binding + " binds; " +
                    (sensor_binds ? "eq:16-1-2-1" : "eq:16-1") +
                    " alone: " + Fmt(sensor_binds ? fb.Ts_max_actuator : fb.Ts_max) +
                    " s, delta_4 = " + Fmt(fb.delta_4) + ")";
      }
      report.checks.push_back(c);

      Check p;
      p.name = "phi8";
      p.follower = who;
      p.required = false;
      p.passed = fb.phi.meaningful;
      p.value = fb.phi.phi_8;
      p.label = "phi_8 meaningful (eq:phi8, note)";
      p.message =
          Who(who) + (fb.phi.meaningful ? "lim sup ||e_i|| <= phi_8 = " + Fmt(fb.phi.phi_8) +
                                              " (eq:phi8, " + ToString(reading) + " reading)"
                                        : "phi_8 (eq:phi8) is meaningless: " + fb.phi.message);
      report.checks.push_back(p);
    }
    report.followers.push_back(std::move(fb));
  }
  if (!all_phi_meaningful) report.phi8_max = kNaN;
  return report;
}

}  // namespace petune::theory
