// The graph's linear algebra at scale: sparse H, SCC blocks, the Lyapunov
// matrix P of eq:10-1 on the block-triangular H, Lanczos norms (Spectra).
#include "petune/theory/graph_algebra.hpp"

#include <Spectra/SymEigsSolver.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <queue>
#include <string>
#include <vector>

#include "internal.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/internal/eigen_solvers.hpp"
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

double DenseAbscissaMinusH(const System& system) { return SpectralAbscissa(-HMatrix(system)); }

TMaxDetails DenseTMax(const Eigen::MatrixXd& H, double mu_max) {
  const double abscissa = SpectralAbscissa(-H);
  if (!(abscissa < 0.0)) {
    throw NumericalError("-H is not Hurwitz (max Re eig(-H) = " + Fmt(abscissa) +
                         "): no positive definite P with P H + H^T P = 2I");
  }
  TMaxDetails d;
  const Eigen::Index n = H.rows();
  LyapunovSolution solution = SolveLyapunov(H, 2.0 * Eigen::MatrixXd::Identity(n, n));
  d.P = std::move(solution.X);  // P H + Hᵀ P = 2I
  d.path = AlgebraPath::kDense;
  d.lyapunov_residual = solution.residual;
  d.norm_H = d.norm_H_computed = SpectralNorm(H);
  d.norm_PH = d.norm_PH_computed = SpectralNorm(d.P * H);
  // eq:10-1 (from eq:17, eq:18, eq:21-2 with δ1 = μ T ‖H‖: δ1/(1−δ1) < 1/‖PH‖).
  d.T_max = d.TMaxAt(mu_max);
  return d;
}

constexpr double kUnitRoundoff = 0.5 * std::numeric_limits<double>::epsilon();

void CheckMuMax(double mu_max) {
  if (!(std::isfinite(mu_max) && mu_max > 0.0)) {
    throw InputError("design.mu1", "mu_max must be a positive number");
  }
}

// A ← T, the real Schur form A = U T Uᵀ (LAPACK dgees: multishift QR with
// aggressive early deflation, much faster than an unblocked QR on the large
// blocks of rings and small worlds); U and the eigenvalues' real parts on request.
void RealSchurForm(Eigen::MatrixXd& A, Eigen::MatrixXd* U, Eigen::VectorXd* real_parts) {
  const int n = static_cast<int>(A.rows());
  Eigen::VectorXd wr(n), wi(n);
  int sdim = 0, info = 0;
  const int ldvs = U ? n : 1;
  double vs_dummy = 0.0;
  double* vs = U ? U->data() : &vs_dummy;
  int lwork = -1;
  double query = 0.0;
  dgees_(U ? "V" : "N", "N", nullptr, &n, A.data(), &n, &sdim, wr.data(), wi.data(), vs, &ldvs,
         &query, &lwork, nullptr, &info, 1, 1);
  lwork = std::max(3 * n, static_cast<int>(query));
  std::vector<double> work(static_cast<std::size_t>(lwork));
  dgees_(U ? "V" : "N", "N", nullptr, &n, A.data(), &n, &sdim, wr.data(), wi.data(), vs, &ldvs,
         work.data(), &lwork, nullptr, &info, 1, 1);
  if (info != 0) {
    throw NumericalError("real Schur form of a strongly connected block of H failed (dgees " +
                         std::to_string(info) + ")");
  }
  if (real_parts) *real_parts = wr;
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
    if (size == 1) {
      abscissa = std::max(abscissa, -block(0, 0));
      continue;
    }
    Eigen::VectorXd real_parts;
    RealSchurForm(block, nullptr, &real_parts);
    abscissa = std::max(abscissa, -real_parts.minCoeff());
  }
  return abscissa;
}

NormBound SpectralNormBoundOfGram(Eigen::Index n,
                                  const std::function<void(const double*, double*)>& gram,
                                  double tolerance) {
  NormBound bound;
  if (n == 0) {
    bound.value = bound.upper = 0.0;
    return bound;
  }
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
    bound.value = std::sqrt(std::max(0.0, top));
    // Backward stable on a 2 × 2: the error is a few ulps of ‖G‖.
    bound.upper = std::sqrt(std::max(0.0, top) + 8.0 * kUnitRoundoff * G.norm());
    return bound;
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
  // The a-posteriori residual of the Ritz pair, recomputed here (not Spectra's estimate).
  Eigen::VectorXd x = eigs.eigenvectors().col(0);
  x /= x.norm();
  Eigen::VectorXd y(n);
  gram(x.data(), y.data());
  const double theta = x.dot(y);
  const double residual = (y - theta * x).norm();
  bound.value = std::sqrt(std::max(0.0, theta));
  bound.upper = std::sqrt(std::max(0.0, theta) + residual);
  return bound;
}

double SpectralNormOfGram(Eigen::Index n, const std::function<void(const double*, double*)>& gram,
                          double tolerance) {
  return SpectralNormBoundOfGram(n, gram, tolerance).value;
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

namespace {

// The block recurrence of SparseGraphLyapunov on H̄ = Πᵀ H Π, block upper
// triangular: a block K that receives from block I comes before it (K < I).
class BlockRecurrence {
 public:
  BlockRecurrence(const System& system, const Eigen::SparseMatrix<double>& H,
                  const GraphAlgebraOptions& options)
      : blocks_(StronglyConnectedBlocks(system)), options_(options) {
    const int n = system.N();
    const int nb = blocks_.blocks();
    size_.resize(static_cast<std::size_t>(nb));
    std::vector<int> block_of(static_cast<std::size_t>(n)), local(static_cast<std::size_t>(n));
    for (int b = 0; b < nb; ++b) {
      size_[b] = blocks_.block_start[b + 1] - blocks_.block_start[b];
      largest_ = std::max(largest_, size_[b]);
      for (int a = blocks_.block_start[b]; a < blocks_.block_start[b + 1]; ++a) {
        block_of[blocks_.order[a]] = b;
        local[blocks_.order[a]] = a - blocks_.block_start[b];
      }
    }
    if (largest_ > options.max_lyapunov_followers) {
      throw NumericalError(
          "not computed for N = " + std::to_string(n) + " followers: a strongly connected " +
          "component of " + std::to_string(largest_) + " followers makes P (P H + H^T P = 2I) " +
          "a dense " + std::to_string(largest_) + " x " + std::to_string(largest_) +
          " block that costs O(N^3) to solve; the limit is " +
          std::to_string(options.max_lyapunov_followers) + " followers per component");
    }
    // Diagonal blocks and the couplings H̄_KI (K receives from I), dense s_K × s_I.
    diagonal_.resize(static_cast<std::size_t>(nb));
    for (int b = 0; b < nb; ++b) diagonal_[b] = Eigen::MatrixXd::Zero(size_[b], size_[b]);
    struct Entry {
      int receiver, sender, r, c;
      double v;
    };
    std::vector<Entry> off;
    for (int k = 0; k < H.outerSize(); ++k) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(H, k); it; ++it) {
        const int br = block_of[it.row()], bc = block_of[it.col()];
        if (br == bc) {
          diagonal_[br](local[it.row()], local[it.col()]) = it.value();
        } else {
          off.push_back({br, bc, local[it.row()], local[it.col()], it.value()});
        }
      }
    }
    std::sort(off.begin(), off.end(), [](const Entry& x, const Entry& y) {
      return x.sender != y.sender ? x.sender < y.sender : x.receiver < y.receiver;
    });
    children_.resize(static_cast<std::size_t>(nb));
    parents_.resize(static_cast<std::size_t>(nb));
    for (std::size_t e = 0; e < off.size();) {
      const int I = off[e].sender, K = off[e].receiver;
      const int c = static_cast<int>(coupling_.size());
      coupling_.emplace_back(static_cast<std::size_t>(size_[K]) * size_[I], 0.0);
      for (; e < off.size() && off[e].sender == I && off[e].receiver == K; ++e) {
        coupling_[c][off[e].r + static_cast<std::size_t>(off[e].c) * size_[K]] += off[e].v;
      }
      children_[I].push_back({K, c});
      parents_[K].push_back({I, c});
    }
    // Real Schur forms of the blocks larger than 1 × 1 (dtrsyl needs them).
    schur_T_.resize(static_cast<std::size_t>(nb));
    schur_U_.resize(static_cast<std::size_t>(nb));
    for (int b = 0; b < nb; ++b) {
      if (size_[b] == 1) continue;
      schur_T_[b] = diagonal_[b];
      schur_U_[b].resize(size_[b], size_[b]);
      RealSchurForm(schur_T_[b], &schur_U_[b], nullptr);
    }
  }

  SparseLyapunov Solve() {
    const int nb = blocks_.blocks();
    // A path of L followers (through the blocks) makes all L(L + 1)/2 of
    // their pairs nonzero (the path's end hears them all): refuse at once
    // what must exceed the limit (a chain) instead of after minutes.
    std::vector<std::int64_t> longest(static_cast<std::size_t>(nb), 0);
    std::int64_t path = 0;
    for (int I = nb - 1; I >= 0; --I) {  // senders come later: their paths are known
      std::int64_t before = 0;
      for (const Link& parent : parents_[I]) before = std::max(before, longest[parent.block]);
      longest[I] = before + size_[I];
      path = std::max(path, longest[I]);
    }
    if (path * (path + 1) / 2 > options_.max_lyapunov_nonzeros) TooManyNonzeros();
    rows_.resize(static_cast<std::size_t>(nb));
    lower_.resize(static_cast<std::size_t>(nb));
    slot_.assign(static_cast<std::size_t>(nb), -1);
    std::int64_t nonzeros = 0;
    for (int I = 0; I < nb; ++I) {
      SolveRow(I);
      const Row& row = rows_[I];
      for (std::size_t e = 0; e < row.cols.size(); ++e) {
        const int J = row.cols[e];
        nonzeros += J == I ? static_cast<std::int64_t>(size_[I]) * (size_[I] + 1) / 2
                           : static_cast<std::int64_t>(size_[I]) * size_[J];
        if (J != I) lower_[J].push_back({I, static_cast<int>(e)});
      }
      if (nonzeros > options_.max_lyapunov_nonzeros) TooManyNonzeros();
    }
    SparseLyapunov result;
    result.nonzeros = nonzeros;
    result.largest_block = largest_;
    result.P = Assemble(nonzeros);
    return result;
  }

 private:
  struct Link {
    int block, index;  // a block and a coupling (children_/parents_) or a row entry (lower_)
  };
  struct Row {
    std::vector<int> cols;          // J ≥ I, ascending
    std::vector<std::size_t> offs;  // into vals: the s_I × s_J block, column-major
    std::vector<double> vals;
  };

  [[noreturn]] void TooManyNonzeros() const {
    throw NumericalError("not computed: P (P H + H^T P = 2I) has more than " +
                         std::to_string(options_.max_lyapunov_nonzeros) +
                         " nonzeros on and above the diagonal (P_ij is nonzero where "
                         "followers i and j have a common follower downstream)");
  }

  using Map = Eigen::Map<Eigen::MatrixXd>;
  using ConstMap = Eigen::Map<const Eigen::MatrixXd>;

  // The accumulator of row I's block J (created on first use, queued once).
  std::size_t Slot(int I, int J) {
    if (slot_[J] < 0) {
      slot_[J] = static_cast<std::ptrdiff_t>(scratch_.size());
      scratch_.resize(scratch_.size() + static_cast<std::size_t>(size_[I]) * size_[J], 0.0);
      touched_.push_back(J);
      queue_.push(J);
    }
    return static_cast<std::size_t>(slot_[J]);
  }

  void SolveRow(int I) {
    const int sI = size_[I];
    // Σ_{K→I} H_KIᵀ P_KJ: rows K < I are done, and J ≥ I > K is in row K's upper part.
    for (const Link& child : children_[I]) {
      const int K = child.block, sK = size_[K];
      const ConstMap HKI(coupling_[child.index].data(), sK, sI);
      const Row& rk = rows_[K];
      for (auto e = static_cast<std::size_t>(std::lower_bound(rk.cols.begin(), rk.cols.end(), I) -
                                             rk.cols.begin());
           e < rk.cols.size(); ++e) {
        const int J = rk.cols[e], sJ = size_[J];
        const std::size_t o = Slot(I, J);
        if (sI == 1 && sK == 1 && sJ == 1) {
          scratch_[o] -= HKI(0, 0) * rk.vals[rk.offs[e]];
        } else {
          Map(scratch_.data() + o, sI, sJ).noalias() -=
              HKI.transpose() * ConstMap(rk.vals.data() + rk.offs[e], sK, sJ);
        }
      }
    }
    // Σ_{K→J} P_IK H_KJ for K < I: P_IK = P_KIᵀ from row K (lower_[I]).
    for (const Link& lo : lower_[I]) {
      const int K = lo.block, sK = size_[K];
      const Row& rk = rows_[K];
      const ConstMap PKI(rk.vals.data() + rk.offs[lo.index], sK, sI);
      for (const Link& parent : parents_[K]) {
        const int J = parent.block, sJ = size_[J];
        if (J < I) continue;
        const std::size_t o = Slot(I, J);
        const ConstMap HKJ(coupling_[parent.index].data(), sK, sJ);
        if (sI == 1 && sK == 1 && sJ == 1) {
          scratch_[o] -= PKI(0, 0) * HKJ(0, 0);
        } else {
          Map(scratch_.data() + o, sI, sJ).noalias() -= PKI.transpose() * HKJ;
        }
      }
    }
    {
      const std::size_t o = Slot(I, I);
      for (int a = 0; a < sI; ++a) scratch_[o + a + static_cast<std::size_t>(a) * sI] += 2.0;
    }
    // Columns in ascending order: P_IJ, then its share Σ_{K→J'} P_IK H_KJ' (K = J ≥ I)
    // in the blocks J' that J receives from (J' > J).
    Row& row = rows_[I];
    while (!queue_.empty()) {
      const int J = queue_.top();
      queue_.pop();
      const int sJ = size_[J];
      const std::size_t off = row.vals.size();
      row.cols.push_back(J);
      row.offs.push_back(off);
      row.vals.resize(off + static_cast<std::size_t>(sI) * sJ);
      SolveSylvester(I, J, scratch_.data() + slot_[J], row.vals.data() + off);
      for (const Link& parent : parents_[J]) {
        const int J2 = parent.block, sJ2 = size_[J2];
        const std::size_t o = Slot(I, J2);
        const ConstMap PIJ(row.vals.data() + off, sI, sJ);
        const ConstMap HJJ2(coupling_[parent.index].data(), sJ, sJ2);
        if (sI == 1 && sJ == 1 && sJ2 == 1) {
          scratch_[o] -= PIJ(0, 0) * HJJ2(0, 0);
        } else {
          Map(scratch_.data() + o, sI, sJ2).noalias() -= PIJ * HJJ2;
        }
      }
    }
    for (const int J : touched_) slot_[J] = -1;
    touched_.clear();
    scratch_.clear();
  }

  // H_IIᵀ X + X H_JJ = C (eq:10-1's equation, block (I, J)).
  void SolveSylvester(int I, int J, const double* C, double* X) const {
    const int sI = size_[I], sJ = size_[J];
    if (sI == 1 && sJ == 1) {
      X[0] = C[0] / (diagonal_[I](0, 0) + diagonal_[J](0, 0));
      return;
    }
    // With H_BB = U_B T_B U_Bᵀ: T_Iᵀ Y + Y T_J = U_Iᵀ C U_J, X = U_I Y U_Jᵀ.
    auto T = [this](int b) -> const Eigen::MatrixXd& {
      return size_[b] == 1 ? diagonal_[b] : schur_T_[b];
    };
    Eigen::MatrixXd Y = ConstMap(C, sI, sJ);
    if (sI > 1) Y = (schur_U_[I].transpose() * Y).eval();
    if (sJ > 1) Y = (Y * schur_U_[J]).eval();
    const int isgn = 1;
    double scale = 1.0;
    int info = 0;
    dtrsyl_("T", "N", &isgn, &sI, &sJ, T(I).data(), &sI, T(J).data(), &sJ, Y.data(), &sI, &scale,
            &info, 1, 1);
    if (info < 0) throw NumericalError("dtrsyl: illegal argument " + std::to_string(-info));
    if (info == 1) {
      throw NumericalError(
          "singular Lyapunov equation: H and -H^T have common or very close eigenvalues");
    }
    if (!(scale > 0.0)) throw NumericalError("dtrsyl: zero scale factor (solution overflow)");
    Y /= scale;
    if (sI > 1) Y = (schur_U_[I] * Y).eval();
    if (sJ > 1) Y = (Y * schur_U_[J].transpose()).eval();
    if (I == J) Y = (0.5 * (Y + Y.transpose())).eval();
    Map(X, sI, sJ) = Y;
  }

  // P̃ in the followers' numbering, both triangles: exactly symmetric.
  Eigen::SparseMatrix<double> Assemble(std::int64_t nonzeros) {
    const int n = static_cast<int>(blocks_.order.size());
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(static_cast<std::size_t>(2 * nonzeros));
    for (std::size_t I = 0; I < rows_.size(); ++I) {
      Row& row = rows_[I];
      const int sI = size_[I], oI = blocks_.block_start[I];
      for (std::size_t e = 0; e < row.cols.size(); ++e) {
        const int J = row.cols[e], sJ = size_[J], oJ = blocks_.block_start[J];
        for (int b = 0; b < sJ; ++b) {
          for (int a = 0; a < sI; ++a) {
            if (static_cast<int>(I) == J && a > b) continue;
            const double v = row.vals[row.offs[e] + a + static_cast<std::size_t>(b) * sI];
            const int i = blocks_.order[oI + a], j = blocks_.order[oJ + b];
            entries.emplace_back(i, j, v);
            if (i != j) entries.emplace_back(j, i, v);
          }
        }
      }
      row = Row{};  // free as we go
    }
    Eigen::SparseMatrix<double> P(n, n);
    P.setFromTriplets(entries.begin(), entries.end());
    return P;
  }

  GraphBlocks blocks_;
  GraphAlgebraOptions options_;
  std::vector<int> size_;
  int largest_ = 0;
  std::vector<Eigen::MatrixXd> diagonal_, schur_T_, schur_U_;
  std::vector<std::vector<double>> coupling_;
  std::vector<std::vector<Link>> children_, parents_, lower_;
  std::vector<Row> rows_;
  std::vector<std::ptrdiff_t> slot_;
  std::vector<double> scratch_;
  std::vector<int> touched_;
  std::priority_queue<int, std::vector<int>, std::greater<int>> queue_;
};

// max_j Σ_i |M_ij| (the 1-norm), rounded up for the additions.
double OneNormUpper(const Eigen::SparseMatrix<double>& M) {
  double best = 0.0;
  Eigen::Index most = 0;
  for (int k = 0; k < M.outerSize(); ++k) {
    double sum = 0.0;
    Eigen::Index count = 0;
    for (Eigen::SparseMatrix<double>::InnerIterator it(M, k); it; ++it, ++count) {
      sum += std::fabs(it.value());
    }
    best = std::max(best, sum);
    most = std::max(most, count);
  }
  return best * (1.0 + 2.0 * static_cast<double>(most + 1) * kUnitRoundoff);
}

}  // namespace

const char* ToString(AlgebraPath path) {
  switch (path) {
    case AlgebraPath::kAuto:
      return "auto";
    case AlgebraPath::kDense:
      return "dense";
    case AlgebraPath::kStructured:
      return "structured";
  }
  return "?";
}

SparseLyapunov SparseGraphLyapunov(const System& system, const GraphAlgebraOptions& options) {
  if (system.N() == 0) return {};
  const Eigen::SparseMatrix<double> H = HSparse(system);
  return BlockRecurrence(system, H, options).Solve();
}

Eigen::MatrixXd GraphLyapunovMatrix(const System& system) {
  return Eigen::MatrixXd(SparseGraphLyapunov(system).P);
}

TMaxDetails TMaxFromApproximation(const Eigen::SparseMatrix<double>& H,
                                  const Eigen::SparseMatrix<double>& P_tilde, double mu_max,
                                  double lanczos_tolerance) {
  CheckMuMax(mu_max);
  const Eigen::Index n = H.rows();
  if (H.cols() != n || P_tilde.rows() != n || P_tilde.cols() != n) {
    throw InputError("", "TMaxFromApproximation: H and P must be square and of the same size");
  }
  TMaxDetails d;
  d.path = AlgebraPath::kStructured;
  d.lanczos_tolerance = lanczos_tolerance;
  // M = P̃H, R = M + Mᵀ − 2I (P̃ symmetric): the residual of eq:10-1's equation.
  Eigen::SparseMatrix<double> M = P_tilde * H;
  {
    const Eigen::SparseMatrix<double> Mt = M.transpose();
    Eigen::SparseMatrix<double> R = M + Mt;
    double computed = 0.0;
    for (int k = 0; k < R.outerSize(); ++k) {
      double sum = 0.0;
      bool diagonal = false;
      for (Eigen::SparseMatrix<double>::InnerIterator it(R, k); it; ++it) {
        if (it.row() == k) {
          diagonal = true;
          sum += std::fabs(it.value() - 2.0);
        } else {
          sum += std::fabs(it.value());
        }
      }
      if (!diagonal) sum += 2.0;
      computed = std::max(computed, sum);
    }
    // Each computed entry of R is within γ_m (|P̃||H| + |H|ᵀ|P̃| + 2I) of the
    // exact one (m terms per entry of P̃H, two more additions); ‖R‖₂ ≤ ‖R‖₁
    // (R symmetric). The 1-norms of |P̃||H| and |H|ᵀ|P̃| are exact from the
    // column sums c of |P̃| and the row sums h of |H|: max_j Σ_k c_k |H_kj|
    // and max_j Σ_k h_k |P̃_kj|.
    Eigen::Index m = 0;
    for (int k = 0; k < H.outerSize(); ++k) {
      m = std::max<Eigen::Index>(m, H.outerIndexPtr()[k + 1] - H.outerIndexPtr()[k]);
    }
    const double terms = static_cast<double>(m + 2);
    const double gamma = terms * kUnitRoundoff / (1.0 - terms * kUnitRoundoff);
    Eigen::VectorXd c = Eigen::VectorXd::Zero(n), h = Eigen::VectorXd::Zero(n);
    for (int k = 0; k < P_tilde.outerSize(); ++k) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(P_tilde, k); it; ++it) {
        c(k) += std::fabs(it.value());
      }
    }
    for (int k = 0; k < H.outerSize(); ++k) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(H, k); it; ++it) {
        h(it.row()) += std::fabs(it.value());
      }
    }
    double PH_abs = 0.0, HP_abs = 0.0;
    for (int j = 0; j < n; ++j) {
      double a = 0.0, b = 0.0;
      for (Eigen::SparseMatrix<double>::InnerIterator it(H, j); it; ++it) {
        a += c(it.row()) * std::fabs(it.value());
      }
      for (Eigen::SparseMatrix<double>::InnerIterator it(P_tilde, j); it; ++it) {
        b += h(it.row()) * std::fabs(it.value());
      }
      PH_abs = std::max(PH_abs, a);
      HP_abs = std::max(HP_abs, b);
    }
    const double rounding = gamma * (PH_abs + HP_abs + 2.0);
    d.lyapunov_residual =
        (computed + rounding) * (1.0 + 2.0 * static_cast<double>(n + 1) * kUnitRoundoff);
  }
  if (!(d.lyapunov_residual < 1.0)) {
    throw NumericalError("Lyapunov equation: the residual of P (" + Fmt(d.lyapunov_residual) +
                         ") is too large to bound the error of ||P H||");
  }
  const NormBound h = [&] {
    Eigen::VectorXd t(n);
    const std::function<void(const double*, double*)> gram = [&](const double* x, double* y) {
      t.noalias() = H * Eigen::Map<const Eigen::VectorXd>(x, n);
      Eigen::Map<Eigen::VectorXd>(y, n).noalias() = H.transpose() * t;
    };
    return SpectralNormBoundOfGram(n, gram, lanczos_tolerance);
  }();
  const NormBound ph = [&] {
    const Eigen::SparseMatrix<double> Mt = M.transpose();
    Eigen::VectorXd t(n);
    const std::function<void(const double*, double*)> gram = [&](const double* x, double* y) {
      t.noalias() = M * Eigen::Map<const Eigen::VectorXd>(x, n);
      Eigen::Map<Eigen::VectorXd>(y, n).noalias() = Mt * t;
    };
    return SpectralNormBoundOfGram(n, gram, lanczos_tolerance);
  }();
  // ‖P̃‖: the smaller of ‖P̃‖₁ (P̃ symmetric) and Lanczos' upper value.
  const double norm_P_tilde = std::min(OneNormUpper(P_tilde), [&] {
    Eigen::VectorXd t(n);
    const std::function<void(const double*, double*)> gram = [&](const double* x, double* y) {
      t.noalias() = P_tilde * Eigen::Map<const Eigen::VectorXd>(x, n);
      Eigen::Map<Eigen::VectorXd>(y, n).noalias() = P_tilde * t;
    };
    return SpectralNormBoundOfGram(n, gram, lanczos_tolerance).upper;
  }());
  // P − P̃ = E with E H + Hᵀ E = −R, E = −∫₀^∞ e^{−Hᵀt} R e^{−Ht} dt, so
  // −(r/2)P ≼ E ≼ (r/2)P: ‖P‖ ≤ ‖P̃‖/(1 − r/2) and ‖E H‖ ≤ (r/2)‖P‖‖H‖.
  // With E = P^{1/2} F P^{1/2}, ‖F‖ ≤ r/2, and ‖P^{1/2}H‖² = ‖HᵀPH‖ ≤ ‖H‖‖PH‖:
  // x = ‖PH‖ ≤ a + b√x with a ≥ ‖P̃H‖, b = (r/2)√(‖P‖‖H‖), so
  // √x ≤ (b + √(b² + 4a))/2 (tighter than (r/2)‖P‖‖H‖ when ‖P‖‖H‖ ≫ ‖PH‖).
  const double half_r = 0.5 * d.lyapunov_residual;
  const double norm_P = norm_P_tilde / (1.0 - half_r);
  d.norm_H_computed = h.value;
  d.norm_PH_computed = ph.value;
  d.norm_H = h.upper;
  const double b = half_r * std::sqrt(norm_P * h.upper);
  const double root = 0.5 * (b + std::sqrt(b * b + 4.0 * ph.upper));
  d.norm_PH = std::min(ph.upper + half_r * norm_P * h.upper, root * root);
  d.norm_PH *= 1.0 + 4.0 * kUnitRoundoff;  // the two additions and products above
  d.norm_H *= 1.0 + 4.0 * kUnitRoundoff;
  // eq:10-1 (from eq:17, eq:18, eq:21-2 with δ1 = μ T ‖H‖: δ1/(1−δ1) < 1/‖PH‖).
  d.T_max = d.TMaxAt(mu_max);
  return d;
}

double TMaxDetails::RelativeMargin() const {
  if (path != AlgebraPath::kStructured) return 0.0;
  return 1.0 - (norm_PH_computed + 1.0) * norm_H_computed / ((norm_PH + 1.0) * norm_H);
}

std::string TMaxDetails::Method() const {
  if (path == AlgebraPath::kDense) {
    return "dense path: P by SLICOT SB03MD (residual " + Fmt(lyapunov_residual) +
           "), ||H||, ||P H|| by SVD";
  }
  return "structured path: sparse P (" + std::to_string(P_nonzeros) +
         " nonzeros, largest strongly connected block " + std::to_string(largest_block) +
         "), residual ||P H + H^T P - 2I|| <= " + Fmt(lyapunov_residual) +
         "; ||H||, ||P H|| by Lanczos (tolerance " + Fmt(lanczos_tolerance) +
         ") + residual bounds: T_max is " + Fmt(100.0 * RelativeMargin()) +
         " % below the point value";
}

double TMaxDetails::TMaxAt(double mu_max) const {
  CheckMuMax(mu_max);
  return 1.0 / (mu_max * (norm_PH + 1.0) * norm_H);
}

TMaxDetails ComputeTMax(const System& system, double mu_max, const GraphAlgebraOptions& options) {
  CheckMuMax(mu_max);
  const int n = system.N();
  if (options.Dense(n)) return DenseTMax(HMatrix(system), mu_max);
  const double abscissa = AbscissaMinusH(system, options);
  if (std::isnan(abscissa)) {
    // A block too large for its eigenvalues is too large for P: say so.
    (void)BlockRecurrence(system, HSparse(system), options);
  }
  if (!(abscissa < 0.0)) {
    throw NumericalError("-H is not Hurwitz (max Re eig(-H) = " + Fmt(abscissa) +
                         "): no positive definite P with P H + H^T P = 2I");
  }
  const Eigen::SparseMatrix<double> H = HSparse(system);
  SparseLyapunov lyapunov = BlockRecurrence(system, H, options).Solve();
  TMaxDetails d = TMaxFromApproximation(H, lyapunov.P, mu_max, options.lanczos_tolerance);
  d.P_sparse = std::move(lyapunov.P);
  d.P_nonzeros = lyapunov.nonzeros;
  d.largest_block = lyapunov.largest_block;
  return d;
}

double TMax(const Eigen::MatrixXd& H, double mu_max) {
  CheckMuMax(mu_max);
  return DenseTMax(H, mu_max).T_max;
}

}  // namespace petune::theory
