// The graph's linear algebra at scale (docs/design.md §2.1): H = L + diag(a0)
// as a sparse matrix, max Re λ(−H) per strongly connected component, the
// Lyapunov matrix P of eq:10-1 on the block-triangular form of H, and
// spectral norms by Lanczos (Spectra) on MᵀM applied matrix-free.
//
// Small graphs keep the dense path (SVDs, eigenvalues and SB03MD on the
// dense H): GraphAlgebraOptions picks the path by the number of followers,
// or forces one (the tests compare the two).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <functional>
#include <limits>
#include <vector>

#include "petune/core/model.hpp"

namespace petune::theory {

enum class AlgebraPath {
  kAuto,        // dense for N ≤ dense_max_followers, structured above
  kDense,       // dense H, JacobiSVD norms, EigenSolver abscissa, SB03MD
  kStructured,  // sparse H, SCC blocks, SB03MY on the block-triangular H, Lanczos norms
};

struct GraphAlgebraOptions {
  AlgebraPath path = AlgebraPath::kAuto;
  // kAuto uses the dense path up to this many followers. Measured
  // (bench/bench_network.cpp, BM_TMaxDense / BM_TMaxStructured): the
  // structured path is faster from N = 8 on (37 vs 12 µs at 8, 5.3 ms vs
  // 0.28 ms at 64); below 16 both take < 0.2 ms, and the dense path keeps
  // the paper's and the bundled examples' numbers bit for bit.
  int dense_max_followers = 16;
  // P (eq:10-1) is a dense N × N matrix whose solve costs O(N³): above this
  // many followers T_max is not computed and its check says so (the other
  // bounds are per follower and still computed).
  int max_lyapunov_followers = 4096;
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

// eq:10-1 with its ingredients.
struct TMaxDetails {
  double T_max = std::numeric_limits<double>::quiet_NaN();
  double norm_H = std::numeric_limits<double>::quiet_NaN();
  double norm_PH = std::numeric_limits<double>::quiet_NaN();
  Eigen::MatrixXd P;  // P H + Hᵀ P = 2I

  // eq:10-1 at any μ_max from the same ‖H‖ and ‖P H‖, which do not depend
  // on μ: a tuning run solves the graph's Lyapunov equation once, not once
  // per evaluation. Throws InputError for a bad μ_max.
  double TMaxAt(double mu_max) const;
};
// T_max = 1 / (μ_max (‖P H‖ + 1) ‖H‖) (eq:10-1). Throws InputError for a bad
// μ_max, NumericalError when −H is not Hurwitz, the Lyapunov solve fails, or
// N exceeds options.max_lyapunov_followers (the message says why).
TMaxDetails ComputeTMax(const System& system, double mu_max,
                        const GraphAlgebraOptions& options = {});

// P with P H + Hᵀ P = 2I (eq:10-1) on the structured path: H permuted to
// block upper triangular form (StronglyConnectedBlocks), each diagonal block
// brought to real Schur form, then SLICOT SB03MY (Bartels–Stewart without a
// global Schur decomposition) and the residual check of SolveLyapunov.
Eigen::MatrixXd GraphLyapunovMatrix(const System& system);

}  // namespace petune::theory
