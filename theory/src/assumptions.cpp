// Assumptions 1–3 of the paper and the Hurwitz conditions on K_i, L_i.
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <deque>
#include <string>
#include <vector>

#include "internal.hpp"
#include "petune/core/internal/eigen_solvers.hpp"
#include "petune/core/errors.hpp"
#include "petune/theory/graph_algebra.hpp"
#include "petune/theory/internal/lyapunov.hpp"
#include "petune/theory/theory.hpp"

namespace petune::theory {

using internal::Fmt;
using internal::Who;

PbhTest StabilisabilityTest(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  const Eigen::Index n = A.rows();
  if (A.cols() != n || B.rows() != n) {
    throw InputError("", "PBH test: A must be n x n and B n x m");
  }
  PbhTest test;
  if (n == 0) return test;
  Eigen::MatrixXd AB(n, n + B.cols());
  AB << A, B;
  const double scale = std::max(1.0, SpectralNorm(AB));
  test.tolerance = kPbhTolerance * scale;
  // Modes that are not asymptotically stable must be controllable.
  const double stable_below = -kModeStabilityTolerance * std::max(1.0, SpectralNorm(A));
  const Eigen::VectorXcd modes = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
  for (Eigen::Index k = 0; k < n; ++k) {
    const std::complex<double> lambda = modes(k);
    if (lambda.real() < stable_below) continue;
    if (lambda.imag() < 0.0) continue;  // its conjugate gives the same singular values
    Eigen::MatrixXcd M(n, n + B.cols());
    M << A.cast<std::complex<double>>() - lambda * Eigen::MatrixXcd::Identity(n, n),
        B.cast<std::complex<double>>();
    // n ≤ n + m, so there are n singular values; rank n iff the last is not ~0.
    const double sigma_min = Eigen::JacobiSVD<Eigen::MatrixXcd>(M).singularValues()(n - 1);
    test.min_sigma = std::min(test.min_sigma, sigma_min);
    if (sigma_min <= test.tolerance) {
      test.passed = false;
      test.failing_modes.push_back(lambda);
    }
  }
  return test;
}

PbhTest DetectabilityTest(const Eigen::MatrixXd& Cm, const Eigen::MatrixXd& A) {
  if (Cm.cols() != A.rows()) throw InputError("", "PBH test: Cm must have n columns");
  // rank [A − λI; Cm] = rank [Aᵀ − λI, Cmᵀ]: the dual stabilisability test.
  return StabilisabilityTest(A.transpose(), Cm.transpose());
}

GraphTest GraphSpanningTreeTest(const System& system) {
  return GraphSpanningTreeTest(system, GraphAlgebraOptions{});
}

GraphTest GraphSpanningTreeTest(const System& system, const GraphAlgebraOptions& algebra) {
  GraphTest test;
  const int N = system.N();
  // Breadth-first search from the leader along j → i (i receives from j).
  std::vector<std::vector<int>> receivers(static_cast<std::size_t>(N) + 1);
  for (const auto& [from, to] : system.graph.edges) {
    if (from >= 1 && from <= N && to >= 1 && to <= N) receivers[from].push_back(to);
  }
  std::vector<bool> reached(static_cast<std::size_t>(N) + 1, false);
  std::deque<int> queue;
  for (int i : system.graph.leader_to) {
    if (i >= 1 && i <= N && !reached[i]) {
      reached[i] = true;
      queue.push_back(i);
    }
  }
  while (!queue.empty()) {
    const int j = queue.front();
    queue.pop_front();
    for (int to : receivers[j]) {
      if (!reached[to]) {
        reached[to] = true;
        queue.push_back(to);
      }
    }
  }
  for (int i = 1; i <= N; ++i) {
    if (!reached[i]) test.unreachable.push_back(i);
  }
  test.abscissa_minus_H = AbscissaMinusH(system, algebra);
  // Lemma 1: a spanning tree rooted at the leader ⇔ −H Hurwitz; both are
  // reported, the graph search names the followers.
  // A NaN abscissa was not computed (a strongly connected block too large,
  // graph_algebra.hpp): Lemma 1 alone decides.
  test.spanning_tree = test.unreachable.empty() &&
                       (test.abscissa_minus_H < 0.0 || std::isnan(test.abscissa_minus_H));
  return test;
}

LeaderTest LeaderNeutralStabilityTest(const Eigen::MatrixXd& S) {
  LeaderTest test;
  const Eigen::Index nv = S.rows();
  if (S.cols() != nv) throw InputError("system.leader.S", "must be square");
  const double scale = std::max(1.0, SpectralNorm(S));
  test.skew_residual = (S + S.transpose()).norm();
  test.skew_symmetric = test.skew_residual <= kSkewTolerance * std::max(1.0, S.norm());
  const Eigen::VectorXcd eig = Eigen::EigenSolver<Eigen::MatrixXd>(S, false).eigenvalues();

  // Group numerically equal eigenvalues (a Jordan block splits by ~ε^{1/k});
  // the cluster mean is accurate even then.
  std::vector<bool> used(static_cast<std::size_t>(nv), false);
  test.on_imaginary_axis = true;
  test.semi_simple = true;
  test.max_abs_real_part = 0.0;
  for (Eigen::Index k = 0; k < nv; ++k) {
    if (used[k]) continue;
    std::vector<Eigen::Index> cluster;
    for (Eigen::Index l = k; l < nv; ++l) {
      if (!used[l] && std::abs(eig(l) - eig(k)) <= kEigenvalueClusterTolerance * scale) {
        used[l] = true;
        cluster.push_back(l);
      }
    }
    std::complex<double> mean = 0.0;
    for (Eigen::Index l : cluster) mean += eig(l);
    mean /= static_cast<double>(cluster.size());
    test.max_abs_real_part = std::max(test.max_abs_real_part, std::fabs(mean.real()));
    if (std::fabs(mean.real()) > kImaginaryAxisTolerance * scale) {
      if (test.on_imaginary_axis) {
        test.detail = "eigenvalue " + Fmt(mean) + " is not on the imaginary axis";
      }
      test.on_imaginary_axis = false;
      continue;
    }
    // Semi-simple: geometric multiplicity (dim ker(S − λI)) = algebraic.
    const Eigen::MatrixXcd shifted =
        S.cast<std::complex<double>>() - mean * Eigen::MatrixXcd::Identity(nv, nv);
    const Eigen::VectorXd sigma = Eigen::JacobiSVD<Eigen::MatrixXcd>(shifted).singularValues();
    const auto geometric =
        static_cast<std::size_t>((sigma.array() <= kRankTolerance * scale).count());
    if (geometric < cluster.size()) {
      if (test.semi_simple && test.on_imaginary_axis) {
        test.detail = "eigenvalue " + Fmt(mean) + " (multiplicity " +
                      std::to_string(cluster.size()) + ") is not semi-simple (a Jordan block)";
      }
      test.semi_simple = false;
    }
  }
  test.neutrally_stable = test.on_imaginary_axis && test.semi_simple;
  return test;
}

RegulatorSolution SolveRegulatorEquations(const Eigen::MatrixXd& S, const Eigen::MatrixXd& A,
                                          const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                                          const Eigen::MatrixXd& D, const Eigen::MatrixXd& E,
                                          const Eigen::MatrixXd& F) {
  const Eigen::Index nv = S.rows(), n = A.rows(), m = B.cols(), ne = C.rows();
  if (S.cols() != nv || A.cols() != n || B.rows() != n || C.cols() != n || D.rows() != ne ||
      D.cols() != m || E.rows() != n || E.cols() != nv || F.rows() != ne || F.cols() != nv) {
    throw InputError("", "regulator equations: inconsistent matrix sizes");
  }
  // eq:4-1 as 𝒜χ = β: with Z = col(X, U), J Z S − M Z = col(E, F), where
  // J = [I 0; 0 0] and M = [A B; C D]; vec(J Z S) = (Sᵀ ⊗ J) vec(Z).
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n + ne, n + m);
  J.topLeftCorner(n, n).setIdentity();
  Eigen::MatrixXd M(n + ne, n + m);
  M << A, B, C, D;
  const Eigen::MatrixXd calA =
      internal::Kron(S.transpose(), J) - internal::Kron(Eigen::MatrixXd::Identity(nv, nv), M);
  Eigen::MatrixXd EF(n + ne, nv);
  EF << E, F;
  const Eigen::VectorXd beta = Eigen::Map<const Eigen::VectorXd>(EF.data(), EF.size());

  RegulatorSolution solution;
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(calA);
  const Eigen::VectorXd chi = cod.solve(beta);  // least squares, minimum norm
  const Eigen::MatrixXd Z = Eigen::Map<const Eigen::MatrixXd>(chi.data(), n + m, nv);
  solution.X = Z.topRows(n);
  solution.U = Z.bottomRows(m);
  const double reference = std::max(1.0, SpectralNorm(calA) * chi.norm() + beta.norm());
  solution.residual = (calA * chi - beta).norm() / reference;
  solution.solvable = solution.residual <= kRegulatorTolerance;
  solution.unique = cod.rank() == calA.cols();
  return solution;
}

RegulatorSolution SolveRegulatorEquations(const Eigen::MatrixXd& S, const FollowerModel& follower) {
  return SolveRegulatorEquations(S, follower.A, follower.B, follower.C, follower.D, follower.E,
                                 follower.F);
}

namespace {

std::string Modes(const std::vector<std::complex<double>>& modes) {
  std::string out;
  for (std::size_t k = 0; k < modes.size(); ++k) {
    if (k > 0) out += ", ";
    out += Fmt(modes[k]);
    if (modes[k].imag() != 0.0) out += " (and conjugate)";
  }
  return out;
}

Check PbhCheck(const std::string& name, int follower, const PbhTest& test, const std::string& pair,
               const std::string& property, const std::string& mode_kind) {
  Check c;
  c.name = name;
  c.follower = follower;
  c.passed = test.passed;
  c.value = test.min_sigma;
  c.limit = test.tolerance;
  c.label = pair + " " + property + " (PBH)";
  if (test.passed) {
    c.message = Who(follower) + pair + " is " + property +
                (std::isinf(test.min_sigma) ? " (A_i is Hurwitz)"
                                            : " (PBH sigma_min = " + Fmt(test.min_sigma) + " > " +
                                                  Fmt(test.tolerance) + ")");
  } else {
    c.message = Who(follower) + pair + " is not " + property + ": " + mode_kind + " mode " +
                Modes(test.failing_modes) + " (PBH sigma_min = " + Fmt(test.min_sigma) +
                " <= " + Fmt(test.tolerance) + ")";
  }
  return c;
}

Check HurwitzCheck(const std::string& name, int follower, double abscissa,
                   const std::string& matrix) {
  Check c;
  c.name = name;
  c.follower = follower;
  c.passed = abscissa < 0.0;
  c.value = abscissa;
  c.limit = 0.0;
  c.label = matrix + " Hurwitz";
  c.message = Who(follower) + matrix + (c.passed ? " is" : " is not") +
              " Hurwitz (spectral abscissa " + Fmt(abscissa) + ")";
  return c;
}

}  // namespace

AssumptionReport CheckAssumptions(const Problem& problem) {
  return CheckAssumptions(problem, GraphAlgebraOptions{});
}

AssumptionReport CheckAssumptions(const Problem& problem, const GraphAlgebraOptions& algebra) {
  internal::ValidateForTheory(problem);
  const System& sys = problem.system;
  AssumptionReport report;

  // Assumption 1 / Lemma 1.
  report.graph = GraphSpanningTreeTest(sys, algebra);
  {
    Check c;
    c.name = "spanning_tree";
    c.passed = report.graph.spanning_tree;
    c.value = report.graph.abscissa_minus_H;
    c.limit = 0.0;
    c.label = "spanning tree from the leader (-H Hurwitz)";
    if (c.passed && std::isnan(c.value)) {
      c.message =
          "graph: the leader reaches every follower (max Re eig(-H) not computed: a strongly "
          "connected block is above the eigenvalue size limit; -H is Hurwitz by Lemma 1)";
    } else if (c.passed) {
      c.message =
          "graph: the leader reaches every follower (max Re eig(-H) = " + Fmt(c.value) + ")";
    } else if (!report.graph.unreachable.empty()) {
      c.message = "graph: no directed spanning tree rooted at the leader: it cannot reach " +
                  std::string(report.graph.unreachable.size() == 1 ? "follower " : "followers ") +
                  internal::JoinFollowers(report.graph.unreachable);
    } else {
      c.message = "graph: -H is not Hurwitz (max Re eig(-H) = " + Fmt(c.value) + ")";
    }
    report.checks.push_back(c);
  }

  // Assumption 2, and the skew symmetry the proof uses (a note).
  report.leader = LeaderNeutralStabilityTest(sys.leader.S);
  {
    Check c;
    c.name = "leader_neutrally_stable";
    c.passed = report.leader.neutrally_stable;
    c.value = report.leader.max_abs_real_part;
    c.limit = kImaginaryAxisTolerance * std::max(1.0, SpectralNorm(sys.leader.S));
    c.label = "S neutrally stable (Assumption 2)";
    c.message = c.passed ? "leader: S is neutrally stable"
                         : "leader: S is not neutrally stable: " + report.leader.detail;
    report.checks.push_back(c);
  }
  {
    Check c;
    c.name = "leader_skew_symmetric";
    c.required = false;
    c.passed = report.leader.skew_symmetric;
    c.value = report.leader.skew_residual;
    c.limit = kSkewTolerance * std::max(1.0, sys.leader.S.norm());
    c.label = "S skew-symmetric (note)";
    c.message = c.passed
                    ? "leader: S is skew-symmetric"
                    : "leader: S is not skew-symmetric (||S + S^T||_F = " + Fmt(c.value) +
                          "); the proof (Appendix A, step 5) assumes S^T = -S, which a change of "
                          "leader coordinates gives for any neutrally stable S";
    report.checks.push_back(c);
  }

  // Assumption 3 and the Hurwitz conditions, per follower.
  for (int i = 0; i < sys.N(); ++i) {
    const int who = i + 1;
    const FollowerModel& f = sys.followers[i];
    const FollowerDesign& d = problem.design.followers[i];
    FollowerAssumptions fa;
    fa.stabilisability = StabilisabilityTest(f.A, f.B);
    fa.detectability = DetectabilityTest(f.Cm, f.A);
    fa.regulator = SolveRegulatorEquations(sys.leader.S, f);
    fa.abscissa_A_BK = SpectralAbscissa(f.A + f.B * d.K);
    fa.abscissa_A_LCm = SpectralAbscissa(f.A + d.L * f.Cm);

    report.checks.push_back(PbhCheck("stabilisable", who, fa.stabilisability, "(A_i, B_i)",
                                     "stabilisable", "uncontrollable"));
    report.checks.push_back(
        PbhCheck("detectable", who, fa.detectability, "(C_mi, A_i)", "detectable", "unobservable"));
    {
      Check c;
      c.name = "regulator_equations";
      c.follower = who;
      c.passed = fa.regulator.solvable;
      c.value = fa.regulator.residual;
      c.limit = kRegulatorTolerance;
      c.label = "regulator equations (eq:4-1)";
      c.message = Who(who) +
                  (c.passed ? std::string("the regulator equations (eq:4-1) are solvable") +
                                  (fa.regulator.unique ? "" : " (solution not unique)")
                            : std::string("the regulator equations (eq:4-1) have no solution")) +
                  " (relative residual " + Fmt(c.value) + ")";
      report.checks.push_back(c);
    }
    report.checks.push_back(HurwitzCheck("A_BK_hurwitz", who, fa.abscissa_A_BK, "A_i + B_i K_i"));
    report.checks.push_back(
        HurwitzCheck("A_LCm_hurwitz", who, fa.abscissa_A_LCm, "A_i + L_i C_mi"));
    report.followers.push_back(std::move(fa));
  }
  return report;
}

}  // namespace petune::theory
