// The graph's linear algebra at scale (docs/design.md §2.1): H = L + diag(a0)
// as a sparse matrix, max Re λ(−H) per strongly connected component, the
// Lyapunov matrix P of eq:10-1 as a sparse matrix by a block recurrence on
// the block-triangular form of H, spectral norms by Lanczos (Spectra) on MᵀM
// applied matrix-free, and T_max from any approximation of P with its error
// bounded a posteriori (docs/theory.md §2.1).
//
// Small graphs keep the dense path (SVDs, eigenvalues and SB03MD on the
// dense H): GraphAlgebraOptions picks the path by the number of followers,
// or forces one (the tests compare the two).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "petune/core/model.hpp"

namespace petune::theory {

enum class AlgebraPath {
  kAuto,        // dense for N ≤ dense_max_followers, structured above
  kDense,       // dense H, JacobiSVD norms, EigenSolver abscissa, SB03MD
  kStructured,  // sparse H, SCC blocks, sparse P by block recurrence, Lanczos norms, error bound
};
const char* ToString(AlgebraPath path);

struct GraphAlgebraOptions {
  AlgebraPath path = AlgebraPath::kAuto;
  // kAuto uses the dense path up to this many followers. Measured
  // (bench/bench_network.cpp, BM_TMaxDense / BM_TMaxStructured): the
  // structured path is faster from N = 8 on (37 vs 12 µs at 8, 5.3 ms vs
  // 0.28 ms at 64); below 16 both take < 0.2 ms, and the dense path keeps
  // the paper's and the bundled examples' numbers bit for bit.
  int dense_max_followers = 16;
  // Structured path: a strongly connected component of s followers makes a
  // dense s × s block of H whose Schur form and Sylvester solves cost O(s³);
  // above this size T_max is not computed and its check says so (the other
  // bounds are per follower and still computed).
  int max_lyapunov_followers = 4096;
  // Structured path: P_ij ≠ 0 only where followers i and j have a common
  // follower downstream (few pairs on trees, all on chains and grids); above
  // this many stored entries (i ≤ j; ≈ 110 bytes each at the peak, P and
  // its residual's products: measured 0.98 GB for a 4096-follower grid's
  // 8.4e6) T_max is not computed: 4e7 ≈ 4.4 GB, within 8 GiB.
  std::int64_t max_lyapunov_nonzeros = 40'000'000;
  // Relative tolerance of the Lanczos iteration on λmax(MᵀM) (Spectra).
  double lanczos_tolerance = 1e-12;

  bool Dense(int followers) const {
    return path == AlgebraPath::kDense ||
           (path == AlgebraPath::kAuto && followers <= dense_max_followers);
  }
};

// H = L + diag(a0) (docs/design.md §1.1) as a sparse matrix; the same entries
// as HMatrix(system).
Eigen::SparseMatrix<double> HSparse(const System& system);

// The strongly connected components of the follower graph (j → i when i
// receives from j), ordered so that H permuted by `order` is block upper
// triangular: H(order[a], order[b]) = 0 whenever a's block comes after b's.
struct GraphBlocks {
  std::vector<int> order;        // 0-based followers, block by block
  std::vector<int> block_start;  // offsets into `order`; one past the last block at the end
  int blocks() const { return static_cast<int>(block_start.size()) - 1; }
};
GraphBlocks StronglyConnectedBlocks(const System& system);

// max Re λ(−H): the eigenvalues of a block-triangular matrix are those of its
// diagonal blocks, so only the strongly connected components' blocks are
// decomposed (structured path); EigenSolver on the dense −H otherwise.
// NaN when a block has more than options.max_lyapunov_followers followers
// (its eigenvalues would cost O(size³)); GraphSpanningTreeTest then relies
// on Lemma 1 (−H Hurwitz ⇔ the leader reaches every follower).
double AbscissaMinusH(const System& system, const GraphAlgebraOptions& options = {});

// λmax(G)^{1/2} for a symmetric positive semidefinite operator G = MᵀM of
// order n given as y = G x, by Lanczos (Spectra SymEigsSolver). The norm
// ‖M‖ without forming M or MᵀM. Throws NumericalError when it does not converge.
double SpectralNormOfGram(Eigen::Index n,
                          const std::function<void(const double* x, double* y)>& gram,
                          double tolerance = 1e-12);

// ‖M‖ of a sparse matrix: dense JacobiSVD for small M, Lanczos on MᵀM otherwise.
double SparseSpectralNorm(const Eigen::SparseMatrix<double>& M, double tolerance = 1e-12);

// ‖M‖ by Lanczos with its a-posteriori error: `value` = √θ for the Ritz value
// θ = xᵀGx of the unit Ritz vector x, and `upper` = √(θ + ‖Gx − θx‖). G has
// an eigenvalue in [θ − ‖Gx − θx‖, θ + ‖Gx − θx‖] (the residual bound for
// symmetric G), and θ ≤ λmax(G) always; `upper` bounds ‖M‖ when that
// eigenvalue is λmax, the one Lanczos converges to (docs/theory.md §2.1).
struct NormBound {
  double value = std::numeric_limits<double>::quiet_NaN();
  double upper = std::numeric_limits<double>::quiet_NaN();
};
NormBound SpectralNormBoundOfGram(Eigen::Index n,
                                  const std::function<void(const double* x, double* y)>& gram,
                                  double tolerance = 1e-12);

// eq:10-1 with its ingredients.
//
// On the structured path norm_H and norm_PH are upper bounds (so T_max is a
// lower bound of eq:10-1's value): the Lanczos residual bound of each norm,
// plus, for ‖PH‖, the error of the computed P̃ bounded by its residual
// r ≥ ‖P̃H + HᵀP̃ − 2I‖: (1 − r/2)P ≼ P̃ ≼ (1 + r/2)P (docs/theory.md §2.1).
// On the dense path they are the SVD's values (errors at rounding level).
struct TMaxDetails {
  double T_max = std::numeric_limits<double>::quiet_NaN();
  double norm_H = std::numeric_limits<double>::quiet_NaN();
  double norm_PH = std::numeric_limits<double>::quiet_NaN();
  Eigen::MatrixXd P;  // P H + Hᵀ P = 2I: dense path only (empty on the structured path)
  Eigen::SparseMatrix<double> P_sparse;  // structured path: P̃, both triangles (exactly symmetric)

  AlgebraPath path = AlgebraPath::kDense;  // the path that computed these (never kAuto)
  double norm_H_computed = std::numeric_limits<double>::quiet_NaN();   // Lanczos/SVD value
  double norm_PH_computed = std::numeric_limits<double>::quiet_NaN();  // ‖P̃H‖, Lanczos/SVD
  // Structured: r ≥ ‖P̃H + HᵀP̃ − 2I‖₂, rounding of its evaluation included;
  // dense: the Frobenius norm of the computed residual.
  double lyapunov_residual = std::numeric_limits<double>::quiet_NaN();
  double lanczos_tolerance = std::numeric_limits<double>::quiet_NaN();  // structured only
  std::int64_t P_nonzeros = 0;  // structured: stored entries of P̃ (i ≤ j)
  int largest_block = 0;        // structured: followers in the largest strongly connected block

  // 1 − T_max / T_max(computed norms): how much the certified T_max is below
  // the point value for the error bounds (0 on the dense path).
  double RelativeMargin() const;
  // One line for `petune check`: the path, the method and its tolerance.
  std::string Method() const;

  // eq:10-1 at any μ_max from the same ‖H‖ and ‖P H‖, which do not depend
  // on μ: a tuning run solves the graph's Lyapunov equation once, not once
  // per evaluation. Throws InputError for a bad μ_max.
  double TMaxAt(double mu_max) const;
};
// T_max = 1 / (μ_max (‖P H‖ + 1) ‖H‖) (eq:10-1). Throws InputError for a bad
// μ_max, NumericalError when −H is not Hurwitz, the Lyapunov solve fails, or
// P is too large for the structured path (a strongly connected block above
// options.max_lyapunov_followers, more than options.max_lyapunov_nonzeros
// entries; the message says why). Structured: SparseGraphLyapunov, then
// TMaxFromApproximation.
TMaxDetails ComputeTMax(const System& system, double mu_max,
                        const GraphAlgebraOptions& options = {});

// P with P H + Hᵀ P = 2I (eq:10-1) on the structured path, as a sparse
// matrix: H permuted to block upper triangular form (StronglyConnectedBlocks),
// P solved block by block, H_IIᵀ P_IJ + P_IJ H_JJ = 2δ_IJ I − Σ_{K→I} H_KIᵀ P_KJ
// − Σ_{K→J} P_IK H_KJ (K receives from I or J), with LAPACK dtrsyl on the
// diagonal blocks' real Schur forms; only the blocks P_IJ of I and J with a
// common block downstream are nonzero. Throws NumericalError when a block
// has more than options.max_lyapunov_followers followers, P more than
// options.max_lyapunov_nonzeros entries, or a Sylvester solve is singular.
// P̃ is exactly symmetric; its accuracy is TMaxFromApproximation's business.
struct SparseLyapunov {
  Eigen::SparseMatrix<double> P;  // both triangles, followers' numbering
  std::int64_t nonzeros = 0;      // entries with i ≤ j
  int largest_block = 0;
};
SparseLyapunov SparseGraphLyapunov(const System& system, const GraphAlgebraOptions& options = {});

// T_max (eq:10-1) with rigorous error accounting from any symmetric
// approximation P̃ of the P with P H + Hᵀ P = 2I (−H Hurwitz, the caller's
// check): r ≥ ‖P̃H + HᵀP̃ − 2I‖₂ (column sums of |R| plus the rounding of
// their evaluation), ‖P‖ ≤ ‖P̃‖/(1 − r/2), and with a ≥ ‖P̃H‖,
// b = (r/2)√(‖P‖‖H‖):
//   ‖PH‖ ≤ min(a + (r/2)‖P‖‖H‖, ((b + √(b² + 4a))/2)²),
// ‖P̃H‖, ‖P̃‖ and ‖H‖ from SpectralNormBoundOfGram's upper values (‖P̃‖ also
// ≤ ‖P̃‖₁). Throws NumericalError when r ≥ 1 (P̃ too inaccurate to bound anything).
TMaxDetails TMaxFromApproximation(const Eigen::SparseMatrix<double>& H,
                                  const Eigen::SparseMatrix<double>& P_tilde, double mu_max,
                                  double lanczos_tolerance = 1e-12);

// The dense P of the structured path (SparseGraphLyapunov), for tests and small graphs.
Eigen::MatrixXd GraphLyapunovMatrix(const System& system);

}  // namespace petune::theory
