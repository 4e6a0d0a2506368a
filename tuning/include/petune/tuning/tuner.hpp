// A complete tuning run: baseline, parameter space, simulation problem,
// method, journal (create or resume), best design, and the exports of
// `petune tune` (best.json, history.csv, report.md).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "petune/core/model.hpp"
#include "petune/objectives/metrics.hpp"
#include "petune/search/optimizer.hpp"
#include "petune/tuning/pareto.hpp"
#include "petune/tuning/spec.hpp"

namespace petune::tuning {

struct TuneOptions {
  int threads = 0;                     // <= 0: all cores
  std::string journal_path;            // "" = no journal (resume impossible)
  bool resume = false;                 // continue the journal at journal_path
  std::optional<std::uint64_t> seed;   // overrides the spec's seed
  std::optional<std::int64_t> budget;  // overrides the spec's budget (extends on resume)
  std::function<bool()> stop;          // polled before each evaluation batch
  std::function<void(const Progress&)> on_progress;  // after each evaluation
  // After each evaluation too (after on_progress), with the evaluation
  // itself (x in the space's internal coordinates; ParameterSpace::External).
  std::function<void(const EvaluationRecord&, const Progress&)> on_evaluation;
  // Called once the run is fully validated, just before its journal is
  // created or opened: nothing of a previous run may be removed before that
  // (petune tune clears a previous run's outputs here).
  std::function<void()> on_start;
  // Optional: when *cancel becomes true, the simulations in flight stop
  // within a fraction of a second and the run stops like `stop` (the batch
  // in flight is not journalled). The CLI passes its SIGINT/SIGTERM flag.
  // Up before the starting design's simulation has ended, that simulation
  // stops too and Tune throws petune::Cancelled: nothing was journalled,
  // no journal created, `on_start` not called.
  const std::atomic<bool>* cancel = nullptr;
  // A candidate is feasible when every normalised constraint g <= this: it
  // absorbs round-off such as the starting point's 1e-14 s convergence-time
  // difference from the baseline (T = θ T_max is the start's T to an ulp).
  double constraint_tolerance = 1e-12;
  // Optional: where the evaluations run (an MPI run, petune::mpi); null: the
  // thread pool of `threads`. Attached to the run's problem before the
  // journal opens; a process it makes a worker gets a summary with `served`.
  BatchBackend* backend = nullptr;

  bool IsValid(std::string* error) const;
};

enum class TuneStatus { kNotRun, kImproved, kNoImprovement, kInfeasible, kStopped };
// "not run", "improved", "no improvement", "infeasible", "stopped".
const char* TuneStatusName(TuneStatus status);

struct TuneSummary {
  TuneStatus status = TuneStatus::kNotRun;
  // This process only evaluated for another (TuneOptions::backend made it a
  // worker): nothing else is set, and it has no outputs to write.
  bool served = false;
  OptimizeSummary optimize;
  std::uint64_t seed = 0;
  std::int64_t budget = 0;          // the run's budget (TuneOptions::budget, else the spec's)
  objectives::Evaluation baseline;  // the starting design
  objectives::Evaluation best;      // the best evaluation's metrics
  Vector best_fitness, baseline_fitness;
  bool best_feasible = false;
  Problem start_problem, best_problem;
  std::vector<std::string> variable_names;
  Vector best_external;        // best x in the parameters' units
  std::vector<double> limits;  // resolved constraint limits
  // The stages of a run that has them (method front: its Pareto run's,
  // "tied", "search", "refine", "target"); empty otherwise.
  std::vector<ParetoStage> stages;
  // A run that ended without a feasible design: what its evaluations were
  // and what to try (InfeasibleHint); empty otherwise.
  std::string hint;
  // What the user should know of the best design, one line each
  // (TunedDesignWarnings): what `petune simulate best.json` and `check`
  // warn of, and a follower whose broadcasts the objective does not count.
  std::vector<std::string> warnings;
  std::string BriefReport() const;
};

// Why no evaluation of a finished run was feasible, from its statuses and
// its least infeasible design, and what to try (another family of method,
// bounds, a longer run): "" when the best design is feasible or the run was
// stopped. tune's stdout, report.md and summary.json ("hint") carry it.
std::string InfeasibleHint(const TuneSummary& summary, const TuningSpec& spec);

// The warnings of a run's best design (issue 27, item 3): the design's own
// (objectives::DesignWarnings over one simulation of best_problem: the RK4
// step, PETM-A thresholds decaying faster than the observer, thresholds
// below round-off) and, when the objective counts `messages` but not
// events, each follower without receivers whose PETM-A broadcasts rose
// (they cost no message, so the search spends them freely). Empty for a
// run without a best design; a design that cannot be simulated or
// certified adds nothing (its evaluation said why). `cancel` as in
// TuneOptions: once set, the simulation stops and nothing is added.
std::vector<std::string> TunedDesignWarnings(const TuneSummary& summary, const TuningSpec& spec,
                                             const std::atomic<bool>* cancel = nullptr);

// Runs the spec on `problem` (whose design is the starting design).
// Throws InputError for a bad spec / options / mismatched journal, Error when
// the journal cannot be written.
TuneSummary Tune(const Problem& problem, const TuningSpec& spec, const TuneOptions& options);

// Exports. best.json: a complete problem file (io::ProblemToJson) with the
// tuned design; `petune simulate` on it reproduces the reported metrics.
nlohmann::json BestProblemJson(const TuneSummary& summary);
void WriteHistoryCsv(const std::string& path, const TuneSummary& summary, const TuningSpec& spec);
std::string ReportMarkdown(const TuneSummary& summary, const TuningSpec& spec);
// summary.json (format "petune-tune-1"): status, method, seed, budget,
// evaluations, the objective (terms and text), constraints with their
// resolved limits, spec hash, best index / objective / feasibility, the baseline's and
// the best design's metrics, the starting problem. For scripts and `petune plot`.
nlohmann::json TuneSummaryJson(const TuneSummary& summary, const TuningSpec& spec);
}  // namespace petune::tuning
