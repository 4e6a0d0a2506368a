// petune pareto's random algorithm: the starts, then uniform batches of one
// population each, on the run's EvaluationLog (the baseline every method
// must beat; needs no backend).
#include <algorithm>
#include <random>

#include "pareto_search.hpp"
#include "petune/search/internal/sampling.hpp"

namespace petune::tuning::internal {

void RunRandomSearch(ParetoSearchContext& c) {
  // The baseline every method must beat: the starts, then uniform batches.
  std::mt19937_64 rng(c.spec.seed);
  const Vector& lower = c.problem.space().lower();
  const Vector& upper = c.problem.space().upper();
  std::vector<Vector> xs = c.starts;
  bool first = true;
  while (!c.log.Exhausted() && !c.log.StopRequested() && c.log.size() < c.search_until) {
    while (xs.size() < static_cast<std::size_t>(c.settings.population))
      xs.push_back(Uniform(rng, lower, upper));
    const std::vector<const EvaluationRecord*> r = c.log.Evaluate(xs);
    if (first && c.on_starts)
      c.on_starts({r.begin(), r.begin() + std::min(r.size(), c.starts.size())});
    first = false;
    c.after_generation();
    if (r.size() < xs.size()) break;
    xs.clear();
  }
}

}  // namespace petune::tuning::internal
