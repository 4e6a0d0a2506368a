// Multi-objective search (petune pareto, docs/pareto.md): a Pareto archive
// over every evaluation, pagmo2's multi-objective algorithms (NSGA-II,
// MOEA/D, NSPSO) and an NLopt ε-constraint sweep driving the batch
// evaluator through the EvaluationLog (budget, stop, journal, replay), the
// hypervolume after every generation and a knee point.
//
// The objectives are the metrics listed in the spec's objective.minimize
// array (2 or 3); only certified, converged evaluations that satisfy the
// spec's constraints enter the archive.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "petune/core/model.hpp"
#include "petune/objectives/metrics.hpp"
#include "petune/search/optimizer.hpp"
#include "petune/search/pareto_archive.hpp"
#include "petune/tuning/spec.hpp"

namespace petune::tuning {

// One stage of a run: "tied" (the tied space), "search" (the algorithm in
// the full space), "refine" (the refinement stage), "target" (the target
// stage), evaluations [first, end).
struct ParetoStage {
  std::string name;
  std::int64_t first = 0, end = 0;
};

// "tied 0–6400; search 6400–11200; refine 11200–16000": the stages with
// their evaluations, `dash` between the bounds.
std::string StagesText(const std::vector<ParetoStage>& stages, std::string_view dash = "–");

// "asynchronous (steady-state, lag 40): …" for a steady-state run (lag > 0),
// "" for a generational one.
std::string EvaluationText(int lag);

// The "pareto" section of a spec.
struct ParetoSettings {
  // "nsga2", "moead", "nspso" (pagmo2), "epsilon" (NLopt ε-constraint sweep) or
  // "random" (uniform batches, a baseline).
  std::string algorithm = "nsga2";
  int population = 32;                   // pagmo algorithms; nsga2: a multiple of 4, >= 8
  int generations = 0;                   // 0: as many as the budget allows
  Vector reference;                      // hypervolume reference point; empty: the default rule
  int epsilon_steps = 8;                 // epsilon: levels of the second objective
  std::string epsilon_method = "sbplx";  // epsilon: the NLopt local method
  // pagmo algorithms: the share of the budget spent first in the tied space
  // (every per-follower parameter one shared value; docs/pareto.md); 0: off.
  double tied_fraction = 0.4;
  // pagmo algorithms, tied stage: populations evolved side by side (pagmo's
  // archipelago), the best `population`/10 of each replacing the next one's
  // worst every `migration_interval` generations (0: never).
  int islands = 1;
  // pagmo algorithms: the first population is the best `population` of
  // initial_samples × population sampled points (1: all of them).
  int initial_samples = 1;
  int migration_interval = 10;
  // pagmo algorithms: half of the initial population's random points lie
  // within ± this fraction of each range around the starting design, half
  // anywhere in the bounds; 0: all anywhere.
  double initial_spread = 0.2;
  // nsga2: crossover probability and the SBX / polynomial-mutation
  // distribution indices (mutation probability 1 / dimension).
  double crossover = 0.95, eta_c = 10.0, eta_m = 50.0;
  // With a reference point: designs outside its box are out of scope (never
  // on the front; the search sees each where what its simulation knew puts
  // it, beyond the box in at least one objective: PlaceOutOfScope), and
  // with `prune` their simulations stop as soon as that is certain.
  bool scope = true;
  bool prune = true;
  // The scope's box is the reference point times this factor per objective
  // (>= 1): a margin beyond the reference lets the search approach the box
  // from outside.
  double scope_factor = 1.0;
  // The share of the budget spent last refining the front (memetic stage,
  // docs/pareto.md): from `refine_points` front points spread along it, one
  // local solve per objective, minimising it with the others no worse than
  // the point's, `refine_method` with initial step `refine_step`, four
  // solves at a time as one batch. 0: off.
  double refine_fraction = 0.0;
  int refine_points = 16;
  int refine_rounds = 1;  // each from the front the previous one left
  std::string refine_method = "cobyla";
  double refine_step = 0.05;
  // The share of the budget spent last on one target (docs/pareto.md,
  // "Target"): local solves minimising the first objective with every other
  // objective k at most target[k] (NaN: free), from the `target_points`
  // front points nearest those limits, `target_rounds` rounds each from the
  // points the previous one left (refine_method, refine_step). petune tune's
  // `front` method is this stage at its constraint. 0: off.
  double target_fraction = 0.0;
  Vector target;
  int target_points = 8;
  int target_rounds = 2;
  // nsga2: how the tied and search stages evaluate (docs/pareto.md,
  // "Asynchronous evaluation"). "generational": a generation of
  // `population` points at a time, each waiting for its slowest evaluation
  // (pagmo2's NSGA-II). "steady-state": a worker that is free takes the next
  // point at once; each point is one offspring bred (binary tournament, SBX,
  // polynomial mutation) from the population as it stood `lag` points
  // before it, and joins it in hand-out order, the population's worst
  // member leaving. The run depends on the seed and `lag` alone, not on the
  // thread or rank count; up to `lag` evaluations run at once.
  std::string evaluation = "generational";
  int lag = 0;  // steady-state: 0 means `population`
  // The lag a steady-state run uses (`lag`, or `population` for 0).
  int SteadyLag() const { return lag > 0 ? lag : population; }
  bool IsValid(std::string* error) const;
};

// Parses spec.pareto (null: defaults). Throws InputError naming the field.
ParetoSettings ParseParetoSettings(const nlohmann::json& section, std::size_t nobj);

// The algorithms of petune pareto (ParetoSettings::algorithm), one table
// (pareto.cpp): name, enum, summary and the search that runs it.
enum class ParetoAlgorithm { kNsga2, kMoead, kNspso, kEpsilon, kRandom };
// False for a name that is no algorithm (then *algorithm is unchanged).
bool StringToParetoAlgorithm(std::string_view name, ParetoAlgorithm* algorithm);
const char* ParetoAlgorithmToString(ParetoAlgorithm algorithm);
// The names, in table order.
const std::vector<std::string>& ParetoAlgorithmNames();

struct ParetoProgress {
  std::int64_t generation = 0;
  std::int64_t done = 0;  // evaluations (replayed included)
  std::int64_t budget = 0;
  std::int64_t replayed = 0;
  std::size_t front_size = 0;
  double hypervolume = 0.0;
  double elapsed = 0.0;  // s
  double eta = 0.0;      // s
};

// A known design to put into the initial population (pagmo) or to evaluate
// first (epsilon): e.g. the best.json of a tune run. Its system must be the
// problem's; it is mapped into the spec's parameter space
// (ParameterSpace::Coordinates), with a note when that is not exact.
struct InitialDesign {
  std::string label;  // for messages, e.g. the file name
  Problem problem;
};

struct ParetoOptions {
  int threads = 0;                                           // <= 0: all cores
  std::string journal_path;                                  // "" = no journal
  bool resume = false;                                       // continue the journal at journal_path
  std::optional<std::uint64_t> seed;                         // overrides the spec's seed
  std::function<bool()> stop;                                // polled before each batch
  std::function<void(const ParetoProgress&)> on_generation;  // after each generation
  // Optional: after each evaluation (Progress as the run's log keeps it).
  std::function<void(const EvaluationRecord&, const Progress&)> on_evaluation;
  // Called once the run is fully validated, just before its journal is
  // created or opened (petune pareto clears a previous run's outputs here).
  std::function<void()> on_start;
  const std::atomic<bool>* cancel = nullptr;   // as TuneOptions::cancel
  double constraint_tolerance = 1e-12;         // spec constraints g <= this are satisfied
  std::vector<InitialDesign> initial_designs;  // evaluated right after the starting design
  Vector reference;                    // overrides pareto.reference (--reference); empty: none
  bool prune = true;                   // false: no pruning whatever the spec says (--no-prune)
  std::optional<std::int64_t> budget;  // overrides the spec's budget (--budget; extends on resume)
  BatchBackend* backend = nullptr;     // as TuneOptions::backend
  bool IsValid(std::string* error) const;
};

struct HypervolumeEntry {
  std::int64_t generation = 0;
  std::int64_t evaluations = 0;
  std::size_t front_size = 0;
  double hypervolume = 0.0;               // at ParetoSummary::reference
  double hypervolume_default_rule = 0.0;  // at ParetoSummary::default_reference
};

enum class ParetoStatus { kNotRun, kFront, kInfeasible, kStopped };
// "not run", "front", "infeasible" (nothing feasible), "stopped".
const char* ParetoStatusName(ParetoStatus status);

struct ParetoSummary {
  ParetoStatus status = ParetoStatus::kNotRun;
  bool served = false;  // as TuneSummary::served
  std::string algorithm;
  // nsga2's evaluation (ParetoSettings::evaluation) and, when it is
  // "steady-state", its lag (0 otherwise).
  std::string evaluation = "generational";
  int lag = 0;
  std::uint64_t seed = 0;
  std::vector<std::string> objective_names;
  std::vector<std::string> variable_names;
  Vector reference;  // the hypervolume reference point used
  std::string reference_rule;
  Vector default_reference;  // 1.1 x the starting design's objectives (empty: it failed)
  Vector scope;              // the search scope's box (empty: none)
  std::int64_t out_of_scope = 0, pruned = 0;  // evaluations
  double pruned_simulated_time_saved = 0.0;   // s of simulated time not run
  double pruned_wall_time_saved = 0.0;        // s, estimated (cost linear in simulated time)
  ParetoArchive archive;
  std::vector<ParetoPoint> front;  // archive.Front()
  std::int64_t knee = -1;          // index into front
  std::vector<HypervolumeEntry> hypervolume;
  std::vector<EvaluationRecord> history;
  std::vector<std::int64_t> least_infeasible;  // history indices, when nothing is feasible
  objectives::Evaluation baseline;             // the starting design
  Vector baseline_objectives;
  Problem start_problem;
  std::int64_t evaluations = 0, replayed = 0;
  // The evaluation the refinement stage started at (-1: none ran).
  std::int64_t refine_started = -1;
  std::vector<ParetoStage> stages;  // in order; together every evaluation
  double wall_time = 0.0;
  std::vector<std::string> notes;  // e.g. an initial design not exactly in the space
  // (label, evaluation index) of each ParetoOptions::initial_designs entry evaluated.
  std::vector<std::pair<std::string, std::int64_t>> initial_points;
  std::string BriefReport() const;
};

// An evaluation enters the front when it is Feasible (problem.hpp).

// Throws InputError for a spec that is not multi-objective, bad settings or a
// mismatched journal; Error when the journal cannot be written.
ParetoSummary RunPareto(const Problem& problem, const TuningSpec& spec,
                        const ParetoOptions& options);

// Exports (docs/pareto.md). front.json holds the base problem, the spec, the
// reference point, the knee and every front point with its objectives,
// parameters, metrics and design section.
nlohmann::json FrontJson(const ParetoSummary& summary, const TuningSpec& spec);
void WriteFrontCsv(const std::string& path, const ParetoSummary& summary, const TuningSpec& spec);
void WriteHypervolumeCsv(const std::string& path, const ParetoSummary& summary);
// The run's summary (pareto --json): status, hypervolumes, scope, front objectives.
nlohmann::json ParetoSummaryJson(const ParetoSummary& summary);
// DIR/report.md: the run and its front, readable.
std::string ParetoReportMarkdown(const ParetoSummary& summary, const TuningSpec& spec);

// FNV-1a 64 of the canonical (sorted-key) JSON dump, as 16 hex digits.
std::string SpecHash(const nlohmann::json& spec);

}  // namespace petune::tuning
