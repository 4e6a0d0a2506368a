// The verdict (Certify) and the helpers shared by the theory sources.
#include "petune/theory/theory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "internal.hpp"
#include "petune/core/errors.hpp"

namespace petune::theory {

namespace internal {

std::string Fmt(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", x);
  return buffer;
}

std::string Fmt(std::complex<double> z) {
  if (z.imag() == 0.0) return Fmt(z.real());
  return Fmt(z.real()) + (z.imag() < 0 ? "-" : "+") + Fmt(std::fabs(z.imag())) + "i";
}

std::string JoinFollowers(const std::vector<int>& followers) {
  std::string out;
  for (std::size_t k = 0; k < followers.size(); ++k) {
    if (k > 0) out += k + 1 == followers.size() ? " and " : ", ";
    out += std::to_string(followers[k]);
  }
  return out;
}

std::string Who(int follower) {
  return follower >= 1 ? "follower " + std::to_string(follower) + ": " : "";
}

double Margin(double value, double limit) {
  if (!std::isfinite(limit) || !(limit > 0.0) || !std::isfinite(value)) return kNaN;
  return 1.0 - value / limit;
}

Eigen::MatrixXd Kron(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  Eigen::MatrixXd K(A.rows() * B.rows(), A.cols() * B.cols());
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    for (Eigen::Index j = 0; j < A.cols(); ++j) {
      K.block(i * B.rows(), j * B.cols(), B.rows(), B.cols()) = A(i, j) * B;
    }
  }
  return K;
}

bool AllRequiredPassed(const std::vector<Check>& checks) {
  for (const Check& c : checks) {
    if (c.required && !c.passed) return false;
  }
  return true;
}

namespace {

void ExpectSize(const Eigen::MatrixXd& M, Eigen::Index rows, Eigen::Index cols,
                const std::string& path) {
  if (M.rows() != rows || M.cols() != cols) {
    throw InputError(path, "expected " + std::to_string(rows) + "x" + std::to_string(cols) +
                               ", got " + std::to_string(M.rows()) + "x" +
                               std::to_string(M.cols()));
  }
  if (!M.allFinite()) throw InputError(path, "non-finite entry");
}

void ExpectPositive(double x, const std::string& path) {
  if (!(std::isfinite(x) && x > 0.0)) throw InputError(path, "must be a positive number");
}

void ExpectNonNegative(double x, const std::string& path) {
  if (!(std::isfinite(x) && x >= 0.0)) throw InputError(path, "must be a non-negative number");
}

}  // namespace

void ValidateForTheory(const Problem& problem) {
  const System& sys = problem.system;
  const Eigen::Index nv = sys.leader.S.rows();
  if (nv == 0) throw InputError("system.leader.S", "empty matrix");
  ExpectSize(sys.leader.S, nv, nv, "system.leader.S");
  if (sys.leader.v0.size() != nv) {
    throw InputError("system.leader.v0", "expected " + std::to_string(nv) + " entries");
  }
  if (!sys.leader.v0.allFinite()) throw InputError("system.leader.v0", "non-finite entry");
  const int N = sys.N();
  if (N == 0) throw InputError("system.followers", "no followers");
  if (static_cast<int>(problem.design.followers.size()) != N) {
    throw InputError("design.followers", "expected " + std::to_string(N) + " entries, got " +
                                             std::to_string(problem.design.followers.size()));
  }
  for (int i = 0; i < N; ++i) {
    const FollowerModel& f = sys.followers[i];
    const std::string p = "system.followers[" + std::to_string(i) + "].";
    const Eigen::Index n = f.A.rows(), m = f.B.cols(), ne = f.C.rows(), ny = f.Cm.rows();
    if (n == 0) throw InputError(p + "A", "empty matrix");
    ExpectSize(f.A, n, n, p + "A");
    ExpectSize(f.B, n, m, p + "B");
    ExpectSize(f.C, ne, n, p + "C");
    ExpectSize(f.D, ne, m, p + "D");
    ExpectSize(f.E, n, nv, p + "E");
    ExpectSize(f.F, ne, nv, p + "F");
    ExpectSize(f.Cm, ny, n, p + "Cm");
    const FollowerDesign& d = problem.design.followers[i];
    const std::string q = "design.followers[" + std::to_string(i) + "].";
    ExpectSize(d.K, m, n, q + "K");
    ExpectSize(d.L, n, ny, q + "L");
    ExpectPositive(d.Ts, q + "Ts");
    ExpectNonNegative(d.iota_psi_bar, q + "iota_psi_bar");
    ExpectNonNegative(d.iota_omega_bar, q + "iota_omega_bar");
  }
  for (int i : sys.graph.leader_to) {
    if (i < 1 || i > N)
      throw InputError("system.graph.leader_to", "no follower " + std::to_string(i));
  }
  for (const auto& [j, i] : sys.graph.edges) {
    if (i < 1 || i > N || j < 1 || j > N) {
      throw InputError("system.graph.edges", "no follower in edge [" + std::to_string(j) + ", " +
                                                 std::to_string(i) + "]");
    }
  }
  ExpectPositive(problem.design.mu1, "design.mu1");
  ExpectPositive(problem.design.mu2, "design.mu2");
  ExpectPositive(problem.design.T, "design.T");
  ExpectPositive(problem.theory.epsilon, "theory.epsilon");
  ExpectPositive(problem.theory.zeta1, "theory.zeta1");
  ExpectNonNegative(problem.theory.zeta2, "theory.zeta2");
  ExpectPositive(problem.theory.zeta3, "theory.zeta3");
}

}  // namespace internal

const char* ToString(PhiReading reading) {
  switch (reading) {
    case PhiReading::kPaper:
      return "paper";
    case PhiReading::kPrinted:
      return "printed";
    case PhiReading::kDerived:
      return "derived";
  }
  return "paper";
}

PhiOptions OptionsFor(PhiReading reading) {
  PhiOptions options;
  switch (reading) {
    case PhiReading::kPaper:
      break;
    case PhiReading::kPrinted:
      options.phi3_sqrt = false;
      break;
    case PhiReading::kDerived:
      options.phi6_RB = true;
      break;
  }
  return options;
}

bool AssumptionReport::passed() const { return internal::AllRequiredPassed(checks); }
bool BoundsReport::passed() const { return internal::AllRequiredPassed(checks); }

std::vector<Check> CertificationReport::Failures() const {
  std::vector<Check> failures;
  for (const Check& c : checks) {
    if (c.required && !c.passed) failures.push_back(c);
  }
  return failures;
}

std::string CertificationReport::BriefReport() const {
  if (certified) return "certified";
  const std::vector<Check> failures = Failures();
  constexpr std::size_t kShown = 3;
  std::string out = "not certified: ";
  for (std::size_t k = 0; k < failures.size() && k < kShown; ++k) {
    if (k > 0) out += "; ";
    out += failures[k].message;
  }
  if (failures.size() > kShown) {
    out += " (and " + std::to_string(failures.size() - kShown) + " more)";
  }
  return out;
}

CertificationReport Certify(const Problem& problem, PhiReading reading) {
  return Certify(problem, reading, GraphAlgebraOptions{});
}

CertificationReport Certify(const Problem& problem, PhiReading reading,
                            const GraphAlgebraOptions& algebra) {
  CertificationReport report;
  report.assumptions = CheckAssumptions(problem, algebra);
  report.bounds = ComputeBounds(problem, reading, algebra);
  report.checks = report.assumptions.checks;
  report.checks.insert(report.checks.end(), report.bounds.checks.begin(),
                       report.bounds.checks.end());
  report.certified = internal::AllRequiredPassed(report.checks);
  report.warnings = ThresholdDecayWarnings(problem, -report.assumptions.graph.abscissa_minus_H);
  return report;
}

namespace {

// "followers 1, 2 and 4", or "12 of 100 followers" for a long list.
std::string FollowersText(const std::vector<int>& followers, int N) {
  if (followers.size() == static_cast<std::size_t>(N) && N > 1) return "every follower";
  if (followers.size() > 8)
    return std::to_string(followers.size()) + " of " + std::to_string(N) + " followers";
  return (followers.size() == 1 ? "follower " : "followers ") + internal::JoinFollowers(followers);
}

// A rate to stay below, in 3 digits that do not round above it.
std::string Below(double rate) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", rate * (1.0 - 5e-3));
  return text;
}

}  // namespace

std::vector<std::string> ThresholdDecayWarnings(const Problem& problem, double min_re_lambda_H) {
  std::vector<std::string> out;
  if (!(min_re_lambda_H > 0.0) || !std::isfinite(min_re_lambda_H)) return out;
  const Design& d = problem.design;
  const int N = static_cast<int>(d.followers.size());
  struct Rate {
    const char* parameter;
    double FollowerDesign::*gamma;
    double mu;
    std::string mu_text;
    const char* estimate;
    const char* raise;  // the μ that sets the rate
  };
  const Rate rates[] = {
      {"gamma_S", &FollowerDesign::gamma_S, d.mu1, "mu1", "S_hat_i", "mu1"},
      {"gamma_v", &FollowerDesign::gamma_v, std::min(d.mu1, d.mu2),
       d.mu2 <= d.mu1 ? "mu2" : "min(mu1, mu2) = mu1", "v_hat_i", d.mu2 <= d.mu1 ? "mu2" : "mu1"},
  };
  for (const Rate& r : rates) {
    const double rate = r.mu * min_re_lambda_H;
    std::vector<int> fast;
    double fastest = 0.0;
    for (int i = 0; i < N; ++i) {
      const double gamma = d.followers[i].*r.gamma;
      if (gamma > rate) {
        fast.push_back(i + 1);
        fastest = std::max(fastest, gamma);
      }
    }
    if (fast.empty()) continue;
    out.push_back(std::string("PETM-A: ") + r.parameter + " = " + internal::Fmt(fastest) +
                  " 1/s (" + FollowersText(fast, N) + ") decays faster than the observer's " +
                  r.estimate + " can follow, " + r.mu_text +
                  " * min Re eig(H) = " + internal::Fmt(r.mu) + " * " +
                  internal::Fmt(min_re_lambda_H) + " = " + internal::Fmt(rate) +
                  " 1/s (eq:9, eq:10-3; Appendix A, step 2): late in the "
                  "run the estimates' changes outgrow the threshold and PETM-A broadcasts at "
                  "almost every instant; take " +
                  r.parameter + " <= " + Below(rate) + " (--set " + r.parameter + "=" +
                  Below(rate) + ") or raise " + r.raise);
  }
  return out;
}

}  // namespace petune::theory
