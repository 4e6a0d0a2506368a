#include "petune/theory/internal/lyapunov.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "petune/core/internal/eigen_solvers.hpp"
#include "petune/core/errors.hpp"
#include "slicot.hpp"

namespace petune::theory {

double SpectralNorm(const Eigen::MatrixXd& M) {
  if (M.size() == 0) return 0.0;
  return Eigen::JacobiSVD<Eigen::MatrixXd>(M).singularValues()(0);
}

double SpectralAbscissa(const Eigen::MatrixXd& M) {
  if (M.rows() == 0) return -std::numeric_limits<double>::infinity();
  if (M.rows() != M.cols()) throw InputError("", "spectral abscissa of a non-square matrix");
  return Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues().real().maxCoeff();
}

LyapunovSolution SolveLyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C) {
  if (A.rows() != A.cols() || C.rows() != A.rows() || C.cols() != A.cols()) {
    throw InputError("", "Lyapunov equation: A and C must be square and of the same size");
  }
  LyapunovSolution result;
  const int n = static_cast<int>(A.rows());
  if (n == 0) {
    result.X = Eigen::MatrixXd(0, 0);
    return result;
  }
  if (!A.allFinite() || !C.allFinite()) {
    throw NumericalError("Lyapunov equation: non-finite coefficients");
  }
  Eigen::MatrixXd a = A;  // overwritten by the real Schur form
  Eigen::MatrixXd u(n, n);
  Eigen::MatrixXd x = 0.5 * (C + C.transpose());  // SB03MD needs a symmetric C
  double scale = 1.0, sep = 0.0, ferr = 0.0;
  Eigen::VectorXd wr(n), wi(n);
  std::vector<int> iwork(static_cast<std::size_t>(n) * n);
  const int ldwork = std::max(n * n, 3 * n) + 64 * n;
  std::vector<double> dwork(static_cast<std::size_t>(ldwork));
  int info = 0;
  sb03md_("C", "X", "N", "N", &n, a.data(), &n, u.data(), &n, x.data(), &n, &scale, &sep, &ferr,
          wr.data(), wi.data(), iwork.data(), dwork.data(), &ldwork, &info, 1, 1, 1, 1);
  if (info < 0) {
    throw NumericalError("SB03MD: illegal argument " + std::to_string(-info));
  }
  if (info > 0 && info <= n) {
    throw NumericalError("SB03MD: the QR algorithm failed to compute the eigenvalues");
  }
  if (info == n + 1) {
    throw NumericalError(
        "singular Lyapunov equation: A and -A^T have common or very close eigenvalues");
  }
  if (!(scale > 0.0)) throw NumericalError("SB03MD: zero scale factor (solution overflow)");
  result.X = x / scale;
  result.X = 0.5 * (result.X + result.X.transpose()).eval();
  result.residual = (A.transpose() * result.X + result.X * A - C).norm();
  const double reference = 2.0 * A.norm() * result.X.norm() + C.norm();
  result.relative_residual = reference > 0.0 ? result.residual / reference : result.residual;
  if (!result.X.allFinite() || result.relative_residual > kLyapunovResidualTolerance) {
    throw NumericalError("Lyapunov equation: residual check failed (relative residual " +
                         std::to_string(result.relative_residual) + ")");
  }
  return result;
}

Eigen::MatrixXd LyapunovMatrix(const Eigen::MatrixXd& M, double rhs) {
  const Eigen::Index n = M.rows();
  return SolveLyapunov(M, rhs * Eigen::MatrixXd::Identity(n, n)).X;
}

}  // namespace petune::theory
