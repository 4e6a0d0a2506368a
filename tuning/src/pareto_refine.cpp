// petune pareto's refinement stage (docs/pareto.md, "Refinement"): after the
// search, local solves from points spread along the front, each minimising
// one objective with the others no worse than the point's (an ε-constraint
// subproblem at the point), four at a time as one batch (RunLocalSolves).
// Every point they evaluate goes through the run's log, so it is journalled
// and enters the archive like any other.
#include <algorithm>
#include <cmath>

#include "pareto_search.hpp"
#include "petune/search/local_solves.hpp"

namespace petune::tuning::internal {

namespace {

// One round: solves from points spread along the current front, sharing
// `budget` evaluations.
void RefineRound(ParetoSearchContext& c, std::int64_t budget) {
  const std::size_t nobj = c.problem.get_nobj();
  const Vector& limits = c.problem.scope().objective_limits;
  std::vector<ParetoPoint> front;
  for (const ParetoPoint& p : c.archive.Front()) {
    bool inside = true;
    for (std::size_t k = 0; k < limits.size() && k < nobj; ++k)
      inside = inside && p.objectives[k] < limits[k];
    if (inside) front.push_back(p);
  }
  if (front.empty()) return;
  // Points evenly spread along the front (sorted by the first objective).
  const std::size_t count =
      std::min(front.size(), static_cast<std::size_t>(c.settings.refine_points));
  std::vector<std::size_t> chosen;
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t i = count == 1 ? 0 : k * (front.size() - 1) / (count - 1);
    if (chosen.empty() || chosen.back() != i) chosen.push_back(i);
  }
  const std::int64_t left = std::min(budget, c.spec.budget - c.log.size());
  const auto solves_count = static_cast<std::int64_t>(chosen.size() * nobj);
  const std::int64_t per = std::max<std::int64_t>(left / solves_count, 5);
  std::vector<LocalSolve> solves;
  for (std::size_t i : chosen) {
    const Vector bound = front[i].objectives;
    const EvaluationRecord& start = c.log.records()[static_cast<std::size_t>(front[i].id)];
    for (std::size_t o = 0; o < nobj; ++o) {
      LocalSolve s;
      s.start = start.x;
      s.start_record = &start;
      s.budget = per;
      s.constraints = nobj - 1 + c.problem.get_nic();
      s.view = [bound, o, nobj](const EvaluationRecord& r) {
        const Vector& f = r.detail.fitness;
        Vector v{f[o]};
        for (std::size_t k = 0; k < nobj; ++k) {
          if (k == o) continue;
          const double scale = std::abs(bound[k]) > 0 ? std::abs(bound[k]) : 1.0;
          v.push_back((f[k] - bound[k]) / scale);
        }
        v.insert(v.end(), f.begin() + static_cast<std::ptrdiff_t>(nobj), f.end());
        return v;
      };
      solves.push_back(std::move(s));
    }
  }
  LocalSolveOptions options;
  options.method = c.settings.refine_method;
  options.initial_step = c.settings.refine_step;
  options.parallel = 4;
  RunLocalSolves(c.log, solves, options);
  c.after_generation();
}

}  // namespace

void RunRefineStage(ParetoSearchContext& c) {
  // Rounds, each from the front the previous one left, sharing what the
  // planned budget leaves (the spec's own, so that a run extended with
  // --resume --budget replays them); then, with a larger budget, further
  // rounds on the rest.
  const int rounds = c.settings.refine_rounds;
  const auto running = [&] { return !c.log.Exhausted() && !c.log.StopRequested(); };
  for (int r = 0; r < rounds && running() && c.log.size() < c.planned_budget; ++r)
    RefineRound(c, (c.planned_budget - c.log.size()) / (rounds - r));
  while (running()) {
    const std::int64_t before = c.log.size();
    RefineRound(c, c.spec.budget - c.log.size());
    if (c.log.size() == before) break;  // nothing left to refine from
  }
}

}  // namespace petune::tuning::internal
