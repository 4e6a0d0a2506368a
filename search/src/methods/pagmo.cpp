// tune's pagmo2 methods (CMA-ES, xNES, SaDE, generational PSO) through the
// shared pagmo adapter (pagmo_adapter.hpp): the objective plus failure × the
// normalised constraint violation (these algorithms take no constraints),
// every evaluation through the run's EvaluationLog. The first population is
// the starting point and points within ± initial_step of each range around
// it; the algorithms keep their state across generations (memory).
#include <algorithm>
#include <cmath>
#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/pso_gen.hpp>
#include <pagmo/algorithms/sade.hpp>
#include <pagmo/algorithms/xnes.hpp>
#include <pagmo/batch_evaluators/member_bfe.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <random>

#include "petune/core/errors.hpp"
#include "petune/search/internal/pagmo_udp.hpp"
#include "petune/search/internal/sampling.hpp"
#include "registry.hpp"

namespace petune::tuning::internal {
namespace {

pagmo::algorithm MakeAlgorithm(const MethodEntry& entry, double sigma0, unsigned seed) {
  switch (entry.pagmo) {
    case PagmoAlgorithm::kCmaes:
      return pagmo::algorithm(
          pagmo::cmaes(1u, -1, -1, -1, -1, sigma0, 1e-12, 1e-12, true, true, seed));
    case PagmoAlgorithm::kXnes:
      return pagmo::algorithm(pagmo::xnes(1u, -1, -1, -1, sigma0, 1e-12, 1e-12, true, true, seed));
    case PagmoAlgorithm::kSade:
      return pagmo::algorithm(pagmo::sade(1u, 2u, 1u, 1e-12, 1e-12, true, seed));
    case PagmoAlgorithm::kPso: {
      pagmo::pso_gen a(1u, 0.7298, 2.05, 2.05, 0.5, 5u, 2u, 4u, true, seed);
      a.set_bfe(pagmo::bfe{pagmo::member_bfe{}});
      return pagmo::algorithm(a);
    }
    case PagmoAlgorithm::kNone:
      break;
  }
  throw InputError("method.name", "unknown pagmo method '" + std::string(entry.name) + "'");
}

}  // namespace

std::string RunPagmoMethod(MethodRun& run) {
  EvaluationLog& log = run.log;
  const TuningProblem& problem = log.problem();
  const auto [lower, upper] = problem.get_bounds();
  const std::size_t dim = lower.size();
  // CMA-ES's default, 4 + 3 ln n, at least 8 (SaDE needs 7, PSO neighbours).
  const std::size_t pop_size =
      run.method.population > 0
          ? static_cast<std::size_t>(run.method.population)
          : std::max<std::size_t>(8, 4 + static_cast<std::size_t>(3 * std::log(dim + 1.0)));
  if (pop_size < 8) throw InputError("method.population", "pagmo methods need at least 8");
  const unsigned seed32 = static_cast<unsigned>(run.seed & 0xffffffffu);

  LogUdp udp;
  udp.log = &log;
  udp.rule.nobj = 1;
  udp.rule.tolerance = run.constraint_tolerance;
  udp.lower = lower;
  udp.upper = upper;
  const pagmo::problem prob(udp);

  std::mt19937_64 rng(run.seed);
  std::vector<Vector> xs{run.x0};
  while (xs.size() < pop_size)
    xs.push_back(Near(rng, run.x0, lower, upper, run.method.initial_step));
  const std::vector<const EvaluationRecord*> first = log.Evaluate(xs);
  if (first.size() < xs.size()) return "budget or stop";
  pagmo::population pop(prob, 0u, seed32);
  for (std::size_t k = 0; k < xs.size(); ++k) pop.push_back(xs[k], udp.rule.Objectives(first[k]));

  // CMA-ES / xNES work in the unit box's scale: sigma0 is initial_step.
  pagmo::algorithm algo = MakeAlgorithm(run.entry, run.method.initial_step, seed32);
  while (!log.StopRequested() && run.budget - log.size() >= static_cast<std::int64_t>(pop_size)) {
    const std::int64_t before = log.size();
    pop = algo.evolve(pop);
    // CMA-ES / xNES end a generation early once converged (ftol, xtol).
    if (log.size() == before) return "converged";
  }
  return log.StopRequested() ? "stopped" : "generations to the budget";
}

}  // namespace petune::tuning::internal
