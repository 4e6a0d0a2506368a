// petune::generate: each family's structure (edge counts, in-degrees,
// reachability from the leader), determinism by seed, the plants, the
// gains, and the generated problem through the problem-file parser.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <deque>
#include <set>
#include <string>
#include <vector>

#include "petune/core/internal/eigen_solvers.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/simulator.hpp"
#include "petune/generate/network.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/theory/theory.hpp"

namespace petune::generate {
namespace {

NetworkOptions Options(Family family, int N, std::uint64_t seed = 1) {
  NetworkOptions o;
  o.family = family;
  o.followers = N;
  o.seed = seed;
  return o;
}

std::vector<int> InDegrees(const Graph& g, int N) {
  std::vector<int> in(static_cast<std::size_t>(N) + 1, 0);
  for (const auto& e : g.edges) ++in[e[1]];
  return in;
}

// Followers the leader reaches along j → i.
int Reached(const Graph& g, int N) {
  std::vector<bool> seen(static_cast<std::size_t>(N) + 1, false);
  std::deque<int> queue(g.leader_to.begin(), g.leader_to.end());
  for (int i : g.leader_to) seen[i] = true;
  int count = static_cast<int>(queue.size());
  while (!queue.empty()) {
    const int j = queue.front();
    queue.pop_front();
    for (const auto& e : g.edges) {
      if (e[0] == j && !seen[e[1]]) {
        seen[e[1]] = true;
        ++count;
        queue.push_back(e[1]);
      }
    }
  }
  return count;
}

void ExpectSimpleGraph(const Graph& g, int N) {
  std::set<std::pair<int, int>> unique;
  for (const auto& e : g.edges) {
    EXPECT_GE(e[0], 1);
    EXPECT_LE(e[0], N);
    EXPECT_GE(e[1], 1);
    EXPECT_LE(e[1], N);
    EXPECT_NE(e[0], e[1]) << "self-loop";
    EXPECT_TRUE(unique.insert({e[0], e[1]}).second) << "duplicate " << e[0] << "->" << e[1];
  }
  EXPECT_EQ(g.leader_to, std::vector<int>{1});
  EXPECT_EQ(Reached(g, N), N) << "the leader must reach every follower";
}

TEST(Generate, Chain) {
  const Graph g = GenerateGraph(Options(Family::kChain, 10));
  ExpectSimpleGraph(g, 10);
  EXPECT_EQ(g.edges.size(), 9u);
  const std::vector<int> in = InDegrees(g, 10);
  for (int i = 2; i <= 10; ++i) EXPECT_EQ(in[i], 1);
  EXPECT_EQ(in[1], 0);
}

TEST(Generate, Ring) {
  const Graph g = GenerateGraph(Options(Family::kRing, 10));
  ExpectSimpleGraph(g, 10);
  EXPECT_EQ(g.edges.size(), 10u);
  for (int d : InDegrees(g, 10)) EXPECT_LE(d, 1);
  EXPECT_EQ(g.edges.back(), (std::array<int, 2>{10, 1}));
}

TEST(Generate, TreeWithCrossEdges) {
  for (int N : {1, 2, 16, 100, 1000}) {
    SCOPED_TRACE(N);
    const Graph g = GenerateGraph(Options(Family::kTree, N, 5));
    ExpectSimpleGraph(g, N);
    EXPECT_EQ(g.edges.size(), static_cast<std::size_t>(N - 1 + N / 16));
    const std::vector<int> in = InDegrees(g, N);
    for (int i = 1; i <= N; ++i) EXPECT_LE(in[i], 2);
    for (int i = 2; i <= N; ++i) EXPECT_GE(in[i], 1);
    // The first N − 1 edges are the tree: each follower's parent has a lower number.
    for (int k = 0; k + 1 < N; ++k) {
      EXPECT_EQ(g.edges[k][1], k + 2);
      EXPECT_LT(g.edges[k][0], k + 2);
    }
  }
  NetworkOptions o = Options(Family::kTree, 50, 2);
  o.cross_edges = 7;
  EXPECT_EQ(GenerateGraph(o).edges.size(), 49u + 7u);
  o.cross_edges = 1000;  // more than there is room for: every follower but 1 at in-degree 2
  const Graph full = GenerateGraph(o);
  EXPECT_EQ(full.edges.size(), 49u * 2u);
  ExpectSimpleGraph(full, 50);
}

TEST(Generate, Grid) {
  NetworkOptions o = Options(Family::kGrid, 12);
  o.grid_columns = 4;  // 3 rows of 4
  const Graph g = GenerateGraph(o);
  ExpectSimpleGraph(g, 12);
  EXPECT_EQ(g.edges.size(), 3u * 3u + 2u * 4u);
  for (int d : InDegrees(g, 12)) EXPECT_LE(d, 2);
  const Graph partial = GenerateGraph(Options(Family::kGrid, 10));  // 4 columns, last row 2
  ExpectSimpleGraph(partial, 10);
  EXPECT_EQ(partial.edges.size(), (3u + 3u + 1u) + (4u + 2u));
}

TEST(Generate, SmallWorld) {
  NetworkOptions o = Options(Family::kSmallWorld, 30, 4);
  o.small_world_k = 3;
  o.rewire_probability = 0.5;
  const Graph g = GenerateGraph(o);
  ExpectSimpleGraph(g, 30);
  EXPECT_EQ(g.edges.size(), 90u);
  for (int i = 1; i <= 30; ++i) EXPECT_EQ(InDegrees(g, 30)[i], 3);
  std::set<std::pair<int, int>> edges;
  for (const auto& e : g.edges) edges.insert({e[0], e[1]});
  for (int i = 2; i <= 30; ++i) EXPECT_TRUE(edges.count({i - 1, i})) << "chain edge " << i;
  o.rewire_probability = 0.0;  // the ring lattice
  for (const auto& e : GenerateGraph(o).edges) {
    EXPECT_LE((e[1] - e[0] + 30) % 30, 3);
  }
}

TEST(Generate, DeterministicBySeed) {
  for (Family f : {Family::kTree, Family::kSmallWorld}) {
    EXPECT_EQ(GenerateGraph(Options(f, 200, 9)).edges, GenerateGraph(Options(f, 200, 9)).edges);
    EXPECT_NE(GenerateGraph(Options(f, 200, 9)).edges, GenerateGraph(Options(f, 200, 10)).edges);
  }
  const nlohmann::json a = io::ProblemToJson(GenerateProblem(Options(Family::kTree, 20, 3)));
  const nlohmann::json b = io::ProblemToJson(GenerateProblem(Options(Family::kTree, 20, 3)));
  EXPECT_EQ(a, b);
  // The graph does not depend on the plant.
  NetworkOptions third = Options(Family::kTree, 20, 3);
  third.plant = Plant::kThirdOrder;
  EXPECT_EQ(GenerateProblem(third).system.graph.edges,
            GenerateProblem(Options(Family::kTree, 20, 3)).system.graph.edges);
}

TEST(Generate, PlantsAndGains) {
  for (Plant plant : {Plant::kSecondOrder, Plant::kThirdOrder}) {
    NetworkOptions o = Options(Family::kTree, 40, 2);
    o.plant = plant;
    const Problem p = GenerateProblem(o);
    const Eigen::Index n = plant == Plant::kSecondOrder ? 2 : 3;
    for (int i = 0; i < p.system.N(); ++i) {
      const FollowerModel& f = p.system.followers[i];
      ASSERT_EQ(f.n(), n);
      if (plant == Plant::kSecondOrder) {
        EXPECT_GE(f.A(1, 1), -0.6);
        EXPECT_LE(f.A(1, 1), -0.1);
      }
      const FollowerDesign& d = p.design.followers[i];
      const Eigen::VectorXcd K_eig =
          Eigen::EigenSolver<Eigen::MatrixXd>(f.A + f.B * d.K).eigenvalues();
      const Eigen::VectorXcd L_eig =
          Eigen::EigenSolver<Eigen::MatrixXd>(f.A + d.L * f.Cm).eigenvalues();
      EXPECT_LT(K_eig.real().maxCoeff(), 0.0);
      EXPECT_LT(L_eig.real().maxCoeff(), 0.0);
      EXPECT_EQ(d.Ts, o.T);
    }
    EXPECT_EQ(p.design.T, 0.005);
  }
}

TEST(Generate, RoundTripsThroughTheParser) {
  for (Family f :
       {Family::kChain, Family::kRing, Family::kTree, Family::kGrid, Family::kSmallWorld}) {
    for (Plant plant : {Plant::kSecondOrder, Plant::kThirdOrder}) {
      NetworkOptions o = Options(f, 17, 11);
      o.plant = plant;
      const Problem p = GenerateProblem(o);
      const nlohmann::json document = io::ProblemToJson(p);
      const Problem back = io::ParseProblem(nlohmann::json::parse(document.dump()));
      EXPECT_EQ(io::ProblemToJson(back), document) << ToString(f) << " " << ToString(plant);
      EXPECT_EQ(back.system.graph.edges, p.system.graph.edges);
    }
  }
}

TEST(Generate, CertifiedWhereTheTheoryAllows) {
  for (Plant plant : {Plant::kSecondOrder, Plant::kThirdOrder}) {
    for (Family f : {Family::kChain, Family::kTree, Family::kGrid}) {
      NetworkOptions o = Options(f, 16, 1);
      o.plant = plant;
      const theory::CertificationReport r = theory::Certify(GenerateProblem(o));
      EXPECT_TRUE(r.certified) << ToString(f) << " " << ToString(plant) << ": " << r.BriefReport();
    }
  }
  // And simulates.
  NetworkOptions o = Options(Family::kTree, 8, 1);
  o.horizon = 2.0;
  const SimulationResult r = Simulator(GenerateProblem(o)).Simulate(RunOptions{false, false});
  EXPECT_EQ(r.status, SimulationStatus::kCompleted);
}

TEST(Generate, BadInputNamesTheOption) {
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(
      message([] { ParseFamily("tre"); }).find("one of chain, ring, tree, grid or small-world"),
      std::string::npos);
  EXPECT_NE(message([] { ParsePlant("first-order"); }).find("second-order"), std::string::npos);
  EXPECT_NE(message([] { GenerateGraph(Options(Family::kTree, 0)); }).find("followers"),
            std::string::npos);
  NetworkOptions o = Options(Family::kTree, 4);
  o.K_poles = {-1.0, -2.0, -3.0};
  EXPECT_NE(message([&] { GenerateProblem(o); }).find("needs 2 real poles"), std::string::npos);
  o.K_poles = {-1.0, 2.0};
  EXPECT_NE(message([&] { GenerateProblem(o); }).find("negative"), std::string::npos);
  o.K_poles.clear();
  o.T = 0.0;
  EXPECT_NE(message([&] { GenerateProblem(o); }).find("T"), std::string::npos);
}

}  // namespace
}  // namespace petune::generate
