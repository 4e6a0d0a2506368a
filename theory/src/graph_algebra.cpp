// The graph's linear algebra at scale: sparse H, SCC blocks, the Lyapunov
// matrix P of eq:10-1 on the block-triangular H, Lanczos norms (Spectra).
#include "petune/theory/graph_algebra.hpp"

#include <Spectra/SymEigsSolver.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "internal.hpp"
#include "petune/core/internal/eigen_solvers.hpp"
#include "petune/core/errors.hpp"
#include "petune/theory/internal/lyapunov.hpp"
#include "slicot.hpp"

namespace petune::theory {

using internal::Fmt;

namespace {

// In-neighbours (senders j of receiver i), 0-based.
std::vector<std::vector<int>> Senders(const System& system) {
  const int n = system.N();
  std::vector<std::vector<int>> senders(static_cast<std::size_t>(n));
  for (const auto& [j, i] : system.graph.edges) {
    if (i >= 1 && i <= n && j >= 1 && j <= n) senders[i - 1].push_back(j - 1);
  }
  return senders;
}

// Spectra's operator concept for y = G x.
struct GramOperator {
  using Scalar = double;
  Eigen::Index n;
  const std::function<void(const double*, double*)>* apply;
  Eigen::Index rows() const { return n; }
  Eigen::Index cols() const { return n; }
  void perform_op(const double* x, double* y) const { (*apply)(x, y); }
};

// The diagonal blocks of the permuted H and their real Schur forms.
struct BlockSchur {
  GraphBlocks blocks;
  Eigen::MatrixXd T;               // Uᵀ Πᵀ H Π U, upper quasi-triangular
  std::vector<Eigen::MatrixXd> U;  // orthogonal factor per block (empty: 1 × 1)
};

BlockSchur BlockSchurForm(const System& system, const Eigen::SparseMatrix<double>& H) {
  BlockSchur s;
  s.blocks = StronglyConnectedBlocks(system);
  const int n = system.N();
  std::vector<int> position(static_cast<std::size_t>(n));
  for (int a = 0; a < n; ++a) position[s.blocks.order[a]] = a;
  s.T = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < H.outerSize(); ++k) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(H, k); it; ++it) {
      s.T(position[it.row()], position[it.col()]) = it.value();
    }
  }
  s.U.resize(static_cast<std::size_t>(s.blocks.blocks()));
  for (int b = 0; b < s.blocks.blocks(); ++b) {
    const int start = s.blocks.block_start[b];
    const int size = s.blocks.block_start[b + 1] - start;
    if (size == 1) continue;
    const Eigen::RealSchur<Eigen::MatrixXd> schur(s.T.block(start, start, size, size));
    if (schur.info() != Eigen::Success) {
      throw NumericalError("real Schur form of a strongly connected block of H failed");
    }
    const Eigen::MatrixXd& U = schur.matrixU();
    // T ← diag(U)ᵀ T diag(U): the block's rows and columns.
    s.T.middleRows(start, size) = (U.transpose() * s.T.middleRows(start, size)).eval();
    s.T.middleCols(start, size) = (s.T.middleCols(start, size) * U).eval();
    s.T.block(start, start, size, size) = schur.matrixT();  // exact zeros below the blocks
    s.U[b] = U;
  }
  return s;
}

double DenseAbscissaMinusH(const System& system) { return SpectralAbscissa(-HMatrix(system)); }

TMaxDetails DenseTMax(const Eigen::MatrixXd& H, double mu_max) {
  const double abscissa = SpectralAbscissa(-H);
  if (!(abscissa < 0.0)) {
    throw NumericalError("-H is not Hurwitz (max Re eig(-H) = " + Fmt(abscissa) +
                         "): no positive definite P with P H + H^T P = 2I");
  }
  TMaxDetails d;
  d.P = LyapunovMatrix(H, 2.0);  // P H + Hᵀ P = 2I
  d.norm_H = SpectralNorm(H);
  d.norm_PH = SpectralNorm(d.P * H);
  // eq:10-1 (from eq:17, eq:18, eq:21-2 with δ1 = μ T ‖H‖: δ1/(1−δ1) < 1/‖PH‖).
  d.T_max = d.TMaxAt(mu_max);
  return d;
}

void CheckMuMax(double mu_max) {
  if (!(std::isfinite(mu_max) && mu_max > 0.0)) {
    throw InputError("design.mu1", "mu_max must be a positive number");
  }
}

}  // namespace

Eigen::SparseMatrix<double> HSparse(const System& system) {
  const int n = system.N();
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(system.graph.edges.size() * 2 + static_cast<std::size_t>(n));
  Eigen::VectorXd diagonal = LeaderAdjacency(system);
  for (const auto& [j, i] : system.graph.edges) {
    if (i >= 1 && i <= n && j >= 1 && j <= n) {
      entries.emplace_back(i - 1, j - 1, -1.0);  // −a_ij
      diagonal(i - 1) += 1.0;                    // Σ_j a_ij
    }
  }
  for (int i = 0; i < n; ++i) entries.emplace_back(i, i, diagonal(i));
  Eigen::SparseMatrix<double> H(n, n);
  H.setFromTriplets(entries.begin(), entries.end());
  return H;
}

GraphBlocks StronglyConnectedBlocks(const System& system) {
  // Tarjan's algorithm, iterative, on u → j for each sender j of u (H(u, j) ≠ 0).
  // A component is emitted after every component it reaches, so in emission
  // order H is block lower triangular; the reversed order makes it upper.
  const int n = system.N();
  const std::vector<std::vector<int>> senders = Senders(system);
  std::vector<int> index(static_cast<std::size_t>(n), -1), low(static_cast<std::size_t>(n), 0);
  std::vector<bool> on_stack(static_cast<std::size_t>(n), false);
  std::vector<int> stack;
  std::vector<std::pair<int, std::size_t>> call;  // (node, next sender to visit)
  std::vector<std::vector<int>> components;
  int counter = 0;
  for (int root = 0; root < n; ++root) {
    if (index[root] >= 0) continue;
    call.emplace_back(root, 0);
    index[root] = low[root] = counter++;
    stack.push_back(root);
    on_stack[root] = true;
    while (!call.empty()) {
      auto& [u, next] = call.back();
      if (next < senders[u].size()) {
        const int w = senders[u][next++];
        if (index[w] < 0) {
          index[w] = low[w] = counter++;
          stack.push_back(w);
          on_stack[w] = true;
          call.emplace_back(w, 0);
        } else if (on_stack[w]) {
          low[u] = std::min(low[u], index[w]);
        }
        continue;
      }
      const int done = u;
      call.pop_back();
      if (!call.empty()) low[call.back().first] = std::min(low[call.back().first], low[done]);
      if (low[done] == index[done]) {
        std::vector<int> component;
        int w = -1;
        do {
          w = stack.back();
          stack.pop_back();
          on_stack[w] = false;
          component.push_back(w);
        } while (w != done);
        std::sort(component.begin(), component.end());
        components.push_back(std::move(component));
      }
    }
  }
  GraphBlocks blocks;
  blocks.order.reserve(static_cast<std::size_t>(n));
  for (auto it = components.rbegin(); it != components.rend(); ++it) {
    blocks.block_start.push_back(static_cast<int>(blocks.order.size()));
    blocks.order.insert(blocks.order.end(), it->begin(), it->end());
  }
  blocks.block_start.push_back(n);
  return blocks;
}

double AbscissaMinusH(const System& system, const GraphAlgebraOptions& options) {
  const int n = system.N();
  if (n == 0) return -std::numeric_limits<double>::infinity();
  if (options.Dense(n)) return DenseAbscissaMinusH(system);
  // λ(H) = ∪ λ(H_bb) over the diagonal blocks of the block-triangular form.
  const GraphBlocks blocks = StronglyConnectedBlocks(system);
  const Eigen::SparseMatrix<double> H = HSparse(system);
  double abscissa = -std::numeric_limits<double>::infinity();
  for (int b = 0; b < blocks.blocks(); ++b) {
    const int start = blocks.block_start[b];
    const int size = blocks.block_start[b + 1] - start;
    // A dense eigenvalue solve of a huge block costs O(size³): not attempted.
    if (size > options.max_lyapunov_followers) return std::numeric_limits<double>::quiet_NaN();
    Eigen::MatrixXd block(size, size);
    for (int r = 0; r < size; ++r) {
      for (int c = 0; c < size; ++c) {
        block(r, c) = H.coeff(blocks.order[start + r], blocks.order[start + c]);
      }
    }
    abscissa = std::max(abscissa, SpectralAbscissa(-block));
  }
  return abscissa;
}

double SpectralNormOfGram(Eigen::Index n, const std::function<void(const double*, double*)>& gram,
                          double tolerance) {
  if (n == 0) return 0.0;
  if (n <= 2) {  // Spectra needs nev < ncv ≤ n: form G column by column
    Eigen::MatrixXd G(n, n);
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      e.setZero();
      e(k) = 1.0;
      gram(e.data(), G.col(k).data());
    }
    const double top = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (G + G.transpose()))
                           .eigenvalues()
                           .maxCoeff();
    return std::sqrt(std::max(0.0, top));
  }
  GramOperator op{n, &gram};
  const Eigen::Index ncv = std::min<Eigen::Index>(n, 24);
  Spectra::SymEigsSolver<GramOperator> eigs(op, 1, ncv);
  eigs.init();
  eigs.compute(Spectra::SortRule::LargestAlge, 10000, tolerance);
  if (eigs.info() != Spectra::CompInfo::Successful) {
    throw NumericalError("Lanczos (Spectra) did not converge on lambda_max(M^T M) of order " +
                         std::to_string(n));
  }
  return std::sqrt(std::max(0.0, eigs.eigenvalues()(0)));
}

double SparseSpectralNorm(const Eigen::SparseMatrix<double>& M, double tolerance) {
  if (M.size() == 0) return 0.0;
  if (std::min(M.rows(), M.cols()) <= 2) return SpectralNorm(Eigen::MatrixXd(M));
  // ‖M‖² = λmax(MᵀM), applied as Mᵀ(M x) (or M(Mᵀ x) when M is wide).
  const bool wide = M.rows() < M.cols();
  Eigen::VectorXd t(wide ? M.cols() : M.rows());
  const Eigen::Index n = wide ? M.rows() : M.cols();
  const std::function<void(const double*, double*)> gram = [&](const double* x, double* y) {
    const Eigen::Map<const Eigen::VectorXd> in(x, n);
    Eigen::Map<Eigen::VectorXd> out(y, n);
    if (wide) {
      t.noalias() = M.transpose() * in;
      out.noalias() = M * t;
    } else {
      t.noalias() = M * in;
      out.noalias() = M.transpose() * t;
    }
  };
  return SpectralNormOfGram(n, gram, tolerance);
}

Eigen::MatrixXd GraphLyapunovMatrix(const System& system) {
  const int n = system.N();
  if (n == 0) return Eigen::MatrixXd(0, 0);
  const Eigen::SparseMatrix<double> H = HSparse(system);
  const BlockSchur s = BlockSchurForm(system, H);
  // Tᵀ X + X T = 2I with T = Qᵀ H Q, Q = Π diag(U): X = Qᵀ P Q.
  Eigen::MatrixXd X = 2.0 * Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd T = s.T;  // SB03MY reads T only, but takes a non-const pointer
  double scale = 1.0;
  int info = 0;
  sb03my_("N", &n, T.data(), &n, X.data(), &n, &scale, &info, 1);
  if (info < 0) throw NumericalError("SB03MY: illegal argument " + std::to_string(-info));
  if (info == 1) {
    throw NumericalError(
        "singular Lyapunov equation: H and -H^T have common or very close eigenvalues");
  }
  if (!(scale > 0.0)) throw NumericalError("SB03MY: zero scale factor (solution overflow)");
  X /= scale;
  // Back to the followers' numbering: P_Π = diag(U) X diag(U)ᵀ, P = Π P_Π Πᵀ.
  for (int b = 0; b < s.blocks.blocks(); ++b) {
    if (s.U[b].size() == 0) continue;
    const int start = s.blocks.block_start[b];
    const int size = s.blocks.block_start[b + 1] - start;
    X.middleRows(start, size) = (s.U[b] * X.middleRows(start, size)).eval();
    X.middleCols(start, size) = (X.middleCols(start, size) * s.U[b].transpose()).eval();
  }
  Eigen::MatrixXd P(n, n);
  for (int c = 0; c < n; ++c) {
    for (int r = 0; r < n; ++r) P(s.blocks.order[r], s.blocks.order[c]) = X(r, c);
  }
  P = 0.5 * (P + P.transpose()).eval();
  // The residual check of SolveLyapunov, with the sparse H.
  Eigen::MatrixXd residual = P * H;
  residual += residual.transpose().eval();
  residual.diagonal().array() -= 2.0;
  const double reference = 2.0 * H.norm() * P.norm() + 2.0 * std::sqrt(static_cast<double>(n));
  const double relative = residual.norm() / reference;
  if (!P.allFinite() || relative > kLyapunovResidualTolerance) {
    throw NumericalError("Lyapunov equation: residual check failed (relative residual " +
                         Fmt(relative) + ")");
  }
  return P;
}

double TMaxDetails::TMaxAt(double mu_max) const {
  CheckMuMax(mu_max);
  return 1.0 / (mu_max * (norm_PH + 1.0) * norm_H);
}

TMaxDetails ComputeTMax(const System& system, double mu_max, const GraphAlgebraOptions& options) {
  CheckMuMax(mu_max);
  const int n = system.N();
  if (options.Dense(n)) return DenseTMax(HMatrix(system), mu_max);
  if (n > options.max_lyapunov_followers) {
    const double mib = 8.0 * n * static_cast<double>(n) / (1024.0 * 1024.0);
    throw NumericalError("not computed for N = " + std::to_string(n) +
                         " followers: P (P H + H^T P = 2I) is a dense N x N matrix (" + Fmt(mib) +
                         " MiB) that costs O(N^3) to solve; the limit is N = " +
                         std::to_string(options.max_lyapunov_followers));
  }
  const double abscissa = AbscissaMinusH(system, options);
  if (!(abscissa < 0.0)) {
    throw NumericalError("-H is not Hurwitz (max Re eig(-H) = " + Fmt(abscissa) +
                         "): no positive definite P with P H + H^T P = 2I");
  }
  const Eigen::SparseMatrix<double> H = HSparse(system);
  TMaxDetails d;
  d.P = GraphLyapunovMatrix(system);
  d.norm_H = SparseSpectralNorm(H, options.lanczos_tolerance);
  // ‖P H‖² = λmax(Hᵀ P P H), applied as four products (P symmetric).
  Eigen::VectorXd t(n), u(n);
  const std::function<void(const double*, double*)> gram = [&](const double* x, double* y) {
    t.noalias() = H * Eigen::Map<const Eigen::VectorXd>(x, n);
    u.noalias() = d.P.selfadjointView<Eigen::Lower>() * t;
    t.noalias() = d.P.selfadjointView<Eigen::Lower>() * u;
    Eigen::Map<Eigen::VectorXd>(y, n).noalias() = H.transpose() * t;
  };
  d.norm_PH = SpectralNormOfGram(n, gram, options.lanczos_tolerance);
  // eq:10-1 (from eq:17, eq:18, eq:21-2 with δ1 = μ T ‖H‖: δ1/(1−δ1) < 1/‖PH‖).
  d.T_max = d.TMaxAt(mu_max);
  return d;
}

double TMax(const Eigen::MatrixXd& H, double mu_max) {
  CheckMuMax(mu_max);
  return DenseTMax(H, mu_max).T_max;
}

}  // namespace petune::theory
