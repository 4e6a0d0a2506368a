// petune pareto's pagmo2 algorithms (NSGA-II, MOEA/D, NSPSO) on the run's
// EvaluationLog, with an optional tied stage (docs/pareto.md): the first
// `tied_fraction` of the budget searches the space in which every
// per-follower parameter is one value shared by all followers (a much
// smaller space that holds the coordinated designs, e.g. all thresholds
// large: the low-communication end of the front); the rest searches the full
// space from a population seeded with the front found so far.
#include <algorithm>
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/moead.hpp>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/algorithms/nspso.hpp>
#include <pagmo/batch_evaluators/member_bfe.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/utils/genetic_operators.hpp>
#include <pagmo/utils/multi_objective.hpp>
#include <random>

#include "pareto_search.hpp"
#include "petune/core/errors.hpp"
#include "petune/search/internal/pagmo_udp.hpp"
#include "petune/search/internal/sampling.hpp"
#include "tied_space.hpp"

namespace petune::tuning::internal {
namespace {

pagmo::algorithm MakeAlgorithm(ParetoAlgorithm algorithm, const ParetoSettings& settings,
                               std::size_t dim, std::size_t nobj, unsigned seed) {
  const auto pop_size = static_cast<std::int64_t>(settings.population);
  if (algorithm == ParetoAlgorithm::kNsga2) {
    pagmo::nsga2 a(1u, settings.crossover, settings.eta_c, 1.0 / static_cast<double>(dim),
                   settings.eta_m, seed);
    a.set_bfe(pagmo::bfe{pagmo::member_bfe{}});
    return pagmo::algorithm(a);
  }
  if (algorithm == ParetoAlgorithm::kNspso) {
    pagmo::nspso a(1u, 0.6, 2.0, 2.0, 1.0, 0.5, 60u, "crowding distance", false, seed);
    a.set_bfe(pagmo::bfe{pagmo::member_bfe{}});
    return pagmo::algorithm(a);
  }
  const auto neighbours =
      static_cast<pagmo::population::size_type>(std::min<std::int64_t>(20, pop_size - 1));
  return pagmo::algorithm(pagmo::moead(1u, nobj == 2 ? "grid" : "low discrepancy", "tchebycheff",
                                       neighbours, 1.0, 0.5, 20., 0.9, 2u, true, seed));
}

// Ring migration between islands: the best tenth of each island (by
// non-dominated sorting and crowding) replaces the next island's worst.
void MigrateRing(std::vector<pagmo::population>& islands, std::size_t pop_size) {
  const std::size_t n = islands.size();
  const std::size_t m = std::max<std::size_t>(1, pop_size / 10);
  std::vector<std::vector<pagmo::vector_double::size_type>> order(n);
  for (std::size_t i = 0; i < n; ++i)
    order[i] = pagmo::select_best_N_mo(islands[i].get_f(), pop_size);
  // In place: only the worst m (m <= a tenth) of an island are replaced, so
  // the best m that the next island takes are still there.
  for (std::size_t i = 0; i < n; ++i) {
    const pagmo::population& from = islands[(i + n - 1) % n];
    const auto& best = order[(i + n - 1) % n];
    for (std::size_t k = 0; k < m; ++k)
      islands[i].set_xf(order[i][pop_size - 1 - k], from.get_x()[best[k]], from.get_f()[best[k]]);
  }
}

// Non-dominated rank and crowding of each member: binary tournaments
// prefer the lower rank, then the larger crowding (as pagmo2's NSGA-II).
struct Ranking {
  std::vector<pagmo::pop_size_t> rank;
  std::vector<double> crowding;
};

Ranking RankPopulation(const pagmo::population& pop) {
  Ranking r;
  const auto [fronts, dom_list, dom_count, rank] = pagmo::fast_non_dominated_sorting(pop.get_f());
  r.rank = rank;
  r.crowding.assign(pop.size(), 0.0);
  for (const auto& front : fronts) {
    if (front.size() < 3) {  // as pagmo2's NSGA-II: both ends of a front are infinite
      for (auto i : front) r.crowding[i] = std::numeric_limits<double>::infinity();
      continue;
    }
    std::vector<pagmo::vector_double> points;
    for (auto i : front) points.push_back(pop.get_f()[i]);
    const pagmo::vector_double d = pagmo::crowding_distance(points);
    for (std::size_t k = 0; k < front.size(); ++k) r.crowding[front[k]] = d[k];
  }
  return r;
}

// Steady-state NSGA-II on islands (ParetoSettings::evaluation
// "steady-state"): point k is island k mod I's offspring, bred from the
// island as it stood when the point was proposed (EvaluationLog::
// EvaluateSteady: `lag` points earlier), and joins it in hand-out order
// ((μ + 1) replacement: the member ranked last by non-dominated sorting and
// crowding leaves, possibly the offspring itself). A round is `population`
// points per island: the harvest (hypervolume) follows each, migration
// every `migration_interval` of them, as in the generational loop.
void EvolveSteady(ParetoSearchContext& c, const LogUdp& udp,
                  std::vector<pagmo::population>& islands, std::int64_t count, unsigned seed,
                  std::int64_t* generation) {
  const ParetoSettings& settings = c.settings;
  const std::size_t pop_size = static_cast<std::size_t>(settings.population);
  const std::size_t n_islands = islands.size();
  const std::size_t dim = udp.lower.size();
  const std::pair<pagmo::vector_double, pagmo::vector_double> bounds{udp.lower, udp.upper};
  const std::int64_t lag = settings.SteadyLag();
  const auto round = static_cast<std::int64_t>(pop_size * n_islands);
  pagmo::detail::random_engine_type engine(seed);
  std::vector<Ranking> rankings;
  for (const pagmo::population& p : islands) rankings.push_back(RankPopulation(p));
  std::deque<pagmo::vector_double> proposed;  // searched-space points not yet accepted

  // Binary tournament between two distinct members, as pagmo2's NSGA-II:
  // lower rank, then larger crowding, then a coin.
  auto tournament = [&](std::size_t island) {
    const Ranking& r = rankings[island];
    const std::size_t n = islands[island].size();
    const std::size_t a = std::uniform_int_distribution<std::size_t>(0, n - 1)(engine);
    const std::size_t b = (a + std::uniform_int_distribution<std::size_t>(1, n - 1)(engine)) % n;
    if (r.rank[a] != r.rank[b]) return r.rank[a] < r.rank[b] ? a : b;
    if (r.crowding[a] != r.crowding[b]) return r.crowding[a] > r.crowding[b] ? a : b;
    return std::uniform_real_distribution<double>(0.0, 1.0)(engine) < 0.5 ? a : b;
  };
  // SBX makes two children of a pair: the second is the island's next
  // proposal (NSGA-II uses both).
  std::vector<std::optional<pagmo::vector_double>> sibling(n_islands);
  auto propose = [&](std::int64_t k) {
    const std::size_t island = static_cast<std::size_t>(k) % n_islands;
    pagmo::vector_double child;
    if (sibling[island]) {
      child = std::move(*sibling[island]);
      sibling[island].reset();
    } else {
      const pagmo::population& pop = islands[island];
      const std::size_t a = tournament(island), b = tournament(island);
      auto children = pagmo::sbx_crossover(pop.get_x()[a], pop.get_x()[b], bounds, 0,
                                           settings.crossover, settings.eta_c, engine);
      child = std::move(children.first);
      sibling[island] = std::move(children.second);
    }
    pagmo::polynomial_mutation(child, bounds, 0, 1.0 / static_cast<double>(dim), settings.eta_m,
                               engine);
    proposed.push_back(child);
    return udp.ToFull(child);
  };
  std::int64_t accepted = 0;
  auto accept = [&](const EvaluationRecord& record) {
    const std::size_t island = static_cast<std::size_t>(accepted) % n_islands;
    pagmo::population& pop = islands[island];
    const pagmo::vector_double f = udp.rule.Objectives(&record);
    std::vector<pagmo::vector_double> fs = pop.get_f();
    fs.push_back(f);
    // The member that leaves: the one select_best_N_mo does not keep (the
    // offspring itself when it is ranked last).
    const std::vector<pagmo::vector_double::size_type> kept =
        pagmo::select_best_N_mo(fs, pop.size());
    std::vector<char> keep(fs.size(), 0);
    for (auto i : kept) keep[i] = 1;
    for (std::size_t i = 0; i < pop.size(); ++i)
      if (!keep[i]) {
        pop.set_xf(i, proposed.front(), f);
        break;
      }
    rankings[island] = RankPopulation(pop);
    proposed.pop_front();
    ++accepted;
    if (accepted % round == 0) {
      ++*generation;
      c.after_generation();
      if (n_islands > 1 && settings.migration_interval > 0 &&
          (accepted / round) % settings.migration_interval == 0) {
        MigrateRing(islands, pop_size);
        for (std::size_t i = 0; i < n_islands; ++i) rankings[i] = RankPopulation(islands[i]);
      }
    }
  };
  c.log.EvaluateSteady(count, lag, propose, accept);
  if (accepted % round != 0) c.after_generation();
}

}  // namespace

void RunPagmoSearch(ParetoSearchContext& c) {
  const ParetoSettings& settings = c.settings;
  const SimulationProblem& sp = c.problem;
  EvaluationLog& log = c.log;
  const std::size_t nobj = sp.get_nobj();
  const auto pop_size = static_cast<std::size_t>(settings.population);
  const unsigned seed32 = static_cast<unsigned>(c.spec.seed & 0xffffffffu);
  std::mt19937_64 rng(c.spec.seed);

  LogUdp full;
  full.log = &log;
  full.rule.nobj = nobj;
  full.rule.failure = c.spec.metrics.failure_value;
  full.rule.tolerance = c.tolerance;
  full.lower = sp.space().lower();
  full.upper = sp.space().upper();

  const TiedMap tied_map = TieFollowers(sp.space());
  const bool staged = c.tied_evaluations > 0 && tied_map.reduces();
  LogUdp tied = full;
  tied.tied = &tied_map;
  tied.lower = tied_map.lower();
  tied.upper = tied_map.upper();
  const LogUdp& first_udp = staged ? tied : full;

  // Initial population: the starting design, the initial designs, then
  // uniform points (of the tied space in the tied stage). A start enters the
  // tied population only when it is a tied point itself.
  std::vector<Vector> xs = c.starts;  // full space
  if (xs.size() > pop_size) {
    if (c.notes != nullptr)
      c.notes->push_back("only the first " + std::to_string(pop_size - 1) +
                         " initial designs fit the population");
    xs.resize(pop_size);
  }
  const std::size_t nstarts = xs.size();
  std::vector<Vector> members;         // the population's coordinates (searched space)
  std::vector<std::size_t> member_of;  // index into xs
  for (std::size_t k = 0; k < nstarts; ++k) {
    if (!staged) {
      members.push_back(xs[k]);
      member_of.push_back(k);
    } else {
      const Vector t = tied_map.Project(xs[k]);
      if (tied_map.Expand(t) == xs[k]) {
        members.push_back(t);
        member_of.push_back(k);
      }
    }
  }
  // Half of the rest near the starting design (most random designs of a
  // large space are out of scope: a population of them alone has nothing
  // to select from), half uniform.
  const Vector centre = staged ? tied_map.Project(xs.front()) : xs.front();
  // With initial_samples > 1, that many populations' worth of points are
  // sampled and the best population of them (non-dominated sorting, crowding)
  // starts the search: a wider look at the space before the search commits to
  // a basin.
  const std::size_t sampled = pop_size * static_cast<std::size_t>(settings.initial_samples);
  const std::size_t near_start =
      members.size() + (settings.initial_spread > 0 ? (sampled - members.size()) / 2 : 0);
  while (members.size() < sampled) {
    members.push_back(members.size() < near_start ? Near(rng, centre, first_udp.lower,
                                                         first_udp.upper, settings.initial_spread)
                                                  : Uniform(rng, first_udp.lower, first_udp.upper));
    member_of.push_back(xs.size());
    xs.push_back(first_udp.ToFull(members.back()));
  }
  const std::vector<const EvaluationRecord*> first = log.Evaluate(xs);
  if (c.on_starts) {
    std::vector<const EvaluationRecord*> s(first.begin(),
                                           first.begin() + std::min(first.size(), nstarts));
    c.on_starts(s);
  }
  c.after_generation();
  if (first.size() < xs.size()) return;  // budget or stop

  const pagmo::problem first_problem(first_udp);
  pagmo::population pop(first_problem, 0u, seed32);
  if (members.size() <= pop_size) {
    for (std::size_t k = 0; k < members.size(); ++k)
      pop.push_back(members[k], first_udp.rule.Objectives(first[member_of[k]]));
  } else {
    std::vector<pagmo::vector_double> fs;
    for (std::size_t k = 0; k < members.size(); ++k)
      fs.push_back(first_udp.rule.Objectives(first[member_of[k]]));
    for (auto k : pagmo::select_best_N_mo(fs, pop_size)) pop.push_back(members[k], fs[k]);
  }

  // Evolves populations side by side (one, or the tied stage's islands:
  // pagmo2's archipelago in lock-step on the one thread pool) until
  // `until` evaluations, migrating between islands.
  std::int64_t generation = 0;
  const bool steady = settings.evaluation == "steady-state";
  // Steady-state: `udp` is the stage's space, `stage_seed` its breeding
  // engine's seed.
  auto evolve = [&](std::vector<pagmo::algorithm>& algos, std::vector<pagmo::population>& islands,
                    std::int64_t until, const LogUdp& udp, unsigned stage_seed) {
    const auto batch = static_cast<std::int64_t>(pop_size * islands.size());
    if (steady) {
      std::int64_t count = std::min(until, c.spec.budget) - log.size();
      if (settings.generations > 0)
        count = std::min(count, (settings.generations - generation) * batch);
      EvolveSteady(c, udp, islands, count, stage_seed, &generation);
      return;
    }
    for (std::int64_t round = 1;
         !log.StopRequested() && log.size() < until && c.spec.budget - log.size() >= batch &&
         (settings.generations == 0 || generation < settings.generations);
         ++round) {
      for (std::size_t i = 0; i < islands.size(); ++i) islands[i] = algos[i].evolve(islands[i]);
      ++generation;
      c.after_generation();
      if (islands.size() > 1 && settings.migration_interval > 0 &&
          round % settings.migration_interval == 0)
        MigrateRing(islands, pop_size);
    }
  };

  if (staged) {
    // The first island is the population above; the others (islands > 1)
    // are sampled like it, half near the start and half anywhere, so that
    // the tied stage explores several basins instead of one.
    std::vector<pagmo::population> islands{pop};
    std::vector<pagmo::algorithm> algos{
        MakeAlgorithm(c.algorithm, settings, tied_map.tied_dimension(), nobj, seed32)};
    for (unsigned i = 1; i < static_cast<unsigned>(settings.islands); ++i) {
      std::vector<Vector> ts, ys;
      const std::size_t near = settings.initial_spread > 0 ? pop_size / 2 : 0;
      while (ts.size() < pop_size) {
        ts.push_back(ts.size() < near ? Near(rng, centre, first_udp.lower, first_udp.upper,
                                             settings.initial_spread)
                                      : Uniform(rng, first_udp.lower, first_udp.upper));
        ys.push_back(first_udp.ToFull(ts.back()));
      }
      const std::vector<const EvaluationRecord*> r = log.Evaluate(ys);
      c.after_generation();
      if (r.size() < ys.size()) return;
      pagmo::population p(first_problem, 0u, seed32 + i);
      for (std::size_t k = 0; k < ts.size(); ++k)
        p.push_back(ts[k], first_udp.rule.Objectives(r[k]));
      islands.push_back(std::move(p));
      algos.push_back(MakeAlgorithm(c.algorithm, settings, tied_map.tied_dimension(), nobj,
                                    seed32 + 7919u * i));
    }
    evolve(algos, islands, c.tied_evaluations, tied, seed32 + 104729u);
    if (c.stages != nullptr) c.stages->push_back({"tied", 0, log.size()});
    // The islands' members together: the tied stage's population.
    pop = std::move(islands.front());
    for (std::size_t i = 1; i < islands.size(); ++i)
      for (std::size_t k = 0; k < islands[i].size(); ++k)
        pop.push_back(islands[i].get_x()[k], islands[i].get_f()[k]);
  }
  if (staged) {
    // The full-space population: the front so far (evenly spread along it
    // when larger than the population), then the tied population's best.
    const pagmo::problem full_problem(full);
    pagmo::population next(full_problem, 0u, seed32 + 1u);
    const std::vector<ParetoPoint> front = c.archive.Front();
    const std::size_t take = std::min(front.size(), pop_size);
    std::vector<Vector> chosen;
    for (std::size_t k = 0; k < take; ++k) {
      const std::size_t i = take == 1 ? 0 : k * (front.size() - 1) / (take - 1);
      const EvaluationRecord& r = log.records()[static_cast<std::size_t>(front[i].id)];
      if (std::find(chosen.begin(), chosen.end(), r.x) != chosen.end()) continue;
      chosen.push_back(r.x);
      next.push_back(r.x, full.rule.Objectives(&r));
    }
    const std::vector<pagmo::vector_double::size_type> best =
        pagmo::select_best_N_mo(pop.get_f(), pop.size());
    for (auto i : best) {
      if (next.size() >= pop_size) break;
      const Vector x = tied_map.Expand(pop.get_x()[i]);
      if (std::find(chosen.begin(), chosen.end(), x) != chosen.end()) continue;
      chosen.push_back(x);
      next.push_back(x, pop.get_f()[i]);
    }
    // Short of distinct points: uniform ones.
    std::vector<Vector> fill;
    while (next.size() + fill.size() < pop_size)
      fill.push_back(Uniform(rng, full.lower, full.upper));
    const std::vector<const EvaluationRecord*> filled = log.Evaluate(fill);
    if (filled.size() < fill.size()) return;
    for (std::size_t k = 0; k < fill.size(); ++k)
      next.push_back(fill[k], full.rule.Objectives(filled[k]));
    pop = std::move(next);
  }
  std::vector<pagmo::algorithm> algos{
      MakeAlgorithm(c.algorithm, settings, full.lower.size(), nobj, seed32)};
  std::vector<pagmo::population> islands{std::move(pop)};
  evolve(algos, islands, c.search_until, full, seed32 + 2u * 104729u);
}

}  // namespace petune::tuning::internal
