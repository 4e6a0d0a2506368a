#pragma once
// Build time only: explicit instantiation declarations of the Eigen dense
// decompositions petune uses (MatrixXd, MatrixXcd), compiled once in
// core/src/eigen_solvers_real.cpp and eigen_solvers_complex.cpp instead of
// in every file that calls them (each several seconds of instantiation and
// optimisation: core/theory/src/assumptions.cpp 45 s -> 10 s CPU with
// GCC 12 -O3). Include it where EigenSolver, SelfAdjointEigenSolver,
// ComplexEigenSolver, JacobiSVD, ColPivHouseholderQR or
// CompleteOrthogonalDecomposition are used; the code compiled is the same.
// A constructor given an expression (EigenSolver(A + B * K)) still
// instantiates a small compute<Expr> in the caller, but the Hessenberg,
// Schur and eigenvector steps are the shared ones.
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>

#define PETUNE_EIGEN_SOLVERS_REAL(EXTERN)                                                          \
  namespace Eigen {                                                                                \
  EXTERN template class HessenbergDecomposition<MatrixXd>;                                         \
  EXTERN template class RealSchur<MatrixXd>;                                                       \
  EXTERN template RealSchur<MatrixXd>& RealSchur<MatrixXd>::compute(const EigenBase<MatrixXd>&,    \
                                                                    bool);                         \
  EXTERN template RealSchur<MatrixXd>& RealSchur<MatrixXd>::computeFromHessenberg(                 \
      const internal::HessenbergDecompositionMatrixHReturnType<MatrixXd>&, const MatrixXd&, bool); \
  EXTERN template class EigenSolver<MatrixXd>;                                                     \
  EXTERN template EigenSolver<MatrixXd>& EigenSolver<MatrixXd>::compute(                           \
      const EigenBase<MatrixXd>&, bool);                                                           \
  EXTERN template class SelfAdjointEigenSolver<MatrixXd>;                                          \
  EXTERN template SelfAdjointEigenSolver<MatrixXd>& SelfAdjointEigenSolver<MatrixXd>::compute(     \
      const EigenBase<MatrixXd>&, int);                                                            \
  EXTERN template class ColPivHouseholderQR<MatrixXd>;                                             \
  EXTERN template ColPivHouseholderQR<MatrixXd>& ColPivHouseholderQR<MatrixXd>::compute(           \
      const EigenBase<MatrixXd>&);                                                                 \
  EXTERN template class CompleteOrthogonalDecomposition<MatrixXd>;                                 \
  EXTERN template CompleteOrthogonalDecomposition<MatrixXd>&                                       \
  CompleteOrthogonalDecomposition<MatrixXd>::compute(const EigenBase<MatrixXd>&);                  \
  EXTERN template void CompleteOrthogonalDecomposition<MatrixXd>::_solve_impl(const VectorXd&,     \
                                                                              VectorXd&) const;    \
  EXTERN template class JacobiSVD<MatrixXd>;                                                       \
  }

#define PETUNE_EIGEN_SOLVERS_COMPLEX(EXTERN)                                               \
  namespace Eigen {                                                                        \
  EXTERN template class HessenbergDecomposition<MatrixXcd>;                                \
  EXTERN template class ComplexSchur<MatrixXcd>;                                           \
  EXTERN template ComplexSchur<MatrixXcd>& ComplexSchur<MatrixXcd>::compute(               \
      const EigenBase<MatrixXcd>&, bool);                                                  \
  EXTERN template class ComplexEigenSolver<MatrixXcd>;                                     \
  EXTERN template ComplexEigenSolver<MatrixXcd>& ComplexEigenSolver<MatrixXcd>::compute(   \
      const EigenBase<MatrixXcd>&, bool);                                                  \
  EXTERN template class ColPivHouseholderQR<MatrixXcd>;                                    \
  EXTERN template ColPivHouseholderQR<MatrixXcd>& ColPivHouseholderQR<MatrixXcd>::compute( \
      const EigenBase<MatrixXcd>&);                                                        \
  EXTERN template class JacobiSVD<MatrixXcd>;                                              \
  }

#ifndef PETUNE_EIGEN_SOLVERS_INSTANTIATE
PETUNE_EIGEN_SOLVERS_REAL(extern)
PETUNE_EIGEN_SOLVERS_COMPLEX(extern)
#endif
