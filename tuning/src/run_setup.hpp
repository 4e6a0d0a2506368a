// Private to petune::tuning: what Tune and RunPareto both do before they
// search (their options' shared checks, the --seed override).
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "petune/core/errors.hpp"
#include "petune/core/simulator.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/objectives/metrics.hpp"
#include "petune/search/evaluator.hpp"
#include "petune/search/internal/journal.hpp"
#include "petune/search/optimizer.hpp"
#include "petune/tuning/simulation_problem.hpp"
#include "petune/tuning/spec.hpp"

namespace petune::tuning::internal {

// The checks TuneOptions::IsValid and ParetoOptions::IsValid share.
inline bool ValidRunOptions(double constraint_tolerance, bool resume,
                            const std::string& journal_path, std::string* error) {
  if (!(constraint_tolerance >= 0)) {
    *error = "constraint_tolerance must be >= 0";
    return false;
  }
  if (resume && journal_path.empty()) {
    *error = "resume needs a journal path";
    return false;
  }
  return true;
}

// The spec with `seed` (when given) as its seed; the scenario seed follows it
// when the spec left the two equal.
inline TuningSpec WithSeed(TuningSpec spec, const std::optional<std::uint64_t>& seed) {
  if (seed) {
    if (spec.scenarios.seed == spec.seed) spec.scenarios.seed = *seed;
    spec.seed = *seed;
  }
  return spec;
}

// The spec with `budget` (when given) as its budget (--budget).
inline TuningSpec WithBudget(TuningSpec spec, const std::optional<std::int64_t>& budget) {
  if (budget) spec.budget = *budget;
  return spec;
}

// A journal's stored problem in this version's complete form: a journal
// written before a parameter existed (simulation.memory_limit, ...) holds
// no value for it, which means the default it has now. Anything that does
// not parse stays as stored (and so differs).
inline nlohmann::json NormaliseStoredMeta(const std::string& key, const nlohmann::json& stored) {
  if (key != "problem") return stored;
  try {
    return io::ProblemToJson(io::ParseProblem(stored));
  } catch (const std::exception&) {
    return stored;
  }
}

// What every search run shares after its problem is built: the journal
// (created, or opened to resume with its replay), the thread pool and the
// evaluation log's options. The journal's identity (`meta`) holds the spec
// without its budget (JournalSpec), so --resume --budget N extends a run.
struct RunResources {
  RunResources(const std::string& journal_path, bool resume, const nlohmann::json& meta,
               int threads, const TuningSpec& spec, std::function<bool()> stop,
               double constraint_tolerance, const std::function<void()>& on_start = {},
               BatchBackend* backend = nullptr)
      : pool(threads) {
    // Everything that can fail on bad input has been checked (the pool too):
    // only now may a previous run's outputs go.
    if (!journal_path.empty() && !resume) Journal::RequireJournalPath(journal_path);
    if (on_start) on_start();
    if (!journal_path.empty())
      journal = Journal::ForRun(journal_path, resume, meta, &options.replay, NormaliseStoredMeta);
    options.budget = spec.budget;
    options.seed = spec.seed;
    options.pool = &pool;
    options.backend = backend;
    options.journal = journal.get();
    options.stop = std::move(stop);
    options.constraint_tolerance = constraint_tolerance;
  }
  ThreadPool pool;
  std::unique_ptr<Journal> journal;
  OptimizeOptions options;
};

// The budget a run's stages are planned for (the tied stage, the
// refinement, AUGLAG's local budget, ...): the one it was started with
// (--budget, else the spec's), kept in its journal, so that --resume
// --budget N extends a run without re-planning what it already did, while a
// fresh run of --budget N plans for N. A journal written before the key
// existed planned for the spec's budget (`legacy`).
inline std::int64_t PlannedBudget(Journal* journal, bool resume, std::int64_t fresh,
                                  std::int64_t legacy) {
  constexpr const char* kKey = "planned_budget";
  if (journal == nullptr) return fresh;
  if (!resume) {
    journal->SetMeta(kKey, fresh);
    return fresh;
  }
  const nlohmann::json meta = journal->meta();
  const auto it = meta.find(kKey);
  return it != meta.end() && it->is_number_integer() && it->get<std::int64_t>() > 0
             ? it->get<std::int64_t>()
             : legacy;
}

// The starting design's evaluation, the first step of every search run:
// the spec's own invariants first (a hand-built spec has not been through
// ParseTuningSpec), then the two checks that need the start:
// - an evaluation simulates every scenario (scenarios.count, plus the
//   nominal one), so its work, the start's RK4 steps times the simulations,
//   must stay within simulation.step_limit like one simulation's: a spec
//   with 100 000 scenarios is refused before anything runs (WorkLimitError,
//   naming scenarios.count);
// - a constraint written `metric <= baseline` needs a start that works: a
//   failed evaluation's metrics are placeholders (the failure value), which
//   would make the limit vacuous and every design "feasible" (InputError
//   naming the constraint and why the start failed).
//
// The start is simulated under the run's cancel flag (Ctrl-C during a long
// first simulation stops it: petune::Cancelled, nothing touched yet).
inline objectives::Evaluation EvaluateStart(const Problem& problem, const TuningSpec& spec,
                                            const std::atomic<bool>* cancel) {
  std::string error;
  if (!spec.IsValid(&error)) throw InputError("spec", error);
  // One simulation's own limit first: a horizon of 1e300 or T = 1e-300 is
  // that field's fault, named as `simulate` names it (issue 31, item 13: it
  // blamed scenarios.count, with a count overflowed to -2^63).
  CheckWorkLimit(problem);
  // And its memory (a run that records nothing: what every evaluation
  // needs; an evaluation's simulations run one after the other).
  RunOptions records_nothing;
  records_nothing.record_trajectories = false;
  records_nothing.record_event_times = false;
  CheckMemoryLimit(problem, records_nothing);
  const double simulations = std::max(1.0, static_cast<double>(spec.scenarios.count) +
                                               (spec.scenarios.include_nominal ? 1.0 : 0.0));
  const double per_simulation = EstimateWork(problem).rk4_steps;
  const auto count = [](double x) { return FormatWorkCount(x); };
  if (per_simulation * simulations > problem.simulation.step_limit)
    throw WorkLimitError(
        "scenarios.count",
        "an evaluation would need about " + count(per_simulation * simulations) + " RK4 steps (" +
            count(simulations) + " simulations of " + count(per_simulation) +
            "), above simulation.step_limit = " + count(problem.simulation.step_limit) +
            "; use fewer scenarios or raise the limit (--set step_limit=N)");
  objectives::Evaluation start = EvaluateBaseline(problem, spec, cancel);
  if (start.status == objectives::EvaluationStatus::kOk) return start;
  const auto& constraints = spec.objective.constraints;
  for (std::size_t k = 0; k < constraints.size(); ++k)
    if (constraints[k].baseline)
      throw InputError(
          "objective.constraints[" + std::to_string(k) + "]",
          "'" + constraints[k].text + "' needs the starting design's value, but " +
              "the starting design fails (" + objectives::EvaluationStatusName(start.status) +
              (start.reason.empty() ? "" : ": " + start.reason) +
              "); give a number instead of \"baseline\", or start from a " + "design that works");
  return start;
}

// The spec as the journal's identity knows it: without its budget.
inline nlohmann::json JournalSpec(const TuningSpec& spec) {
  nlohmann::json j = spec.source;
  if (j.is_object()) j.erase("budget");
  return j;
}

}  // namespace petune::tuning::internal
