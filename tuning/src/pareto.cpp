#include "petune/tuning/pareto.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <sstream>

#include "format.hpp"
#include "pareto_search.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/metric_table.hpp"
#include "petune/io/parameters.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/search/evaluator.hpp"
#include "petune/search/internal/journal.hpp"
#include "petune/tuning/simulation_problem.hpp"
#include "run_setup.hpp"

namespace petune::tuning {
namespace {

using nlohmann::json;

using internal::Fmt;

using internal::NumberOrNull;

using internal::MetricOrNaN;
using internal::MetricsJson;

// The largest |a − b| / max(1, |b|) over the numbers of two JSON documents of
// the same shape; infinity when the shapes differ.
double MaxRelativeDifference(const json& a, const json& b) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    return std::abs(x - y) / std::max(1.0, std::abs(y));
  }
  if (a.type() != b.type() || a.size() != b.size()) return std::numeric_limits<double>::infinity();
  if (a.is_object()) {
    double m = 0.0;
    for (const auto& [k, v] : a.items()) {
      if (!b.contains(k)) return std::numeric_limits<double>::infinity();
      m = std::max(m, MaxRelativeDifference(v, b.at(k)));
    }
    return m;
  }
  if (a.is_array()) {
    double m = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) m = std::max(m, MaxRelativeDifference(a[k], b[k]));
    return m;
  }
  return a == b ? 0.0 : std::numeric_limits<double>::infinity();
}

}  // namespace

namespace internal {
namespace {

// The one table of petune pareto's algorithms.
constexpr std::array<ParetoAlgorithmEntry, 5> kParetoAlgorithms{{
    {"nsga2", ParetoAlgorithm::kNsga2, "pagmo2 NSGA-II (population a multiple of 4, >= 8)",
     RunPagmoSearch},
    {"moead", ParetoAlgorithm::kMoead, "pagmo2 MOEA/D (Tchebycheff decomposition)", RunPagmoSearch},
    {"nspso", ParetoAlgorithm::kNspso, "pagmo2 non-dominated sorting particle swarm",
     RunPagmoSearch},
    {"epsilon", ParetoAlgorithm::kEpsilon,
     "NLopt epsilon-constraint sweep (epsilon_method on levels of the second objective)",
     RunEpsilonSweep},
    {"random", ParetoAlgorithm::kRandom, "uniform random batches (a baseline)", RunRandomSearch},
}};

}  // namespace

std::span<const ParetoAlgorithmEntry> ParetoAlgorithms() { return kParetoAlgorithms; }

const ParetoAlgorithmEntry* FindParetoAlgorithm(std::string_view name) {
  for (const ParetoAlgorithmEntry& e : kParetoAlgorithms)
    if (e.name == name) return &e;
  return nullptr;
}

}  // namespace internal

bool StringToParetoAlgorithm(std::string_view name, ParetoAlgorithm* algorithm) {
  const internal::ParetoAlgorithmEntry* e = internal::FindParetoAlgorithm(name);
  if (e == nullptr) return false;
  *algorithm = e->algorithm;
  return true;
}

const char* ParetoAlgorithmToString(ParetoAlgorithm algorithm) {
  for (const internal::ParetoAlgorithmEntry& e : internal::ParetoAlgorithms())
    if (e.algorithm == algorithm) return e.name.data();
  return "unknown";
}

const std::vector<std::string>& ParetoAlgorithmNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const internal::ParetoAlgorithmEntry& e : internal::ParetoAlgorithms())
      out.emplace_back(e.name);
    return out;
  }();
  return names;
}

std::string StagesText(const std::vector<ParetoStage>& stages, std::string_view dash) {
  std::string text;
  for (const ParetoStage& st : stages)
    text += (text.empty() ? "" : "; ") + st.name + " " + std::to_string(st.first) +
            std::string(dash) + std::to_string(st.end);
  return text;
}

std::string EvaluationText(int lag) {
  if (lag <= 0) return "";
  const std::string n = std::to_string(lag);
  return "asynchronous (steady-state, lag " + n +
         "): each point bred from the population as it stood " + n +
         " points earlier, the same run on any thread or rank count";
}

bool ParetoSettings::IsValid(std::string* error) const {
  ParetoAlgorithm kind{};
  if (!StringToParetoAlgorithm(algorithm, &kind)) {
    *error =
        "algorithm: unknown '" + algorithm + "' (" + io::JoinNames(ParetoAlgorithmNames()) + ")";
    return false;
  }
  if (population < 4 || population > 100000) {
    *error = "population: must be in [4, 100000]";
    return false;
  }
  if (kind == ParetoAlgorithm::kNsga2 && (population % 4 != 0 || population < 8)) {
    *error = "population: nsga2 needs a multiple of 4, at least 8";
    return false;
  }
  if (generations < 0) {
    *error = "generations: must be >= 0";
    return false;
  }
  if (epsilon_steps < 2) {
    *error = "epsilon_steps: must be >= 2";
    return false;
  }
  if (!(initial_spread >= 0 && initial_spread <= 1)) {
    *error = "initial_spread: must be in [0, 1]";
    return false;
  }
  if (!(scope_factor >= 1 && scope_factor <= 1e6)) {
    *error = "scope_factor: must be in [1, 1e6]";
    return false;
  }
  if (initial_samples < 1 || initial_samples > 1000) {
    *error = "initial_samples: must be in [1, 1000]";
    return false;
  }
  if (islands < 1 || islands > 64) {
    *error = "islands: must be in [1, 64]";
    return false;
  }
  if (migration_interval < 0) {
    *error = "migration_interval: must be >= 0";
    return false;
  }
  if (!(refine_fraction >= 0 && refine_fraction < 1)) {
    *error = "refine_fraction: must be in [0, 1)";
    return false;
  }
  if (refine_fraction > 0 && algorithm == "epsilon") {
    *error =
        "refine_fraction: the epsilon sweep uses the whole budget (its solves are local already)";
    return false;
  }
  if (!(target_fraction >= 0 && target_fraction < 1)) {
    *error = "target_fraction: must be in [0, 1)";
    return false;
  }
  if (target_fraction > 0 && algorithm == "epsilon") {
    *error = "target_fraction: the epsilon sweep uses the whole budget";
    return false;
  }
  if (!(tied_fraction + refine_fraction + target_fraction < 1)) {
    *error = "tied_fraction + refine_fraction + target_fraction: must be below 1";
    return false;
  }
  if (target_fraction > 0) {
    bool limited = false;
    for (std::size_t k = 1; k < target.size(); ++k) limited = limited || !std::isnan(target[k]);
    if (!limited) {
      *error = "target: a limit (a number) for at least one objective but the first";
      return false;
    }
  }
  for (double t : target)
    if (std::isinf(t)) {
      *error = "target: limits must be finite (null: no limit)";
      return false;
    }
  if (evaluation != "generational" && evaluation != "steady-state") {
    *error = "evaluation: unknown '" + evaluation + "' (generational, steady-state)";
    return false;
  }
  if (evaluation == "steady-state" && kind != ParetoAlgorithm::kNsga2) {
    *error = "evaluation: steady-state is an nsga2 mode (algorithm is '" + algorithm + "')";
    return false;
  }
  if (lag < 0 || lag > 1000000) {
    *error = "lag: must be in [0, 1000000] (0: the population)";
    return false;
  }
  if (target_points < 1 || target_points > 10000) {
    *error = "target_points: must be in [1, 10000]";
    return false;
  }
  if (target_rounds < 1 || target_rounds > 1000) {
    *error = "target_rounds: must be in [1, 1000]";
    return false;
  }
  if (refine_rounds < 1 || refine_rounds > 1000) {
    *error = "refine_rounds: must be in [1, 1000]";
    return false;
  }
  if (refine_points < 1 || refine_points > 10000) {
    *error = "refine_points: must be in [1, 10000]";
    return false;
  }
  if (!(refine_step > 0 && refine_step <= 1)) {
    *error = "refine_step: must be in (0, 1]";
    return false;
  }
  if (!(tied_fraction >= 0 && tied_fraction < 1)) {
    *error = "tied_fraction: must be in [0, 1)";
    return false;
  }
  if (!(crossover >= 0 && crossover <= 1)) {
    *error = "crossover: must be in [0, 1]";
    return false;
  }
  if (!(eta_c >= 1 && eta_c <= 100) || !(eta_m >= 1 && eta_m <= 100)) {
    *error = "eta_c, eta_m: must be in [1, 100]";
    return false;
  }
  for (double r : reference)
    if (!std::isfinite(r)) {
      *error = "reference: must be finite";
      return false;
    }
  return true;
}

ParetoSettings ParseParetoSettings(const json& section, std::size_t nobj) {
  ParetoSettings s;
  if (section.is_null()) return s;
  if (!section.is_object()) throw InputError("pareto", "expected an object");
  auto integer = [](const json& v, const std::string& path) {
    if (!v.is_number_integer()) throw InputError(path, "expected an integer");
    // Range-checked before narrowing (no silent 32-bit wrap-around).
    if (v.is_number_unsigned()
            ? v.get<std::uint64_t>() > 100000000u
            : (v.get<std::int64_t>() > 100000000 || v.get<std::int64_t>() < -100000000))
      throw InputError(path, "out of range");
    return static_cast<int>(v.get<std::int64_t>());
  };
  auto number = [](const json& v, const std::string& path) {
    if (!v.is_number()) throw InputError(path, "expected a number");
    return v.get<double>();
  };
  // One of the registry's local methods (LocalMethodNames()).
  auto local_method = [](const json& v, const std::string& path) {
    if (!v.is_string()) throw InputError(path, "expected a string");
    const std::string name = v.get<std::string>();
    const std::vector<std::string>& local = LocalMethodNames();
    if (std::find(local.begin(), local.end(), name) == local.end())
      throw InputError(path, "unknown '" + name + "' (" + io::JoinNames(local) + ")");
    return name;
  };
  auto boolean = [](const json& v, const std::string& path) {
    if (!v.is_boolean()) throw InputError(path, "expected true or false");
    return v.get<bool>();
  };
  for (const auto& [k, v] : section.items()) {
    const std::string path = "pareto." + k;
    if (k == "algorithm") {
      if (!v.is_string()) throw InputError(path, "expected a string");
      s.algorithm = v.get<std::string>();
    } else if (k == "population") {
      s.population = integer(v, path);
    } else if (k == "generations") {
      s.generations = integer(v, path);
    } else if (k == "epsilon_steps") {
      s.epsilon_steps = integer(v, path);
    } else if (k == "epsilon_method") {
      s.epsilon_method = local_method(v, path);
    } else if (k == "refine_method") {
      s.refine_method = local_method(v, path);
    } else if (k == "refine_fraction") {
      s.refine_fraction = number(v, path);
    } else if (k == "refine_points") {
      s.refine_points = integer(v, path);
    } else if (k == "refine_rounds") {
      s.refine_rounds = integer(v, path);
    } else if (k == "refine_step") {
      s.refine_step = number(v, path);
    } else if (k == "initial_samples") {
      s.initial_samples = integer(v, path);
    } else if (k == "islands") {
      s.islands = integer(v, path);
    } else if (k == "migration_interval") {
      s.migration_interval = integer(v, path);
    } else if (k == "tied_fraction") {
      s.tied_fraction = number(v, path);
    } else if (k == "crossover") {
      s.crossover = number(v, path);
    } else if (k == "eta_c") {
      s.eta_c = number(v, path);
    } else if (k == "eta_m") {
      s.eta_m = number(v, path);
    } else if (k == "initial_spread") {
      s.initial_spread = number(v, path);
    } else if (k == "scope_factor") {
      s.scope_factor = number(v, path);
    } else if (k == "scope") {
      s.scope = boolean(v, path);
    } else if (k == "prune") {
      s.prune = boolean(v, path);
    } else if (k == "evaluation") {
      if (!v.is_string()) throw InputError(path, "expected a string");
      s.evaluation = v.get<std::string>();
    } else if (k == "lag") {
      s.lag = integer(v, path);
    } else if (k == "target_fraction") {
      s.target_fraction = number(v, path);
    } else if (k == "target_points") {
      s.target_points = integer(v, path);
    } else if (k == "target_rounds") {
      s.target_rounds = integer(v, path);
    } else if (k == "target") {
      if (!v.is_array() || v.size() != nobj)
        throw InputError(path, "expected " + std::to_string(nobj) +
                                   " limits (one per objective; null: none, the first is "
                                   "minimised)");
      for (const json& t : v) {
        if (!t.is_null() && !t.is_number()) throw InputError(path, "expected numbers or null");
        s.target.push_back(t.is_null() ? std::numeric_limits<double>::quiet_NaN()
                                       : t.get<double>());
      }
    } else if (k == "reference") {
      if (!v.is_array() || v.size() != nobj)
        throw InputError(path, "expected " + std::to_string(nobj) + " numbers (one per objective)");
      for (const json& r : v) {
        if (!r.is_number()) throw InputError(path, "expected numbers");
        s.reference.push_back(r.get<double>());
      }
    } else {
      throw InputError(
          path,
          "unknown key (algorithm, population, generations, reference, scope, "
          "prune, scope_factor, tied_fraction, islands, migration_interval, "
          "initial_samples, initial_spread, crossover, eta_c, "
          "eta_m, epsilon_steps, "
          "epsilon_method, refine_fraction, refine_points, refine_rounds, refine_method, "
          "refine_step, target, target_fraction, target_points, target_rounds, evaluation, "
          "lag)");
    }
  }
  std::string error;
  if (!s.IsValid(&error)) throw InputError("pareto", error);
  return s;
}

bool ParetoOptions::IsValid(std::string* error) const {
  return internal::ValidRunOptions(constraint_tolerance, resume, journal_path, error);
}

const char* ParetoStatusName(ParetoStatus status) {
  switch (status) {
    case ParetoStatus::kNotRun:
      return "not run";
    case ParetoStatus::kFront:
      return "front";
    case ParetoStatus::kInfeasible:
      return "infeasible";
    case ParetoStatus::kStopped:
      return "stopped";
  }
  return "not run";
}

std::string ParetoSummary::BriefReport() const {
  std::ostringstream os;
  os << "pareto " << ParetoStatusName(status) << ": " << algorithm << ", " << evaluations
     << " evaluations (" << replayed << " replayed), front of " << front.size()
     << " points, hypervolume "
     << Fmt(hypervolume.empty() ? 0.0 : hypervolume.back().hypervolume, "%.6g") << ", "
     << Fmt(wall_time, "%.2f") << " s";
  return os.str();
}

ParetoSummary RunPareto(const Problem& problem, const TuningSpec& spec_in,
                        const ParetoOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("options", error);
  if (spec_in.objective.objectives.size() < 2)
    throw InputError("objective.minimize",
                     "petune pareto needs a list of 2 or 3 objectives, e.g. [\"messages\", "
                     "\"convergence_time\"]");
  const TuningSpec spec =
      internal::WithBudget(internal::WithSeed(spec_in, options.seed), options.budget);
  const std::size_t nobj = spec.objective.objectives.size();
  ParetoSettings settings = ParseParetoSettings(spec.pareto, nobj);
  if (!options.reference.empty()) {
    if (options.reference.size() != nobj)
      throw InputError("--reference",
                       "expected " + std::to_string(nobj) + " numbers (one per objective)");
    settings.reference = options.reference;
  }
  if (!options.prune) settings.prune = false;
  const auto start = std::chrono::steady_clock::now();

  ParetoSummary s;
  s.algorithm = settings.algorithm;
  s.evaluation = settings.evaluation;
  if (settings.evaluation == "steady-state") s.lag = settings.SteadyLag();
  s.seed = spec.seed;
  s.objective_names = spec.objective.objectives;
  s.start_problem = problem;
  s.baseline = internal::EvaluateStart(problem, spec, options.cancel);
  {
    const SimulationProblem plain(problem, spec, s.baseline.metrics);
    const Vector f = plain.Fitness(s.baseline);
    s.baseline_objectives.assign(f.begin(), f.begin() + static_cast<std::ptrdiff_t>(nobj));
  }
  // Reference points (docs/pareto.md): the given one (spec or --reference),
  // which is also the search's scope, and the default rule's.
  const bool baseline_ok = s.baseline.status == objectives::EvaluationStatus::kOk;
  if (baseline_ok) {
    for (double b : s.baseline_objectives) s.default_reference.push_back(b > 0 ? 1.1 * b : 1.0);
  }
  SearchScope scope;
  bool have_reference = !settings.reference.empty();
  if (have_reference) {
    s.reference = settings.reference;
    s.reference_rule = options.reference.empty() ? "pareto.reference in the spec" : "--reference";
    if (settings.scope) {
      for (double r : s.reference)
        scope.objective_limits.push_back(r >= 0 ? r * settings.scope_factor
                                                : r / settings.scope_factor);
      // An objective whose row limits the simulation stops it early.
      for (std::size_t k = 0; k < nobj; ++k) {
        const MetricDefinition* d = ParseMetricName(s.objective_names[k]).definition;
        const MetricScopeLimit limit = d != nullptr ? d->scope_limit : MetricScopeLimit::kNone;
        if (limit == MetricScopeLimit::kMessageLimit)
          scope.message_limit = scope.objective_limits[k];
        if (limit == MetricScopeLimit::kConvergenceDeadline)
          scope.convergence_deadline = scope.objective_limits[k];
      }
      scope.prune = settings.prune;
      s.scope = scope.objective_limits;
    }
  } else if (baseline_ok) {
    s.reference = s.default_reference;
    s.reference_rule = "1.1 x the starting design's objectives";
    have_reference = true;
  }
  SimulationProblem sp(problem, spec, s.baseline.metrics, scope);
  sp.set_cancel(options.cancel);
  s.variable_names = sp.space().names();
  s.archive = ParetoArchive(nobj);

  // Known designs (e.g. a tuned best.json) as starting points.
  std::vector<Vector> initial_x;
  const json base_json = io::ProblemToJson(problem);
  for (const InitialDesign& d : options.initial_designs) {
    const json seed_json = io::ProblemToJson(d.problem);
    if (seed_json.at("system") != base_json.at("system"))
      throw InputError(d.label,
                       "its system differs from the problem's (an initial design must "
                       "be a design of the same plant and graph)");
    const Vector x = sp.space().Coordinates(d.problem.design);
    const double diff = MaxRelativeDifference(io::ProblemToJson(sp.space().Decode(x)).at("design"),
                                              seed_json.at("design"));
    if (diff > 1e-9)
      s.notes.push_back("initial design " + d.label +
                        " is not exactly in the parameter space (clamped to its bounds, or a "
                        "parameter the space does not free differs): max relative difference " +
                        Fmt(diff, "%.3g"));
    initial_x.push_back(x);
  }
  const json meta = {{"spec", internal::JournalSpec(spec)},
                     {"problem", base_json},
                     {"seed", spec.seed},
                     {"initial", initial_x},
                     {"reference", s.reference},
                     {"format", "petune-pareto-journal-2"}};
  // As in Tune: a worker process serves the evaluations and returns.
  if (options.backend != nullptr && !options.backend->Attach(sp)) {
    s.served = true;
    return s;
  }
  internal::RunResources run(options.journal_path, options.resume, meta, options.threads, spec,
                             options.stop, options.constraint_tolerance, options.on_start,
                             options.backend);
  if (options.on_evaluation) run.options.on_evaluation = options.on_evaluation;
  const BatchEvaluator evaluator(sp, run.pool, run.options.backend);
  EvaluationLog log(evaluator, run.options);

  std::size_t harvested = 0;
  std::int64_t generation = 0;
  auto harvest = [&] {
    const auto& records = log.records();
    for (; harvested < records.size(); ++harvested) {
      const EvaluationRecord& r = records[harvested];
      if (Feasible(r.detail, nobj, options.constraint_tolerance))
        s.archive.Add(r.index,
                      Vector(r.detail.fitness.begin(),
                             r.detail.fitness.begin() + static_cast<std::ptrdiff_t>(nobj)),
                      r.x);
    }
    if (!have_reference && s.archive.size() > 0) {
      s.reference.assign(nobj, -std::numeric_limits<double>::infinity());
      for (const ParetoPoint& p : s.archive.Front())
        for (std::size_t k = 0; k < nobj; ++k)
          s.reference[k] = std::max(s.reference[k], p.objectives[k]);
      for (double& r : s.reference) r = r > 0 ? 1.1 * r : r + 1.0;
      s.reference_rule = "1.1 x the worst objectives of the first feasible front";
      have_reference = true;
    }
    HypervolumeEntry e;
    e.generation = generation;
    e.evaluations = log.size();
    e.front_size = s.archive.size();
    e.hypervolume = have_reference ? s.archive.Hypervolume(s.reference) : 0.0;
    e.hypervolume_default_rule =
        s.default_reference.empty() ? 0.0 : s.archive.Hypervolume(s.default_reference);
    s.hypervolume.push_back(e);
    if (options.on_generation) {
      ParetoProgress p;
      p.generation = generation;
      p.done = log.size();
      p.budget = spec.budget;
      p.replayed = log.progress().replayed;
      p.front_size = e.front_size;
      p.hypervolume = e.hypervolume;
      p.elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const double fresh = static_cast<double>(p.done - p.replayed);
      p.eta = fresh > 0 ? p.elapsed / fresh * static_cast<double>(p.budget - p.done) : 0.0;
      options.on_generation(p);
    }
    ++generation;
  };

  internal::ParetoSearchContext context{settings, spec, sp, log, s.archive};
  context.starts.push_back(sp.space().Initial());
  for (const Vector& x : initial_x) context.starts.push_back(x);
  context.baseline_objectives = s.baseline_objectives;
  context.tolerance = options.constraint_tolerance;
  const std::int64_t planned =
      internal::PlannedBudget(run.journal.get(), options.resume, spec.budget, spec_in.budget);
  context.planned_budget = planned;
  context.tied_evaluations = std::llround(settings.tied_fraction * static_cast<double>(planned));
  // The evaluations of the initial designs are starts[1], starts[2], ...
  context.on_starts = [&](const std::vector<const EvaluationRecord*>& first) {
    for (std::size_t k = 1; k < first.size() && k <= options.initial_designs.size(); ++k)
      s.initial_points.push_back({options.initial_designs[k - 1].label, first[k]->index});
  };
  context.after_generation = harvest;
  context.notes = &s.notes;
  const std::int64_t refine_evaluations =
      std::llround(settings.refine_fraction * static_cast<double>(planned));
  // Planned like the tied stage (PlannedBudget), so that --resume --budget
  // replays a run and extends it (the extension refines further).
  const std::int64_t target_evaluations =
      std::llround(settings.target_fraction * static_cast<double>(planned));
  // Without a later stage the search takes an extension (--resume
  // --budget) itself.
  context.search_until = refine_evaluations + target_evaluations == 0
                             ? std::max(planned, spec.budget)
                             : planned - refine_evaluations - target_evaluations;
  context.refine_until = planned - target_evaluations;
  const internal::ParetoAlgorithmEntry& entry = *internal::FindParetoAlgorithm(settings.algorithm);
  context.algorithm = entry.algorithm;
  context.stages = &s.stages;
  entry.run(context);
  // A stage that evaluated nothing (a run stopped or out of budget before
  // it) is not listed.
  const auto add_stage = [&](const char* name, std::int64_t first) {
    if (log.size() > first) s.stages.push_back({name, first, log.size()});
  };
  add_stage("search", s.stages.empty() ? 0 : s.stages.back().end);
  if (refine_evaluations > 0 && !log.StopRequested() && !log.Exhausted()) {
    s.refine_started = log.size();
    internal::RunRefineStage(context);
    harvest();
    add_stage("refine", s.refine_started);
  }
  if (target_evaluations > 0 && !log.StopRequested() && !log.Exhausted()) {
    const std::int64_t first = log.size();
    internal::RunTargetStage(context);
    harvest();
    add_stage("target", first);
  }

  s.history.assign(log.records().begin(), log.records().end());
  s.evaluations = log.size();
  s.replayed = log.progress().replayed;
  for (const EvaluationRecord& r : s.history) {
    if (r.detail.evaluation.status != objectives::EvaluationStatus::kOutOfScope) continue;
    ++s.out_of_scope;
    const auto it = r.detail.evaluation.metrics.find(MetricKey(MetricId::kScopeExitTime));
    if (r.detail.evaluation.reason.find("pruned") == std::string::npos ||
        it == r.detail.evaluation.metrics.end())
      continue;
    ++s.pruned;
    const double horizon = problem.simulation.horizon;
    const double exit = std::max(it->second, 1e-9);
    s.pruned_simulated_time_saved += horizon - exit;
    // Simulation cost grows about linearly with simulated time.
    s.pruned_wall_time_saved += r.wall_time * (horizon - exit) / exit;
  }
  s.front = s.archive.Front();
  s.knee = s.archive.Knee(s.reference);
  if (s.front.empty()) {
    std::vector<std::int64_t> order;
    for (const EvaluationRecord& r : s.history) order.push_back(r.index);
    auto key = [&](std::int64_t i) {
      const EvaluationRecord& r = s.history[static_cast<std::size_t>(i)];
      double sum = ConstraintViolation(r.detail.fitness, nobj);
      for (std::size_t k = 0; k < nobj && k < r.detail.fitness.size(); ++k)
        sum += r.detail.fitness[k] /
               std::max(1e-300, std::abs(s.reference.empty() ? 1.0 : s.reference[k]));
      return std::make_tuple(objectives::Severity(r.detail.evaluation.status), sum, i);
    };
    std::sort(order.begin(), order.end(),
              [&](std::int64_t a, std::int64_t b) { return key(a) < key(b); });
    order.resize(std::min<std::size_t>(order.size(), 5));
    s.least_infeasible = order;
  }
  s.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (log.StopRequested())
    s.status = ParetoStatus::kStopped;
  else
    s.status = s.front.empty() ? ParetoStatus::kInfeasible : ParetoStatus::kFront;
  return s;
}

}  // namespace petune::tuning
