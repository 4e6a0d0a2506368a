// Internal to petune's own targets, not installed (docs/library.md).
// Linear-algebra building blocks of the theory: spectral norm and abscissa,
// Lyapunov equations through SLICOT SB03MD, each solution checked by its
// residual.
#pragma once

#include <Eigen/Core>

namespace petune::theory {

// ‖M‖, the spectral norm (largest singular value); 0 for an empty matrix.
// The paper's ‖·‖ is this 2-norm throughout (Notations, Section 1).
double SpectralNorm(const Eigen::MatrixXd& M);

// max Re λ(M) (−inf for an empty matrix). M is Hurwitz iff this is < 0.
double SpectralAbscissa(const Eigen::MatrixXd& M);

// Largest relative residual accepted from a Lyapunov solve:
// ‖AᵀX + XA − C‖_F ≤ kLyapunovResidualTolerance · (2‖A‖_F ‖X‖_F + ‖C‖_F).
// SB03MD is backward stable, so a correct solve lands near machine epsilon;
// anything above this bound means the equation is (nearly) singular.
inline constexpr double kLyapunovResidualTolerance = 1e-8;

struct LyapunovSolution {
  Eigen::MatrixXd X;               // symmetric solution
  double residual = 0.0;           // ‖AᵀX + XA − C‖_F
  double relative_residual = 0.0;  // residual / (2‖A‖_F ‖X‖_F + ‖C‖_F)
};

// Solves the continuous Lyapunov equation Aᵀ X + X A = C (C symmetric) with
// SLICOT SB03MD (DICO = 'C', Bartels–Stewart on the real Schur form).
// Throws petune::NumericalError when A and −Aᵀ share (or nearly share) an
// eigenvalue (a singular equation), when SB03MD fails, or when the residual
// check fails; petune::InputError when the sizes do not match.
LyapunovSolution SolveLyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C);

// The paper's Lyapunov matrices: X with X M + Mᵀ X = rhs · I.
//   P H + Hᵀ P = 2I                 (eq:10-1, rhs = +2, −H Hurwitz)
//   Q (A + L Cm) + (A + L Cm)ᵀ Q = −2I  (eq:16-1, rhs = −2)
//   R (A + B K) + (A + B K)ᵀ R = −2I    (eq:16-1-2-1, rhs = −2)
Eigen::MatrixXd LyapunovMatrix(const Eigen::MatrixXd& M, double rhs);

}  // namespace petune::theory
