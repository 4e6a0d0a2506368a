#include "petune/generate/network.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "petune/core/errors.hpp"
// Closed-loop eigenvalues: Eigen's decompositions compiled once, in petune::core.
#include "petune/core/internal/eigen_solvers.hpp"
#include "petune/theory/parameterisation.hpp"

namespace petune::generate {
namespace {

// Portable draws from std::mt19937_64 (its output is fixed by the standard;
// the standard distributions are not).
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : engine_(seed) {}
  // Uniform on {0, …, n − 1}, n ≥ 1 (rejection: no modulo bias).
  int Index(int n) {
    const std::uint64_t range = static_cast<std::uint64_t>(n);
    const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() -
                                std::numeric_limits<std::uint64_t>::max() % range;
    std::uint64_t x = engine_();
    while (x >= limit) x = engine_();
    return static_cast<int>(x % range);
  }
  // Uniform on [0, 1).
  double Unit() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Unit(); }

 private:
  std::mt19937_64 engine_;
};

// The plant stream is independent of the graph's: the same seed gives the
// same graph whatever the plant.
constexpr std::uint64_t kPlantStream = 0x9E3779B97F4A7C15ull;

double Round(double x, double unit) { return std::round(x / unit) * unit; }

void Require(bool ok, const std::string& what, const std::string& message) {
  if (!ok) throw InputError(what, message);
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (k > 0) out += k + 1 == names.size() ? " or " : ", ";
    out += names[k];
  }
  return out;
}

bool HasEdge(const std::vector<std::vector<int>>& senders, int j, int i) {
  const std::vector<int>& s = senders[i];
  return std::find(s.begin(), s.end(), j) != s.end();
}

Graph Chain(int N, bool ring) {
  Graph g;
  for (int i = 2; i <= N; ++i) g.edges.push_back({i - 1, i});
  if (ring && N >= 2) g.edges.push_back({N, 1});
  return g;
}

Graph Tree(const NetworkOptions& o, Draw& draw) {
  const int N = o.followers;
  Graph g;
  std::vector<std::vector<int>> senders(static_cast<std::size_t>(N) + 1);
  for (int i = 2; i <= N; ++i) {
    const int parent = 1 + draw.Index(i - 1);  // uniform on 1 … i − 1
    g.edges.push_back({parent, i});
    senders[i].push_back(parent);
  }
  const int wanted = o.cross_edges >= 0 ? o.cross_edges : N / 16;
  // Receivers with room (in-degree 1: every follower but the root).
  std::vector<int> room;
  for (int i = 2; i <= N; ++i) room.push_back(i);
  for (int added = 0; added < wanted && !room.empty() && N >= 3;) {
    const int k = draw.Index(static_cast<int>(room.size()));
    const int i = room[k];
    room[k] = room.back();
    room.pop_back();
    for (int attempt = 0; attempt < 64; ++attempt) {
      const int j = 1 + draw.Index(N);
      if (j == i || HasEdge(senders, j, i)) continue;
      g.edges.push_back({j, i});
      senders[i].push_back(j);
      ++added;
      break;
    }
  }
  return g;
}

Graph Grid(const NetworkOptions& o) {
  const int N = o.followers;
  const int columns =
      o.grid_columns > 0 ? o.grid_columns : static_cast<int>(std::ceil(std::sqrt(double(N))));
  Graph g;
  for (int k = 0; k < N; ++k) {
    if ((k + 1) % columns != 0 && k + 1 < N) g.edges.push_back({k + 1, k + 2});  // right
    if (k + columns < N) g.edges.push_back({k + 1, k + columns + 1});            // down
  }
  return g;
}

Graph SmallWorld(const NetworkOptions& o, Draw& draw) {
  const int N = o.followers;
  const int k = o.small_world_k > 0 ? o.small_world_k : std::min(2, N - 1);
  Graph g;
  std::vector<std::vector<int>> senders(static_cast<std::size_t>(N) + 1);
  for (int i = 1; i <= N; ++i) {
    for (int d = 1; d <= k; ++d) senders[i].push_back(((i - 1 - d) % N + N) % N + 1);
  }
  for (int i = 1; i <= N; ++i) {
    for (int d = 1; d <= k; ++d) {
      int& sender = senders[i][d - 1];
      const bool chain = d == 1 && i >= 2;  // keeps the leader's spanning tree
      if (chain || !(draw.Unit() < o.rewire_probability)) continue;
      for (int attempt = 0; attempt < 64; ++attempt) {
        const int j = 1 + draw.Index(N);
        if (j == i || HasEdge(senders, j, i)) continue;
        sender = j;
        break;
      }
    }
    for (int j : senders[i]) g.edges.push_back({j, i});
  }
  return g;
}

FollowerModel MakePlant(Plant plant, Draw& draw) {
  FollowerModel f;
  if (plant == Plant::kSecondOrder) {
    const double delta = Round(draw.Uniform(-0.6, -0.1), 1e-3);  // the paper's δ_i
    f.A = (Eigen::MatrixXd(2, 2) << 0.0, 1.0, 0.0, delta).finished();
    f.B = (Eigen::MatrixXd(2, 1) << 0.0, 1.0).finished();
    f.C = (Eigen::MatrixXd(1, 2) << 1.0, 0.0).finished();
  } else {
    const double a0 = Round(draw.Uniform(0.05, 0.25), 1e-3);
    const double a1 = Round(draw.Uniform(1.1, 1.8), 1e-3);
    const double a2 = Round(draw.Uniform(0.2, 0.6), 1e-3);
    f.A = (Eigen::MatrixXd(3, 3) << 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -a0, -a1, -a2).finished();
    f.B = (Eigen::MatrixXd(3, 1) << 0.0, 0.0, 1.0).finished();
    f.C = Eigen::MatrixXd::Zero(1, 3);
    f.C(0, 0) = 1.0;
  }
  const Eigen::Index n = f.A.rows();
  f.Cm = f.C;
  f.F = (Eigen::MatrixXd(1, 2) << -1.0, 0.0).finished();  // e_i = y_i − v_1 (tracking)
  f.D = Eigen::MatrixXd::Zero(1, 1);
  f.E = Eigen::MatrixXd::Zero(n, 2);
  f.Dm = Eigen::MatrixXd::Zero(1, 1);
  f.Fm = Eigen::MatrixXd::Zero(1, 2);
  f.x0.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) f.x0(k) = Round(draw.Unit(), 1e-2);
  return f;
}

std::vector<std::complex<double>> Poles(const std::vector<double>& given,
                                        const std::vector<double>& defaults, Eigen::Index n,
                                        const char* what) {
  const std::vector<double>& poles = given.empty() ? defaults : given;
  Require(static_cast<Eigen::Index>(poles.size()) == n, what,
          "needs " + std::to_string(n) + " real poles for this plant (one per state), got " +
              std::to_string(poles.size()));
  std::vector<std::complex<double>> out;
  for (double p : poles) {
    Require(std::isfinite(p) && p < 0.0, what, "poles must be negative numbers");
    out.emplace_back(p, 0.0);
  }
  return out;
}

}  // namespace

const std::vector<std::string>& FamilyNames() {
  static const std::vector<std::string> names = {"chain", "ring", "tree", "grid", "small-world"};
  return names;
}

const std::vector<std::string>& PlantNames() {
  static const std::vector<std::string> names = {"second-order", "third-order"};
  return names;
}

Family ParseFamily(const std::string& name, const std::string& what) {
  const std::vector<std::string>& names = FamilyNames();
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (name == names[k]) return static_cast<Family>(k);
  }
  throw InputError(what, "unknown family '" + name + "' (one of " + JoinNames(names) + ")");
}

Plant ParsePlant(const std::string& name, const std::string& what) {
  const std::vector<std::string>& names = PlantNames();
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (name == names[k]) return static_cast<Plant>(k);
  }
  throw InputError(what, "unknown plant '" + name + "' (one of " + JoinNames(names) + ")");
}

const char* ToString(Family family) {
  return FamilyNames()[static_cast<std::size_t>(family)].c_str();
}
const char* ToString(Plant plant) { return PlantNames()[static_cast<std::size_t>(plant)].c_str(); }

Graph GenerateGraph(const NetworkOptions& o) {
  Require(o.followers >= 1, "followers", "must be at least 1");
  Require(o.cross_edges >= -1, "cross_edges", "must be >= 0 (or -1: N / 16)");
  Require(o.grid_columns >= 0, "grid_columns", "must be >= 0 (0: ceil(sqrt(N)))");
  Require(o.small_world_k >= 0, "small_world_k", "must be >= 1 (or 0: 2, or N - 1 if less)");
  // A value the family cannot use is an error, not silently clamped.
  if (o.family == Family::kSmallWorld)
    Require(o.small_world_k <= std::max(1, o.followers - 1), "small_world_k",
            "must be at most N - 1 = " + std::to_string(std::max(1, o.followers - 1)) +
                " (each follower hears k distinct predecessors)");
  if (o.family == Family::kGrid)
    Require(o.grid_columns <= o.followers, "grid_columns",
            "must be at most N = " + std::to_string(o.followers));
  Require(o.rewire_probability >= 0.0 && o.rewire_probability <= 1.0, "rewire_probability",
          "must lie in [0, 1]");
  Draw draw(o.seed);
  Graph g;
  switch (o.family) {
    case Family::kChain:
      g = Chain(o.followers, false);
      break;
    case Family::kRing:
      g = Chain(o.followers, true);
      break;
    case Family::kTree:
      g = Tree(o, draw);
      break;
    case Family::kGrid:
      g = Grid(o);
      break;
    case Family::kSmallWorld:
      g = SmallWorld(o, draw);
      break;
  }
  g.leader_to = {1};
  return g;
}

Problem GenerateProblem(const NetworkOptions& o) {
  Require(std::isfinite(o.T) && o.T > 0.0, "T", "must be a positive number of seconds");
  Require(std::isfinite(o.Ts) && o.Ts >= 0.0, "Ts", "must be >= 0 (0: equal to T)");
  Require(std::isfinite(o.horizon) && o.horizon > 0.0, "horizon", "must be > 0");
  Problem p;
  p.system.graph = GenerateGraph(o);
  p.system.leader.S = (Eigen::MatrixXd(2, 2) << 0.0, 1.0, -1.0, 0.0).finished();
  p.system.leader.v0 = (Eigen::VectorXd(2) << 0.9, -0.5).finished();
  const bool second = o.plant == Plant::kSecondOrder;
  const std::vector<double> K_default =
      second ? std::vector<double>{-2.0, -3.0} : std::vector<double>{-1.5, -2.0, -2.5};
  const std::vector<double> L_default =
      second ? std::vector<double>{-4.0, -5.0} : std::vector<double>{-2.0, -2.5, -3.0};
  const Eigen::Index n = second ? 2 : 3;
  const auto K_poles = Poles(o.K_poles, K_default, n, "K_poles");
  const auto L_poles = Poles(o.L_poles, L_default, n, "L_poles");
  Draw draw(o.seed ^ kPlantStream);
  p.design.T = o.T;
  p.simulation.horizon = o.horizon;
  p.system.followers.reserve(static_cast<std::size_t>(o.followers));
  p.design.followers.reserve(static_cast<std::size_t>(o.followers));
  for (int i = 0; i < o.followers; ++i) {
    FollowerModel f = MakePlant(o.plant, draw);
    FollowerDesign d;
    d.K = theory::GainFromPoles(f.A, f.B, K_poles);           // eq:12-2
    d.L = theory::ObserverGainFromPoles(f.A, f.Cm, L_poles);  // eq:11
    d.Ts = o.Ts > 0.0 ? o.Ts : o.T;
    p.system.followers.push_back(std::move(f));
    p.design.followers.push_back(std::move(d));
  }
  return p;
}

}  // namespace petune::generate
