// Generated leader–follower networks (`petune generate`, the network
// benchmarks): a graph family, a plant family and a pole-placement design,
// as a complete petune::Problem (io/ writes it as a problem file).
//
// Followers are numbered 1..N as in the paper; the leader talks to follower
// 1 only (a_10 = 1). Every random choice comes from one seeded generator
// with a portable draw, so a seed gives the same problem on every platform.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "petune/core/model.hpp"

namespace petune::generate {

enum class Family {
  kChain,       // 1 → 2 → … → N
  kRing,        // the chain and N → 1
  kTree,        // random recursive tree from 1, plus cross_edges extra edges (in-degree ≤ 2)
  kGrid,        // rows × columns lattice, edges right and down from follower 1 in a corner
  kSmallWorld,  // directed Watts–Strogatz ring; the chain edges i−1 → i are never rewired
};
enum class Plant {
  kSecondOrder,  // the paper's: A = [0 1; 0 δ], δ ~ U[−0.6, −0.1] (rounded to 1e-3), B = [0; 1]
  kThirdOrder,  // companion form s³ + a2 s² + a1 s + a0, a ~ U(bench/search/systems ranges)
};

// The names used by `petune generate` ("chain", "ring", "tree", "grid",
// "small-world"; "second-order", "third-order").
const std::vector<std::string>& FamilyNames();
const std::vector<std::string>& PlantNames();
// Throws InputError(what, ...) listing the valid names.
Family ParseFamily(const std::string& name, const std::string& what = "family");
Plant ParsePlant(const std::string& name, const std::string& what = "plant");
const char* ToString(Family family);
const char* ToString(Plant plant);

struct NetworkOptions {
  Family family = Family::kTree;
  int followers = 16;      // N ≥ 1
  std::uint64_t seed = 1;  // every random choice (graph, plants, x0)
  Plant plant = Plant::kSecondOrder;
  // Tree: extra edges j → i, each to a follower of in-degree 1 (so in-degree
  // ≤ 2); −1: N / 16. Fewer are added when the graph has no room left.
  int cross_edges = -1;
  // Grid: columns (0: ⌈√N⌉; at most N); the last row may be partial.
  int grid_columns = 0;
  // Small world: each follower receives from its k predecessors on the ring,
  // each edge but i−1 → i redirected to a uniform random sender with this
  // probability (0: k = 2, or N − 1 when that is less; an explicit k above
  // N − 1 is an error).
  int small_world_k = 0;
  double rewire_probability = 0.2;
  // Design. T = PETM-A period (eq:10-1), Ts = sensor period 𝒯^i (eq:16-1;
  // 0: equal to T); μ1, μ2, κ and the thresholds keep the paper's defaults.
  double T = 0.005;
  double Ts = 0.0;
  // Closed-loop poles of A + B K (eq:12-2) and A + L C_m (eq:11), one per
  // state; empty: the plant's defaults (second order −2, −3 and −4, −5;
  // third order −1.5, −2, −2.5 and −2, −2.5, −3).
  std::vector<double> K_poles, L_poles;
  double horizon = 15.0;  // simulation.horizon, s
};

// The graph alone (deterministic in options.seed and the graph options).
// Throws InputError naming the option for an impossible request.
Graph GenerateGraph(const NetworkOptions& options);

// The whole problem: the paper's leader (S = [0 1; −1 0], v0 = (0.9, −0.5)),
// N followers of the plant family with x0 ~ U[0, 1]ⁿ, K_i and L_i by pole
// placement (theory::GainFromPoles, ObserverGainFromPoles).
Problem GenerateProblem(const NetworkOptions& options);

}  // namespace petune::generate
