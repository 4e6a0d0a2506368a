// petune::theory's graph algebra (graph_algebra.hpp): the structured path
// (sparse H, SCC blocks, SB03MY, Lanczos) against the dense path (JacobiSVD,
// EigenSolver, SB03MD), each forced by GraphAlgebraOptions, on the paper's
// example and on generated networks up to 64 followers.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/generate/network.hpp"
#include "petune/theory/graph_algebra.hpp"
#include "petune/theory/internal/lyapunov.hpp"
// Closed-loop eigenvalues: Eigen's decompositions compiled once, in petune::core.
#include "petune/core/internal/eigen_solvers.hpp"
#include "petune/theory/parameterisation.hpp"
#include "petune/theory/theory.hpp"

namespace petune::theory {
namespace {

constexpr double kRelative = 1e-9;
// The structured path's ‖PH‖ and T_max are bounds: above (below) the dense
// values by their a-posteriori error, ~‖P‖‖H‖ε relative (docs/theory.md §2.1).
constexpr double kBoundRelative = 1e-7;

GraphAlgebraOptions Forced(AlgebraPath path) {
  GraphAlgebraOptions o;
  o.path = path;
  return o;
}

void ExpectClose(double dense, double structured, const std::string& what,
                 double relative = kRelative) {
  if (std::isnan(dense)) {
    EXPECT_TRUE(std::isnan(structured)) << what;
    return;
  }
  EXPECT_LE(std::fabs(dense - structured), relative * std::max(1.0, std::fabs(dense)))
      << what << ": dense " << dense << ", structured " << structured;
}

struct Case {
  std::string name;
  Problem problem;
};

std::vector<Case> Cases() {
  std::vector<Case> cases{{"paper", PaperExampleProblem()}};
  auto add = [&cases](generate::Family family, int N, std::uint64_t seed, int cross) {
    generate::NetworkOptions o;
    o.family = family;
    o.followers = N;
    o.seed = seed;
    o.cross_edges = cross;
    cases.push_back(
        {std::string(generate::ToString(family)) + std::to_string(N) + "/" + std::to_string(seed),
         generate::GenerateProblem(o)});
  };
  for (int N : {3, 8, 16, 32, 64}) {
    add(generate::Family::kTree, N, 1, -1);
    add(generate::Family::kTree, N, 7, N / 4);  // cross edges: cycles, blocks larger than 1
  }
  add(generate::Family::kChain, 20, 1, -1);
  add(generate::Family::kRing, 24, 1, -1);  // one strongly connected block of 24
  add(generate::Family::kGrid, 30, 1, -1);
  add(generate::Family::kSmallWorld, 40, 3, -1);
  add(generate::Family::kSmallWorld, 64, 5, -1);
  return cases;
}

TEST(GraphAlgebra, StructuredTMaxMatchesDense) {
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name);
    const System& sys = c.problem.system;
    const TMaxDetails dense = ComputeTMax(sys, 3.0, Forced(AlgebraPath::kDense));
    const TMaxDetails fast = ComputeTMax(sys, 3.0, Forced(AlgebraPath::kStructured));
    ExpectClose(dense.T_max, fast.T_max, "T_max", kBoundRelative);
    ExpectClose(dense.norm_H, fast.norm_H, "norm_H");
    ExpectClose(dense.norm_PH, fast.norm_PH, "norm_PH", kBoundRelative);
    EXPECT_LE(fast.T_max, dense.T_max * (1.0 + 1e-12));
    EXPECT_LE((dense.P - Eigen::MatrixXd(fast.P_sparse)).norm(), kRelative * dense.P.norm());
  }
}

// T_max = 1 / (μ (‖PH‖ + 1) ‖H‖) (eq:10-1): the graph's quantities computed
// once serve every μ (what a tuning run's decoding does), bit for bit the
// same as a fresh ComputeTMax at that μ, and T_max · μ is constant.
TEST(GraphAlgebra, TMaxAtAnyMuEqualsAFreshComputation) {
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name);
    const System& sys = c.problem.system;
    for (AlgebraPath path : {AlgebraPath::kDense, AlgebraPath::kStructured}) {
      const TMaxDetails once = ComputeTMax(sys, 1.0, Forced(path));
      for (double mu : {0.5, 3.0, 7.25, 20.0}) {
        EXPECT_EQ(once.TMaxAt(mu), ComputeTMax(sys, mu, Forced(path)).T_max) << mu;
        EXPECT_NEAR(once.TMaxAt(mu) * mu, once.T_max, 1e-15 * once.T_max) << mu;
      }
    }
    const TMaxDetails graph = ComputeTMax(sys, 2.0);
    EXPECT_EQ(CertifiedT(0.3, graph, 4.5), CertifiedT(0.3, sys, 4.5));
    EXPECT_THROW(graph.TMaxAt(0.0), InputError);
  }
}

// max Re λ(−H). H is block triangular with the eigenvalue 1 repeated once per
// follower of in-degree 1 (a defective eigenvalue: Jordan blocks), so the
// dense EigenSolver is off by about ε^{1/k}; the structured path reads the
// singleton blocks' eigenvalues off the diagonal, exactly.
TEST(GraphAlgebra, StructuredAbscissaIsExactOnTriangularBlocks) {
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name);
    const System& sys = c.problem.system;
    const double dense = AbscissaMinusH(sys, Forced(AlgebraPath::kDense));
    const double fast = AbscissaMinusH(sys, Forced(AlgebraPath::kStructured));
    EXPECT_LT(fast, 0.0);
    EXPECT_LT(dense, 0.0);
    EXPECT_LE(std::fabs(dense - fast), 0.05);
    const GraphBlocks b = StronglyConnectedBlocks(sys);
    if (b.blocks() == sys.N()) {
      EXPECT_EQ(fast, -HMatrix(sys).diagonal().minCoeff());
    }
  }
}

TEST(GraphAlgebra, CertificatesAgreeCheckByCheck) {
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name);
    const CertificationReport dense =
        Certify(c.problem, PhiReading::kPaper, Forced(AlgebraPath::kDense));
    const CertificationReport fast =
        Certify(c.problem, PhiReading::kPaper, Forced(AlgebraPath::kStructured));
    EXPECT_EQ(dense.certified, fast.certified);
    ASSERT_EQ(dense.checks.size(), fast.checks.size());
    for (std::size_t k = 0; k < dense.checks.size(); ++k) {
      EXPECT_EQ(dense.checks[k].name, fast.checks[k].name);
      EXPECT_EQ(dense.checks[k].passed, fast.checks[k].passed) << dense.checks[k].message;
      if (dense.checks[k].name == "spanning_tree") continue;  // the abscissa: test above
      const double relative = dense.checks[k].name == "T_max" ? kBoundRelative : kRelative;
      ExpectClose(dense.checks[k].value, fast.checks[k].value, dense.checks[k].name, relative);
      ExpectClose(dense.checks[k].limit, fast.checks[k].limit, dense.checks[k].name, relative);
    }
  }
}

TEST(GraphAlgebra, AutoKeepsTheDensePathForSmallGraphs) {
  // Bit for bit: the paper's example takes the dense path by default.
  const Problem p = PaperExampleProblem();
  const BoundsReport a = ComputeBounds(p);
  const BoundsReport d = ComputeBounds(p, PhiReading::kPaper, Forced(AlgebraPath::kDense));
  EXPECT_EQ(a.T_max, d.T_max);
  EXPECT_EQ(a.norm_PH, d.norm_PH);
  EXPECT_EQ(TMax(HMatrix(p.system), 3.0), a.T_max);
}

TEST(GraphAlgebra, BlocksMakeHBlockUpperTriangular) {
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name);
    const GraphBlocks b = StronglyConnectedBlocks(c.problem.system);
    const int N = c.problem.system.N();
    ASSERT_EQ(static_cast<int>(b.order.size()), N);
    std::vector<int> sorted = b.order;
    std::sort(sorted.begin(), sorted.end());
    for (int k = 0; k < N; ++k) EXPECT_EQ(sorted[k], k);
    std::vector<int> block_of(static_cast<std::size_t>(N));
    for (int blk = 0; blk < b.blocks(); ++blk) {
      for (int a = b.block_start[blk]; a < b.block_start[blk + 1]; ++a) block_of[a] = blk;
    }
    const Eigen::MatrixXd H = HMatrix(c.problem.system);
    for (int r = 0; r < N; ++r) {
      for (int col = 0; col < N; ++col) {
        if (block_of[r] > block_of[col]) {
          EXPECT_EQ(H(b.order[r], b.order[col]), 0.0);
        }
      }
    }
  }
  // A ring is one block; a tree without cross edges is N blocks of one.
  generate::NetworkOptions o;
  o.family = generate::Family::kRing;
  o.followers = 12;
  EXPECT_EQ(StronglyConnectedBlocks(generate::GenerateProblem(o).system).blocks(), 1);
  o.family = generate::Family::kTree;
  o.cross_edges = 0;
  EXPECT_EQ(StronglyConnectedBlocks(generate::GenerateProblem(o).system).blocks(), 12);
}

TEST(GraphAlgebra, SparseHEqualsDenseH) {
  for (const Case& c : Cases()) {
    EXPECT_EQ(Eigen::MatrixXd(HSparse(c.problem.system)), HMatrix(c.problem.system)) << c.name;
  }
}

TEST(GraphAlgebra, LanczosNormOfRandomSparseMatrices) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  for (int n : {3, 5, 40, 200}) {
    Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(n, n + 3);
    for (int k = 0; k < 4 * n; ++k) dense(rng() % n, rng() % (n + 3)) = value(rng);
    const Eigen::SparseMatrix<double> sparse = dense.sparseView();
    ExpectClose(SpectralNorm(dense), SparseSpectralNorm(sparse), "n = " + std::to_string(n));
    const Eigen::SparseMatrix<double> wide = sparse.transpose();
    ExpectClose(SpectralNorm(dense), SparseSpectralNorm(wide), "wide");
  }
}

TEST(GraphAlgebra, TooLargeForTheLyapunovMatrixSaysWhyInOneLine) {
  generate::NetworkOptions o;
  o.family = generate::Family::kChain;  // every pair has a common follower downstream: P dense
  o.followers = 40;
  const Problem p = generate::GenerateProblem(o);
  GraphAlgebraOptions small;
  small.dense_max_followers = 8;
  small.max_lyapunov_nonzeros = 40 * 41 / 2 - 1;
  const BoundsReport b = ComputeBounds(p, PhiReading::kPaper, small);
  EXPECT_TRUE(std::isnan(b.T_max));
  EXPECT_TRUE(b.T_method.empty());
  const Check& t = b.checks.front();
  EXPECT_EQ(t.name, "T_max");
  EXPECT_FALSE(t.passed);
  EXPECT_NE(t.message.find("has more than 819 nonzeros"), std::string::npos) << t.message;
  EXPECT_EQ(t.message.find('\n'), std::string::npos);
  // The per-follower bounds are still there.
  EXPECT_EQ(b.followers.size(), 40u);
  EXPECT_TRUE(std::isfinite(b.followers[0].Ts_max));
  // One more entry is enough: a chain's P is dense, N(N + 1)/2 entries on and above the diagonal.
  small.max_lyapunov_nonzeros = 40 * 41 / 2;
  EXPECT_EQ(ComputeTMax(p.system, 3.0, small).P_nonzeros, 40 * 41 / 2);
}

TEST(GraphAlgebra, AHugeStronglyConnectedBlockFallsBackOnLemma1) {
  generate::NetworkOptions o;
  o.family = generate::Family::kRing;  // one block of 40
  o.followers = 40;
  const Problem p = generate::GenerateProblem(o);
  GraphAlgebraOptions small;
  small.dense_max_followers = 8;
  small.max_lyapunov_followers = 32;
  EXPECT_TRUE(std::isnan(AbscissaMinusH(p.system, small)));
  const CertificationReport r = Certify(p, PhiReading::kPaper, small);
  const Check& graph = r.assumptions.checks.front();
  EXPECT_EQ(graph.name, "spanning_tree");
  EXPECT_TRUE(graph.passed);
  EXPECT_NE(graph.message.find("Lemma 1"), std::string::npos) << graph.message;
  EXPECT_FALSE(r.certified);  // T_max is not computed for a block above 32 followers
  EXPECT_NE(r.BriefReport().find("not computed for N = 40"), std::string::npos);
  EXPECT_NE(r.BriefReport().find("component of 40 followers"), std::string::npos)
      << r.BriefReport();
  // Unreachable followers still fail.
  Problem cut = p;
  cut.system.graph.edges.erase(cut.system.graph.edges.begin());  // 1 -> 2
  cut.system.graph.edges.pop_back();                             // 40 -> 1
  EXPECT_FALSE(GraphSpanningTreeTest(cut.system, small).spanning_tree);
}

// ---------------------------------------------------------------------------
// The structured path's certificate against an independent dense truth:
// SB03MD on the dense H and BDCSVD norms (docs/theory.md §2.1).

struct DenseTruth {
  Eigen::MatrixXd P;
  double norm_H = 0.0, norm_PH = 0.0;
};

DenseTruth Truth(const System& sys) {
  const Eigen::MatrixXd H = HMatrix(sys);
  DenseTruth t;
  t.P = LyapunovMatrix(H, 2.0);
  t.norm_H = Eigen::BDCSVD<Eigen::MatrixXd>(H).singularValues()(0);
  t.norm_PH = Eigen::BDCSVD<Eigen::MatrixXd>(t.P * H).singularValues()(0);
  return t;
}

Problem Generated(generate::Family family, int N, std::uint64_t seed, int cross = -1) {
  generate::NetworkOptions o;
  o.family = family;
  o.followers = N;
  o.seed = seed;
  o.cross_edges = cross;
  return generate::GenerateProblem(o);
}

// Upper bounds (the truth's own rounding aside, 1e-10) within 1e-6 of the truth.
void ExpectSoundAndTight(const System& sys) {
  const DenseTruth truth = Truth(sys);
  const TMaxDetails fast = ComputeTMax(sys, 3.0, Forced(AlgebraPath::kStructured));
  EXPECT_EQ(fast.path, AlgebraPath::kStructured);
  EXPECT_TRUE(fast.P.size() == 0);
  EXPECT_GE(fast.norm_PH, truth.norm_PH * (1.0 - 1e-10));
  EXPECT_LE(fast.norm_PH, truth.norm_PH * (1.0 + 1e-6));
  EXPECT_GE(fast.norm_H, truth.norm_H * (1.0 - 1e-10));
  EXPECT_LE(fast.norm_H, truth.norm_H * (1.0 + 1e-6));
  const double t_max = 1.0 / (3.0 * (truth.norm_PH + 1.0) * truth.norm_H);
  EXPECT_LE(fast.T_max, t_max * (1.0 + 1e-10));
  EXPECT_GE(fast.T_max, t_max * (1.0 - 1e-6));
  EXPECT_GE(fast.RelativeMargin(), 0.0);
  EXPECT_LE((Eigen::MatrixXd(fast.P_sparse) - truth.P).norm(), 1e-9 * truth.P.norm());
  EXPECT_LT(fast.lyapunov_residual, 1e-8);
}

TEST(SparseLyapunov, SoundAndWithin1e6OfTheDenseTruthOnEveryFamily) {
  using generate::Family;
  for (const auto& [family, N, seed, cross] :
       std::vector<std::tuple<Family, int, int, int>>{{Family::kTree, 100, 2, -1},
                                                      {Family::kTree, 200, 4, 50},
                                                      {Family::kTree, 256, 1, 0},
                                                      {Family::kChain, 128, 1, -1},
                                                      {Family::kRing, 96, 1, -1},
                                                      {Family::kGrid, 150, 1, -1},
                                                      {Family::kSmallWorld, 128, 3, -1},
                                                      {Family::kSmallWorld, 64, 5, -1}}) {
    SCOPED_TRACE(std::string(generate::ToString(family)) + std::to_string(N));
    ExpectSoundAndTight(Generated(family, N, seed, cross).system);
  }
}

// The large networks (seconds each: the dense truth is O(N³)): the trees and
// the grid at 1024, the one-block ring and small world at 512 (their block's
// Schur form is O(N³) on the structured path too).
TEST(SparseLyapunov, SoundAndWithin1e6OfTheDenseTruthUpTo1024) {
  using generate::Family;
  for (const auto& [family, N, seed, cross] : std::vector<std::tuple<Family, int, int, int>>{
           {Family::kTree, 1024, 1, -1},      // the benchmark's tree: cross edges, small cycles
           {Family::kTree, 1024, 7, 256},     // many cross edges: larger blocks
           {Family::kGrid, 1024, 1, -1},      // a DAG whose P is dense
           {Family::kRing, 512, 1, -1},       // one block of 512
           {Family::kSmallWorld, 512, 5, -1}  // one large block (‖P‖‖H‖ ≫ ‖PH‖)
       }) {
    SCOPED_TRACE(std::string(generate::ToString(family)) + std::to_string(N) + "/" +
                 std::to_string(seed));
    ExpectSoundAndTight(Generated(family, N, seed, cross).system);
  }
}

// P_ij ≠ 0 exactly where followers i and j have a common follower
// downstream (one that hears both, directly or not, themselves included).
TEST(SparseLyapunov, NonzerosArePairsWithACommonFollowerDownstream) {
  for (const auto& [N, seed, cross] :
       std::vector<std::tuple<int, int, int>>{{60, 1, 0}, {80, 2, 5}, {50, 3, 12}}) {
    const System sys = Generated(generate::Family::kTree, N, seed, cross).system;
    // reach(k, i): k hears i (directly or not), k == i included.
    std::vector<std::vector<bool>> reach(N, std::vector<bool>(N, false));
    for (int k = 0; k < N; ++k) reach[k][k] = true;
    for (bool changed = true; changed;) {
      changed = false;
      for (const auto& [j, i] : sys.graph.edges) {  // i hears j: i reaches what j does
        for (int m = 0; m < N; ++m) {
          if (reach[j - 1][m] && !reach[i - 1][m]) reach[i - 1][m] = changed = true;
        }
      }
    }
    std::int64_t pairs = 0;
    for (int i = 0; i < N; ++i) {
      for (int j = i; j < N; ++j) {
        bool common = false;
        for (int k = 0; k < N && !common; ++k) common = reach[k][i] && reach[k][j];
        pairs += common;
      }
    }
    const SparseLyapunov s = SparseGraphLyapunov(sys);
    EXPECT_EQ(s.nonzeros, pairs) << N << "/" << seed;
    EXPECT_EQ(s.P.nonZeros(), 2 * pairs - N);
    const Eigen::MatrixXd P = LyapunovMatrix(HMatrix(sys), 2.0);
    for (int j = 0; j < N; ++j) {
      for (int i = 0; i < N; ++i) {
        if (s.P.coeff(i, j) == 0.0) {
          EXPECT_LE(std::fabs(P(i, j)), 1e-12 * P.norm());
        }
      }
    }
  }
}

// The a-posteriori bound from a P̃ that is visibly wrong: P̃ = (1 − 1e-5) P
// makes ‖P̃H‖ 1e-5 too small, and the residual term must make up for it.
TEST(SparseLyapunov, ErrorBoundCoversAnInaccurateP) {
  const System sys = Generated(generate::Family::kTree, 64, 1).system;
  const DenseTruth truth = Truth(sys);
  const Eigen::SparseMatrix<double> H = HSparse(sys);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (const double scale : {1.0 - 1e-5, 1.0 + 1e-5, 1.0 - 1e-3}) {
    Eigen::MatrixXd E = Eigen::MatrixXd::Zero(64, 64);
    for (int j = 0; j < 64; ++j) {
      for (int i = 0; i < 64; ++i) E(i, j) = noise(rng);
    }
    const Eigen::MatrixXd P_tilde =
        scale * truth.P + 1e-7 * truth.P.norm() * (E + E.transpose()) / 2.0;
    const TMaxDetails d = TMaxFromApproximation(H, P_tilde.sparseView(0.0, 0.0), 3.0);
    const Eigen::MatrixXd R = P_tilde * HMatrix(sys) + HMatrix(sys).transpose() * P_tilde -
                              2.0 * Eigen::MatrixXd::Identity(64, 64);
    const double r = Eigen::BDCSVD<Eigen::MatrixXd>(R).singularValues()(0);
    EXPECT_GE(d.lyapunov_residual, r);
    if (scale < 1.0) {
      EXPECT_LT(d.norm_PH_computed, truth.norm_PH);  // the point value alone is unsound
    }
    EXPECT_GE(d.norm_PH, truth.norm_PH);
    EXPECT_LE(d.norm_PH, truth.norm_PH * (1.0 + 2e3 * std::fabs(1.0 - scale)));
    EXPECT_GT(d.RelativeMargin(), 0.0);
  }
  // A P̃ that bounds nothing is refused.
  EXPECT_THROW(TMaxFromApproximation(H, (0.2 * truth.P).sparseView(0.0, 0.0), 3.0), NumericalError);
}

TEST(SparseLyapunov, CheckSaysWhichPathAndTolerance) {
  const Problem tree = Generated(generate::Family::kTree, 40, 1);
  const BoundsReport structured = ComputeBounds(tree, PhiReading::kPaper);
  EXPECT_EQ(structured.T_path, AlgebraPath::kStructured);
  EXPECT_NE(structured.T_method.find("structured path: sparse P"), std::string::npos)
      << structured.T_method;
  EXPECT_NE(structured.T_method.find("tolerance 1e-12"), std::string::npos);
  EXPECT_EQ(structured.P.size(), 0);
  const BoundsReport dense = ComputeBounds(PaperExampleProblem());
  EXPECT_EQ(dense.T_path, AlgebraPath::kDense);
  EXPECT_NE(dense.T_method.find("dense path"), std::string::npos) << dense.T_method;
  EXPECT_EQ(dense.P.rows(), 4);
}

// The Lanczos upper value bounds the norm and the value is below it.
TEST(SparseLyapunov, LanczosUpperValueBoundsTheNorm) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  for (int n : {2, 3, 50, 300}) {
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
    for (int k = 0; k < 5 * n; ++k) M(rng() % n, rng() % n) = value(rng);
    const double truth = Eigen::BDCSVD<Eigen::MatrixXd>(M).singularValues()(0);
    const std::function<void(const double*, double*)> gram = [&](const double* x, double* y) {
      Eigen::Map<Eigen::VectorXd>(y, n) =
          M.transpose() * (M * Eigen::Map<const Eigen::VectorXd>(x, n));
    };
    const NormBound b = SpectralNormBoundOfGram(n, gram);
    EXPECT_LE(b.value, b.upper);
    EXPECT_GE(b.upper, truth * (1.0 - 1e-14)) << n;
    EXPECT_LE(b.upper, truth * (1.0 + 1e-9)) << n;
  }
}

}  // namespace
}  // namespace petune::theory
