// Private to petune::tuning: the search algorithms of petune pareto, each
// driving the run's EvaluationLog (docs/pareto.md). RunPareto sets up the
// context (scope, journal, archive) and harvests the log after every
// generation through `after_generation`.
#pragma once

#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "petune/search/optimizer.hpp"
#include "petune/tuning/pareto.hpp"
#include "petune/tuning/simulation_problem.hpp"

namespace petune::tuning::internal {

struct ParetoSearchContext;

// One row of the Pareto algorithm table (pareto.cpp).
struct ParetoAlgorithmEntry {
  std::string_view name;
  ParetoAlgorithm algorithm;
  std::string_view summary;
  void (*run)(ParetoSearchContext& context);
};

std::span<const ParetoAlgorithmEntry> ParetoAlgorithms();
const ParetoAlgorithmEntry* FindParetoAlgorithm(std::string_view name);

struct ParetoSearchContext {
  ParetoSearchContext(const ParetoSettings& settings_, const TuningSpec& spec_,
                      const SimulationProblem& problem_, EvaluationLog& log_,
                      const ParetoArchive& archive_)
      : settings(settings_), spec(spec_), problem(problem_), log(log_), archive(archive_) {}
  const ParetoSettings& settings;
  ParetoAlgorithm algorithm = ParetoAlgorithm::kNsga2;  // settings.algorithm's
  const TuningSpec& spec;
  const SimulationProblem& problem;
  EvaluationLog& log;
  const ParetoArchive& archive;
  std::vector<Vector> starts;  // the starting design, then the initial designs
  Vector baseline_objectives;  // the starting design's (the ε levels)
  double tolerance = 0.0;      // spec constraints
  // Evaluations of the tied stage (RunPagmoSearch) and the budget the
  // ε-sweep divides: from the run's planned budget (PlannedBudget), so that --resume with a
  // larger budget replays the run and extends it.
  std::int64_t tied_evaluations = 0;
  std::int64_t planned_budget = 0;
  // The search stage ends at this many evaluations (the refinement stage
  // takes the rest of the budget).
  std::int64_t search_until = 0;
  // The refinement stage ends here when a target stage follows (0: at
  // planned_budget).
  std::int64_t refine_until = 0;
  // The evaluations of `starts` (in order), as soon as they are known.
  std::function<void(const std::vector<const EvaluationRecord*>&)> on_starts;
  std::function<void()> after_generation;  // harvest the log into the archive
  std::vector<std::string>* notes = nullptr;
  std::vector<ParetoStage>* stages = nullptr;  // a stage that ends appends itself
};

// nsga2, moead, nspso (pagmo2), with the tied stage first when
// settings.tied_fraction > 0 and the space has per-follower parameters.
void RunPagmoSearch(ParetoSearchContext& context);

// Uniform random batches of `population` points (a baseline for comparisons).
void RunRandomSearch(ParetoSearchContext& context);

// The NLopt ε-constraint sweep.
void RunEpsilonSweep(ParetoSearchContext& context);

// The memetic refinement of the front after any search (pareto_refine.cpp).
void RunRefineStage(ParetoSearchContext& context);

// The target stage after it (ParetoSettings::target_fraction): local solves
// of the first objective under the target's limits (pareto_refine.cpp).
void RunTargetStage(ParetoSearchContext& context);

}  // namespace petune::tuning::internal
