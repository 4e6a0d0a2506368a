// petune pareto's refinement stage (docs/pareto.md, "Refinement"): after the
// search, local solves from points spread along the front, each minimising
// one objective with the others no worse than the point's (an ε-constraint
// subproblem at the point), four at a time as one batch (RunLocalSolves).
// Every point they evaluate goes through the run's log, so it is journalled
// and enters the archive like any other.
#include <algorithm>
#include <cmath>
#include <set>

#include "pareto_search.hpp"
#include "petune/search/local_solves.hpp"

namespace petune::tuning::internal {

namespace {

// A round's solves with the stage's local method and step, four at a time as
// one batch, then the log harvested into the archive.
void RunStageSolves(ParetoSearchContext& c, const std::vector<LocalSolve>& solves) {
  LocalSolveOptions options;
  options.method = c.settings.refine_method;
  options.initial_step = c.settings.refine_step;
  options.parallel = 4;
  RunLocalSolves(c.log, solves, options);
  c.after_generation();
}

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
  RunStageSolves(c, solves);
}

// One round of the target stage: solves from the front points nearest the
// target's limits that no earlier round started from, sharing `budget`.
// Returns the number of solves started.
std::size_t TargetRound(ParetoSearchContext& c, std::int64_t budget,
                        std::set<std::int64_t>& started) {
  const std::size_t nobj = c.problem.get_nobj();
  const Vector& target = c.settings.target;
  // How far a point is from the target's limits (relative, the worst of them):
  // the point meeting the limits with the fewest of the first objective is
  // the one closest to them from below, its neighbours beyond them are where
  // a solve may cross back.
  const auto distance = [&](const Vector& f) {
    double d = 0.0;
    for (std::size_t k = 1; k < nobj && k < target.size(); ++k)
      if (!std::isnan(target[k]))
        d = std::max(d, std::abs(f[k] - target[k]) / std::max(std::abs(target[k]), 1e-300));
    return d;
  };
  std::vector<std::pair<double, const ParetoPoint*>> candidates;
  const std::vector<ParetoPoint>& front = c.archive.Front();
  for (const ParetoPoint& p : front)
    if (started.count(p.id) == 0) candidates.push_back({distance(p.objectives), &p});
  if (candidates.empty()) return 0;
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  candidates.resize(
      std::min(candidates.size(), static_cast<std::size_t>(c.settings.target_points)));
  const std::int64_t left = std::min(budget, c.spec.budget - c.log.size());
  const std::int64_t per =
      std::max<std::int64_t>(left / static_cast<std::int64_t>(candidates.size()), 5);
  std::size_t limited = 0;
  for (std::size_t k = 1; k < nobj && k < target.size(); ++k) limited += !std::isnan(target[k]);
  std::vector<LocalSolve> solves;
  for (const auto& [d, p] : candidates) {
    started.insert(p->id);
    const EvaluationRecord& start = c.log.records()[static_cast<std::size_t>(p->id)];
    LocalSolve s;
    s.start = start.x;
    s.start_record = &start;
    s.budget = per;
    s.constraints = limited + c.problem.get_nic();
    s.view = [target, nobj](const EvaluationRecord& r) {
      const Vector& f = r.detail.fitness;
      Vector v{f[0]};
      for (std::size_t k = 1; k < nobj && k < target.size(); ++k)
        if (!std::isnan(target[k]))
          v.push_back((f[k] - target[k]) / std::max(std::abs(target[k]), 1e-300));
      v.insert(v.end(), f.begin() + static_cast<std::ptrdiff_t>(nobj), f.end());
      return v;
    };
    solves.push_back(std::move(s));
  }
  RunStageSolves(c, solves);
  return solves.size();
}

}  // namespace

void RunTargetStage(ParetoSearchContext& c) {
  // As the refinement stage: rounds sharing what the planned budget leaves,
  // then, with a larger budget (--resume --budget), rounds on the rest.
  std::set<std::int64_t> started;
  const int rounds = c.settings.target_rounds;
  const auto running = [&] { return !c.log.Exhausted() && !c.log.StopRequested(); };
  for (int r = 0; r < rounds && running() && c.log.size() < c.planned_budget; ++r)
    if (TargetRound(c, (c.planned_budget - c.log.size()) / (rounds - r), started) == 0) return;
  while (running())
    if (TargetRound(c, c.spec.budget - c.log.size(), started) == 0) break;
}

void RunRefineStage(ParetoSearchContext& c) {
  // Rounds, each from the front the previous one left, sharing what the
  // planned budget leaves (the spec's own, so that a run extended with
  // --resume --budget replays them); then, with a larger budget, further
  // rounds on the rest (unless a target stage follows: it takes the rest).
  const int rounds = c.settings.refine_rounds;
  const std::int64_t until = c.refine_until > 0 ? c.refine_until : c.planned_budget;
  const auto running = [&] { return !c.log.Exhausted() && !c.log.StopRequested(); };
  for (int r = 0; r < rounds && running() && c.log.size() < until; ++r)
    RefineRound(c, (until - c.log.size()) / (rounds - r));
  if (c.settings.target_fraction > 0) return;
  while (running()) {
    const std::int64_t before = c.log.size();
    RefineRound(c, c.spec.budget - c.log.size());
    if (c.log.size() == before) break;  // nothing left to refine from
  }
}

}  // namespace petune::tuning::internal
