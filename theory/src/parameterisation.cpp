// Certified-by-construction parameterisations: pole placement (SB01BD),
// LQR / Kalman gains (SB02OD) and periods as fractions of their bounds.
#include "petune/theory/parameterisation.hpp"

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
#include "petune/theory/internal/lyapunov.hpp"
#include "petune/theory/theory.hpp"
#include "slicot.hpp"

namespace petune::theory {

using internal::Fmt;

namespace {

// The poles in SB01BD's order: each complex pair as (re, +im), (re, −im).
void SplitPoles(const std::vector<std::complex<double>>& poles, std::vector<double>* wr,
                std::vector<double>* wi) {
  std::vector<bool> used(poles.size(), false);
  for (std::size_t k = 0; k < poles.size(); ++k) {
    if (used[k]) continue;
    const std::complex<double> p = poles[k];
    if (!std::isfinite(p.real()) || !std::isfinite(p.imag())) {
      throw InputError("poles", "non-finite pole");
    }
    used[k] = true;
    if (p.imag() == 0.0) {
      wr->push_back(p.real());
      wi->push_back(0.0);
      continue;
    }
    const double tol = 1e-10 * std::max(1.0, std::abs(p));
    std::size_t partner = poles.size();
    for (std::size_t l = k + 1; l < poles.size(); ++l) {
      if (!used[l] && std::abs(poles[l] - std::conj(p)) <= tol) {
        partner = l;
        break;
      }
    }
    if (partner == poles.size()) {
      throw InputError("poles", "complex pole " + Fmt(p) + " has no conjugate partner");
    }
    used[partner] = true;
    wr->push_back(p.real());
    wi->push_back(std::fabs(p.imag()));
    wr->push_back(p.real());
    wi->push_back(-std::fabs(p.imag()));
  }
}

// Greedy matching distance between two spectra of the same size.
double SpectrumDistance(const Eigen::VectorXcd& got,
                        const std::vector<std::complex<double>>& want) {
  std::vector<bool> used(want.size(), false);
  double worst = 0.0;
  for (Eigen::Index k = 0; k < got.size(); ++k) {
    double best = kInf;
    std::size_t best_l = 0;
    for (std::size_t l = 0; l < want.size(); ++l) {
      if (used[l]) continue;
      const double d = std::abs(got(k) - want[l]);
      if (d < best) {
        best = d;
        best_l = l;
      }
    }
    used[best_l] = true;
    worst = std::max(worst, best);
  }
  return worst;
}

// The largest difference between the monic polynomials ∏(s/ρ − got_k) and
// ∏(s/ρ − want_l), coefficient by coefficient, each over its binomial bound
// C(n, j) (the roots over ρ lie in the unit disc). Symmetric functions of a
// cluster of eigenvalues are well-conditioned where the eigenvalues are not:
// a nearly repeated pole of a non-derogatory A + BF (a single input always
// gives one) is a Jordan-like block whose computed eigenvalues scatter by
// (ε‖A + BF‖)^(1/m) for a cluster of m, while its polynomial is exact to a
// few ε.
double PolynomialDistance(const Eigen::VectorXcd& got,
                          const std::vector<std::complex<double>>& want, double rho) {
  const auto monic = [rho](auto&& roots, std::size_t n) {
    std::vector<std::complex<double>> c(n + 1, 0.0);
    c[0] = 1.0;
    for (std::size_t k = 0; k < n; ++k) {
      const std::complex<double> r = roots(k) / rho;
      for (std::size_t j = k + 1; j > 0; --j) c[j] -= r * c[j - 1];
    }
    return c;
  };
  const std::size_t n = want.size();
  const auto g = monic([&](std::size_t k) { return got(static_cast<Eigen::Index>(k)); }, n);
  const auto w = monic([&](std::size_t k) { return want[k]; }, n);
  double worst = 0.0, binomial = 1.0;
  for (std::size_t j = 1; j <= n; ++j) {
    binomial = binomial * static_cast<double>(n - j + 1) / static_cast<double>(j);
    worst = std::max(worst, std::abs(g[j] - w[j]) / binomial);
  }
  return worst;
}

void ExpectSymmetric(const Eigen::MatrixXd& M, const std::string& what) {
  if (!M.allFinite()) throw InputError(what, "non-finite entry");
  if ((M - M.transpose()).norm() > 1e-12 * std::max(1.0, M.norm())) {
    throw InputError(what, "must be symmetric");
  }
}

}  // namespace

Eigen::MatrixXd GainFromPoles(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              const std::vector<std::complex<double>>& poles) {
  const int n = static_cast<int>(A.rows());
  const int m = static_cast<int>(B.cols());
  if (A.cols() != n || B.rows() != n) throw InputError("", "pole placement: A n x n, B n x m");
  if (static_cast<int>(poles.size()) != n) {
    throw InputError(
        "poles", "expected " + std::to_string(n) + " poles, got " + std::to_string(poles.size()));
  }
  if (!A.allFinite() || !B.allFinite()) throw InputError("", "pole placement: non-finite A or B");
  if (n == 0) return Eigen::MatrixXd(m, 0);
  if (m == 0) throw NumericalError("pole placement: no inputs (B has no columns)");
  std::vector<double> wr, wi;
  SplitPoles(poles, &wr, &wi);

  // ALPHA below every Re λ(A) (|λ| ≤ ‖A‖_F): no eigenvalue is kept unmodified.
  const double alpha = -2.0 * (A.norm() + 1.0);
  Eigen::MatrixXd a = A;  // overwritten by Zᵀ(A + BF)Z
  Eigen::MatrixXd b = B;
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(m, n);
  Eigen::MatrixXd Z(n, n);
  const int np = n;
  int nfp = 0, nap = 0, nup = 0, iwarn = 0, info = 0;
  const double tol = 0.0;  // SLICOT default: n·ε·max(‖A‖₁, ‖B‖₁)
  const int ldwork = std::max({1, 5 * m, 5 * n, 2 * n + 4 * m}) + 32 * (n + m);
  std::vector<double> dwork(static_cast<std::size_t>(ldwork));
  sb01bd_("C", &n, &m, &np, &alpha, a.data(), &n, b.data(), &n, wr.data(), wi.data(), &nfp, &nap,
          &nup, F.data(), &m, Z.data(), &n, &tol, dwork.data(), &ldwork, &iwarn, &info, 1);
  if (info < 0) throw NumericalError("SB01BD: illegal argument " + std::to_string(-info));
  if (info == 1 || info == 2) {
    throw NumericalError("SB01BD: Schur reduction / reordering failed (info " +
                         std::to_string(info) + ")");
  }
  if (info != 0 || nap < n) {
    throw NumericalError("pole placement: only " + std::to_string(nap) + " of " +
                         std::to_string(n) + " poles assigned; (A, B) has " + std::to_string(nup) +
                         " uncontrollable mode(s)");
  }
  // Independent check of F: the eigenvalues of A + BF against the request,
  // to 1e-5 of the poles' size; for a cluster of nearly repeated poles
  // (whose eigenvalues no solver computes that well) the characteristic
  // polynomial instead, to 1e-10 of its coefficients' bound. A gain that
  // passes neither is refused, never returned.
  const Eigen::VectorXcd placed =
      Eigen::EigenSolver<Eigen::MatrixXd>(A + B * F, false).eigenvalues();
  double scale = 1.0;
  for (const auto& p : poles) scale = std::max(scale, std::abs(p));
  const double distance = SpectrumDistance(placed, poles);
  if (distance > 1e-5 * scale) {
    double rho = scale;
    for (Eigen::Index k = 0; k < placed.size(); ++k) rho = std::max(rho, std::abs(placed(k)));
    const double polynomial = PolynomialDistance(placed, poles, rho);
    if (!(polynomial <= 1e-10)) {
      throw NumericalError("pole placement: placed eigenvalues miss the requested poles by " +
                           Fmt(distance) + " and the characteristic polynomial by " +
                           Fmt(polynomial) + " (relative; ill-conditioned placement)");
    }
  }
  // A Hurwitz request gives a Hurwitz A + BF, whatever the tolerances allow.
  const bool hurwitz_request =
      std::all_of(poles.begin(), poles.end(), [](const auto& p) { return p.real() < 0.0; });
  double abscissa = -kInf;
  for (Eigen::Index k = 0; k < placed.size(); ++k) abscissa = std::max(abscissa, placed(k).real());
  if (hurwitz_request && !(abscissa < 0.0)) {
    throw NumericalError(
        "pole placement: the requested poles are stable but the closed loop "
        "has an eigenvalue at Re " +
        Fmt(abscissa) + " (ill-conditioned placement)");
  }
  return F;
}

Eigen::MatrixXd ObserverGainFromPoles(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Cm,
                                      const std::vector<std::complex<double>>& poles) {
  // eig(A + L Cm) = eig(Aᵀ + Cmᵀ Lᵀ).
  return GainFromPoles(A.transpose(), Cm.transpose(), poles).transpose();
}

Eigen::MatrixXd LqrGain(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                        const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) {
  const int n = static_cast<int>(A.rows());
  const int m = static_cast<int>(B.cols());
  if (A.cols() != n || B.rows() != n || Q.rows() != n || Q.cols() != n || R.rows() != m ||
      R.cols() != m) {
    throw InputError("", "LQR: expected A n x n, B n x m, Q n x n, R m x m");
  }
  if (!A.allFinite() || !B.allFinite()) throw InputError("", "LQR: non-finite A or B");
  ExpectSymmetric(Q, "Q");
  ExpectSymmetric(R, "R");
  if (n == 0) return Eigen::MatrixXd(m, 0);
  if (m == 0) throw NumericalError("LQR: no inputs (B has no columns)");
  if (Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Q).eigenvalues().minCoeff() <
      -1e-12 * std::max(1.0, Q.norm())) {
    throw InputError("Q", "must be positive semi-definite");
  }
  if (!(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(R).eigenvalues().minCoeff() > 0.0)) {
    throw InputError("R", "must be positive definite");
  }

  const int p = 0;  // only used for factored weights
  const int lds = 2 * n + m, ldt = 2 * n + m, ldu = 2 * n, ldl = 1;
  const int ldr = std::max(1, m);
  Eigen::MatrixXd X(n, n);
  std::vector<double> alfar(2 * n), alfai(2 * n), beta(2 * n);
  std::vector<double> S(static_cast<std::size_t>(lds) * (2 * n + m));
  std::vector<double> T(static_cast<std::size_t>(ldt) * (2 * n));
  std::vector<double> U(static_cast<std::size_t>(ldu) * (2 * n));
  std::vector<int> iwork(static_cast<std::size_t>(std::max({1, m, 2 * n})));
  const int ldwork = std::max({7 * (2 * n + 1) + 16, 16 * n, 2 * n + m, 3 * m}) + 64 * (n + m);
  std::vector<double> dwork(static_cast<std::size_t>(ldwork));
  std::vector<int> bwork(static_cast<std::size_t>(2 * n));
  Eigen::MatrixXd q = Q, r = R;  // SB02OD works in place on the weights
  double dummy_l = 0.0;
  const double tol = 0.0;
  double rcond = 0.0;
  int info = 0;
  sb02od_("C", "B", "N", "U", "Z", "S", &n, &m, &p, A.data(), &n, B.data(), &n, q.data(), &n,
          r.data(), &ldr, &dummy_l, &ldl, &rcond, X.data(), &n, alfar.data(), alfai.data(),
          beta.data(), S.data(), &lds, T.data(), &ldt, U.data(), &ldu, &tol, iwork.data(),
          dwork.data(), &ldwork, bwork.data(), &info, 1, 1, 1, 1, 1, 1);
  if (info < 0) throw NumericalError("SB02OD: illegal argument " + std::to_string(-info));
  if (info > 0) {
    static const char* const kWhy[] = {
        "",
        "the extended matrix pencil is singular",
        "the QZ algorithm failed",
        "reordering of the generalized eigenvalues failed",
        "eigenvalues changed by reordering no longer satisfy the stability condition",
        "the solution has the wrong dimension (no stabilising solution: is (A, B) stabilisable "
        "and (Q, A) without unobservable modes on the imaginary axis?)",
        "a singular matrix was met computing the solution"};
    throw NumericalError(std::string("Riccati equation (SB02OD): ") +
                         (info <= 6 ? kWhy[info] : "failed"));
  }
  X = 0.5 * (X + X.transpose()).eval();
  const Eigen::MatrixXd K = -R.ldlt().solve(B.transpose() * X);  // u = K x
  const Eigen::MatrixXd XBK = X * B * K;                         // = −X B R⁻¹ Bᵀ X
  const double residual = (Q + A.transpose() * X + X * A + XBK).norm();
  const double reference = Q.norm() + 2.0 * A.norm() * X.norm() + XBK.norm();
  if (!X.allFinite() || residual > 1e-8 * std::max(1.0, reference)) {
    throw NumericalError("Riccati equation: residual check failed (" + Fmt(residual) + ")");
  }
  const double abscissa = SpectralAbscissa(A + B * K);
  if (!(abscissa < 0.0)) {
    throw NumericalError("LQR: closed loop not Hurwitz (spectral abscissa " + Fmt(abscissa) +
                         "); (Q, A) may have unobservable modes on the imaginary axis");
  }
  return K;
}

Eigen::MatrixXd KalmanGain(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Cm,
                           const Eigen::MatrixXd& W, const Eigen::MatrixXd& V) {
  // Duality: (A, Cm) ↔ (Aᵀ, Cmᵀ); Lᵀ = −V⁻¹ Cm P.
  return LqrGain(A.transpose(), Cm.transpose(), W, V).transpose();
}

double PeriodFromFraction(double theta, double max) {
  if (!(theta > 0.0 && theta < 1.0)) {
    throw InputError("theta", "the fraction of the bound must lie in (0, 1), got " + Fmt(theta));
  }
  if (!(std::isfinite(max) && max > 0.0)) {
    throw NumericalError("period bound " + Fmt(max) + " is not a positive number");
  }
  return theta * max;
}

double CertifiedT(double theta_T, const System& system, double mu_max) {
  return PeriodFromFraction(theta_T, ComputeTMax(system, mu_max).T_max);
}

double CertifiedT(double theta_T, const TMaxDetails& graph, double mu_max) {
  return PeriodFromFraction(theta_T, graph.TMaxAt(mu_max));
}

double SensorPeriodBound(const FollowerModel& follower, const Eigen::MatrixXd& K,
                         const Eigen::MatrixXd& L, bool petm_c) {
  double bound = SensorPeriodMax(follower.A, L, follower.Cm);                         // eq:16-1
  if (petm_c) bound = std::min(bound, ActuatorPeriodMax(follower.A, follower.B, K));  // eq:16-1-2-1
  return bound;
}

double CertifiedTs(double theta, const FollowerModel& follower, const Eigen::MatrixXd& K,
                   const Eigen::MatrixXd& L, bool petm_c) {
  return PeriodFromFraction(theta, SensorPeriodBound(follower, K, L, petm_c));
}

void ApplyPeriodFractions(Problem& problem, double theta_T, const std::vector<double>& theta_Ts) {
  const int N = problem.system.N();
  if (static_cast<int>(problem.design.followers.size()) != N) {
    throw InputError("design.followers", "expected " + std::to_string(N) + " entries");
  }
  if (theta_Ts.size() != 1 && static_cast<int>(theta_Ts.size()) != N) {
    throw InputError("theta_Ts", "expected 1 or " + std::to_string(N) + " fractions");
  }
  problem.design.T =
      CertifiedT(theta_T, problem.system, std::max(problem.design.mu1, problem.design.mu2));
  for (int i = 0; i < N; ++i) {
    FollowerDesign& d = problem.design.followers[i];
    const double theta = theta_Ts.size() == 1 ? theta_Ts[0] : theta_Ts[i];
    d.Ts = CertifiedTs(theta, problem.system.followers[i], d.K, d.L, problem.design.petm_c);
  }
}

}  // namespace petune::theory
