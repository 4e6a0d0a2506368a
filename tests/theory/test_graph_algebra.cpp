// petune::theory's graph algebra (graph_algebra.hpp): the structured path
// (sparse H, SCC blocks, SB03MY, Lanczos) against the dense path (JacobiSVD,
// EigenSolver, SB03MD), each forced by GraphAlgebraOptions, on the paper's
// example and on generated networks up to 64 followers.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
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

GraphAlgebraOptions Forced(AlgebraPath path) {
  GraphAlgebraOptions o;
  o.path = path;
  return o;
}

void ExpectClose(double dense, double structured, const std::string& what) {
  if (std::isnan(dense)) {
    EXPECT_TRUE(std::isnan(structured)) << what;
    return;
  }
  EXPECT_LE(std::fabs(dense - structured), kRelative * std::max(1.0, std::fabs(dense)))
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
    ExpectClose(dense.T_max, fast.T_max, "T_max");
    ExpectClose(dense.norm_H, fast.norm_H, "norm_H");
    ExpectClose(dense.norm_PH, fast.norm_PH, "norm_PH");
    EXPECT_LE((dense.P - fast.P).norm(), kRelative * dense.P.norm());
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
      ExpectClose(dense.checks[k].value, fast.checks[k].value, dense.checks[k].name);
      ExpectClose(dense.checks[k].limit, fast.checks[k].limit, dense.checks[k].name);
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
  o.followers = 40;
  const Problem p = generate::GenerateProblem(o);
  GraphAlgebraOptions small;
  small.dense_max_followers = 8;
  small.max_lyapunov_followers = 32;
  const BoundsReport b = ComputeBounds(p, PhiReading::kPaper, small);
  EXPECT_TRUE(std::isnan(b.T_max));
  const Check& t = b.checks.front();
  EXPECT_EQ(t.name, "T_max");
  EXPECT_FALSE(t.passed);
  EXPECT_NE(t.message.find("not computed for N = 40 followers"), std::string::npos) << t.message;
  EXPECT_NE(t.message.find("O(N^3)"), std::string::npos);
  EXPECT_EQ(t.message.find('\n'), std::string::npos);
  // The per-follower bounds are still there.
  EXPECT_EQ(b.followers.size(), 40u);
  EXPECT_TRUE(std::isfinite(b.followers[0].Ts_max));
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
  EXPECT_FALSE(r.certified);  // T_max is not computed above 32 followers
  EXPECT_NE(r.BriefReport().find("not computed for N = 40"), std::string::npos);
  // Unreachable followers still fail.
  Problem cut = p;
  cut.system.graph.edges.erase(cut.system.graph.edges.begin());  // 1 -> 2
  cut.system.graph.edges.pop_back();                             // 40 -> 1
  EXPECT_FALSE(GraphSpanningTreeTest(cut.system, small).spanning_tree);
}

}  // namespace
}  // namespace petune::theory
