#include "petune/tuning/tuner.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "format.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/metric_table.hpp"
#include "petune/core/simulator.hpp"
#include "petune/io/internal/files.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/objectives/certificate.hpp"
#include "petune/objectives/design_quantities.hpp"
#include "petune/objectives/units.hpp"
#include "petune/search/internal/journal.hpp"
#include "petune/theory/theory.hpp"
#include "petune/tuning/pareto.hpp"
#include "petune/tuning/simulation_problem.hpp"
#include "run_setup.hpp"
#include "tune_front.hpp"

namespace petune::tuning {
namespace {

using nlohmann::json;

using internal::Fmt;

using internal::MetricOrNaN;

}  // namespace

bool TuneOptions::IsValid(std::string* error) const {
  return internal::ValidRunOptions(constraint_tolerance, resume, journal_path, error);
}

const char* TuneStatusName(TuneStatus status) {
  switch (status) {
    case TuneStatus::kNotRun:
      return "not run";
    case TuneStatus::kImproved:
      return "improved";
    case TuneStatus::kNoImprovement:
      return "no improvement";
    case TuneStatus::kInfeasible:
      return "infeasible";
    case TuneStatus::kStopped:
      return "stopped";
  }
  return "not run";
}

namespace {

// One status's evaluations as the hint says them (after a count).
std::string StatusPhrase(objectives::EvaluationStatus status, const Problem& problem) {
  using objectives::EvaluationStatus;
  switch (status) {
    case EvaluationStatus::kOk:
      return "converged but missed a constraint";
    case EvaluationStatus::kNotConverged:
      return "did not converge within the " + Fmt(problem.simulation.horizon, "%g") + " s horizon";
    case EvaluationStatus::kOutOfScope:
      return "left the search's scope";
    case EvaluationStatus::kDiverged:
      return "diverged";
    case EvaluationStatus::kUncertified:
      return "were not certified";
    case EvaluationStatus::kInvalid:
      return "could not be built";
  }
  return objectives::EvaluationStatusName(status);
}

std::string WithUnit(double value, const std::string& metric) {
  if (std::isnan(value))
    return ParseMetricName(metric).definition != nullptr &&
                   ParseMetricName(metric).definition->undefined == MetricUndefined::kNotConverged
               ? "not converged"
               : "undefined";
  const std::string unit = objectives::UnitOf(metric.substr(0, metric.find('.')));
  return Fmt(value, "%g") + (unit == "s" || unit == "1/s" ? " " + unit : "");
}

}  // namespace

std::string InfeasibleHint(const TuneSummary& s, const TuningSpec& spec) {
  using objectives::EvaluationStatus;
  const std::vector<EvaluationRecord>& history = s.optimize.history;
  if (s.best_feasible || s.status == TuneStatus::kStopped || history.empty()) return "";
  const std::int64_t n = static_cast<std::int64_t>(history.size());
  std::map<EvaluationStatus, std::int64_t> counts;  // in the enum's order: ok first
  for (const EvaluationRecord& r : history) ++counts[r.detail.evaluation.status];
  std::ostringstream os;
  os << "none of the " << n << " evaluations met every constraint: ";
  // The most frequent first (a stable sort keeps the enum's order on ties).
  std::vector<std::pair<EvaluationStatus, std::int64_t>> order(counts.begin(), counts.end());
  std::stable_sort(order.begin(), order.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  for (std::size_t k = 0; k < order.size(); ++k)
    os << (k ? ", " : "") << order[k].second << " "
       << StatusPhrase(order[k].first, s.start_problem);
  // The nearest miss: what the least infeasible design lacks.
  if (s.optimize.best_index >= 0 && s.best_fitness.size() > 1) {
    std::vector<std::string> misses;
    for (std::size_t k = 0; k < spec.objective.constraints.size() && k < s.limits.size(); ++k) {
      if (!(s.best_fitness[1 + k] > 0.0)) continue;
      const Constraint& c = spec.objective.constraints[k];
      std::string miss = c.metric + " " +
                         WithUnit(MetricOrNaN(s.best.metrics, c.metric), c.metric) +
                         " against the limit " + WithUnit(s.limits[k], c.metric);
      if (s.baseline_fitness.size() > 1 + k && s.baseline_fitness[1 + k] > 0.0)
        miss += " (the starting design: " +
                WithUnit(MetricOrNaN(s.baseline.metrics, c.metric), c.metric) + ")";
      misses.push_back(miss);
    }
    if (!misses.empty()) {
      os << "; the least infeasible, #" << s.optimize.best_index;
      if (s.best.status != EvaluationStatus::kOk)
        os << " (" << objectives::EvaluationStatusName(s.best.status) << ")";
      os << ", has ";
      for (std::size_t k = 0; k < misses.size(); ++k) os << (k ? ", " : "") << misses[k];
    }
  }
  os << ". Try ";
  // What to try: the other family of method first (a local search stays
  // near its start; a population samples the box around it), then what
  // the statuses point at.
  std::vector<std::string> tries;
  const std::string& method = spec.method.name;
  const std::vector<std::string>& local = LocalMethodNames();
  const bool is_local =
      std::find(local.begin(), local.end(), method) != local.end() || method == "memetic";
  std::string front;
  if (method != "front" && spec.objective.weights.size() == 1)
    for (const Constraint& c : spec.objective.constraints)
      if (c.op == ConstraintOp::kLessEqual) {
        front = "\"method\": \"front\" (the front of " + spec.objective.weights[0].first +
                " against " + c.metric + ", then local solves at the limit)";
        break;
      }
  if (is_local)
    tries.push_back(
        "a population method, which samples the whole box instead of walking from "
        "the starting design: \"method\": \"cmaes\"" +
        (front.empty() ? std::string() : ", or " + front));
  else
    tries.push_back("a local search from the starting design: \"method\": \"sbplx\"" +
                    (front.empty() ? std::string() : ", or " + front));
  const auto most = [&](EvaluationStatus status) {
    const auto it = counts.find(status);
    return it != counts.end() && 2 * it->second > n;
  };
  if (most(EvaluationStatus::kNotConverged))
    tries.push_back(
        "bounds nearer designs that converge (most of this box does not converge "
        "within the horizon)");
  if (most(EvaluationStatus::kUncertified))
    tries.push_back("the periods freed as T_fraction / Ts_fraction, certified by construction");
  if (most(EvaluationStatus::kDiverged))
    tries.push_back(
        "narrower bounds of the poles and gains, and petune check on the start for "
        "the RK4 step (max_step)");
  if (s.optimize.status == OptimizeStatus::kBudgetExhausted)
    tries.push_back("a longer run: --resume --budget " + std::to_string(2 * s.budget));
  for (std::size_t k = 0; k < tries.size(); ++k)
    os << (k == 0 ? "" : k + 1 == tries.size() ? "; or " : "; ") << tries[k];
  os << ".";
  return os.str();
}

std::vector<std::string> TunedDesignWarnings(const TuneSummary& s, const TuningSpec& spec,
                                             const std::atomic<bool>* cancel) {
  std::vector<std::string> out;
  if (s.optimize.best_index < 0) return out;
  const Problem& best = s.best_problem;
  try {
    RunOptions run;
    run.record_trajectories = false;
    run.record_event_times = false;
    run.cancel = cancel;
    const SimulationResult result = Simulator(best).Simulate(run);
    if (result.status == SimulationStatus::kCancelled) return out;
    out = objectives::DesignWarnings(best, theory::Certify(best), &result);
  } catch (const Error&) {
    // Not simulated or not certifiable: the evaluation's status says why.
  }
  // Table 1's count weighs a broadcast by its receivers: a follower without
  // any broadcasts for free when the objective counts only messages.
  bool counts_messages = false, counts_events = false;
  for (const std::string& m : spec.objective.Metrics()) {
    counts_messages = counts_messages || m == MetricKey(MetricId::kMessages);
    counts_events = counts_events || m.rfind("events_a", 0) == 0 || m == "events_total";
  }
  if (!counts_messages || counts_events) return out;
  std::vector<int> receivers(static_cast<std::size_t>(best.system.N()), 0);
  for (const std::array<int, 2>& edge : best.system.graph.edges) ++receivers[edge[0] - 1];
  for (int i = 1; i <= best.system.N(); ++i) {
    if (receivers[i - 1] > 0) continue;
    const std::string key = "events_a." + std::to_string(i);
    const double start = MetricOrNaN(s.baseline.metrics, key);
    const double tuned = MetricOrNaN(s.best.metrics, key);
    if (!(tuned > start)) continue;
    out.push_back("follower " + std::to_string(i) +
                  " has no receivers: its PETM-A broadcasts cost no message, so minimising "
                  "messages let them rise (" +
                  Fmt(start, "%g") + " -> " + Fmt(tuned, "%g") + " broadcasts; events_total " +
                  Fmt(MetricOrNaN(s.baseline.metrics, "events_total"), "%g") + " -> " +
                  Fmt(MetricOrNaN(s.best.metrics, "events_total"), "%g") +
                  "); to count them, minimise events_total or add the constraint \"" + key +
                  " <= " + Fmt(start, "%g") + "\"");
  }
  return out;
}

std::string TuneSummary::BriefReport() const {
  std::ostringstream os;
  os << "tune " << TuneStatusName(status) << ": " << optimize.BriefReport();
  return os.str();
}

namespace {

// The best design and the status from s.optimize.
void FinishSummary(TuneSummary& s, const Problem& problem, const SimulationProblem& sp,
                   const TuneOptions& options) {
  if (s.optimize.best_index >= 0) {
    const EvaluationRecord& best = s.optimize.history[s.optimize.best_index];
    s.best = best.detail.evaluation;
    s.best_fitness = best.detail.fitness;
    s.best_feasible = s.optimize.best_feasible;
    s.best_external = sp.space().External(best.x);
    s.best_problem = sp.DesignAt(best.x);
  } else {
    s.best_problem = problem;
  }
  const bool baseline_feasible =
      Feasible(s.baseline.status, s.baseline_fitness, 1, options.constraint_tolerance);
  if (s.optimize.status == OptimizeStatus::kStopped) {
    s.status = TuneStatus::kStopped;
  } else if (!s.best_feasible) {
    s.status = TuneStatus::kInfeasible;
  } else if (!baseline_feasible || s.best_fitness[0] < s.baseline_fitness[0]) {
    s.status = TuneStatus::kImproved;
  } else {
    s.status = TuneStatus::kNoImprovement;
  }
  s.hint = InfeasibleHint(s, sp.spec());
  if (s.status != TuneStatus::kStopped)
    s.warnings = TunedDesignWarnings(s, sp.spec(), options.cancel);
}

}  // namespace

TuneSummary Tune(const Problem& problem, const TuningSpec& spec_in, const TuneOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("options", error);
  if (!spec_in.objective.objectives.empty())
    throw InputError("objective.minimize",
                     "a list of objectives is multi-objective: use petune pareto");
  const TuningSpec spec =
      internal::WithBudget(internal::WithSeed(spec_in, options.seed), options.budget);
  TuneSummary s;
  s.seed = spec.seed;
  s.budget = spec.budget;
  s.start_problem = problem;
  s.baseline = internal::EvaluateStart(problem, spec, options.cancel);
  SimulationProblem sp(problem, spec, s.baseline.metrics);
  sp.set_cancel(options.cancel);
  s.limits = sp.limits();
  s.baseline_fitness = sp.Fitness(s.baseline);
  s.variable_names = sp.space().names();

  if (spec.method.name == "front") {
    // Not Optimize: the Pareto engine, whose journal and resume it uses.
    TuneSummary front = internal::TuneThroughFront(problem, spec_in, options, sp, std::move(s));
    if (!front.served) FinishSummary(front, problem, sp, options);
    return front;
  }
  const json meta = {{"spec", internal::JournalSpec(spec)},
                     {"problem", io::ProblemToJson(problem)},
                     {"seed", spec.seed},
                     {"format", "petune-journal-2"}};
  // A worker process (an MPI rank but 0) evaluates here until the run ends
  // and never touches the journal or the outputs.
  if (options.backend != nullptr && !options.backend->Attach(sp)) {
    s.served = true;
    return s;
  }
  internal::RunResources run(options.journal_path, options.resume, meta, options.threads, spec,
                             options.stop, options.constraint_tolerance, options.on_start,
                             options.backend);
  OptimizeOptions& oo = run.options;
  oo.planned_budget =
      internal::PlannedBudget(run.journal.get(), options.resume, spec.budget, spec_in.budget);
  if (options.on_progress || options.on_evaluation)
    oo.on_evaluation = [&](const EvaluationRecord& r, const Progress& p) {
      if (options.on_progress) options.on_progress(p);
      if (options.on_evaluation) options.on_evaluation(r, p);
    };
  s.optimize = Optimize(sp, spec.method, sp.space().Initial(), oo);
  FinishSummary(s, problem, sp, options);
  return s;
}

json BestProblemJson(const TuneSummary& summary) { return io::ProblemToJson(summary.best_problem); }

namespace {
void WriteHistory(std::ostream& out, const TuneSummary& summary, const TuningSpec& spec);
}  // namespace

void WriteHistoryCsv(const std::string& path, const TuneSummary& summary, const TuningSpec& spec) {
  io::WriteFileAtomically(path, [&](std::ostream& out) { WriteHistory(out, summary, spec); });
}

namespace {
void WriteHistory(std::ostream& out, const TuneSummary& summary, const TuningSpec& spec) {
  std::set<std::string> metric_names;
  for (const EvaluationRecord& r : summary.optimize.history)
    for (const auto& [k, v] : r.detail.evaluation.metrics) metric_names.insert(k);
  out << "index,status,objective";
  for (std::size_t k = 0; k < spec.objective.constraints.size(); ++k) out << ",g" << k;
  for (const std::string& n : summary.variable_names) out << "," << n;
  for (const std::string& n : metric_names) out << "," << n;
  out << ",wall_time,reason\n";
  // The decoder maps x to external units; rebuild it from the start problem.
  const ParameterSpace space(summary.start_problem, spec.parameters);
  for (const EvaluationRecord& r : summary.optimize.history) {
    out << r.index << "," << objectives::EvaluationStatusName(r.detail.evaluation.status);
    for (double f : r.detail.fitness) out << "," << Fmt(f, "%.17g");
    for (double v : space.External(r.x)) out << "," << Fmt(v, "%.17g");
    for (const std::string& n : metric_names)
      out << "," << Fmt(MetricOrNaN(r.detail.evaluation.metrics, n), "%.17g");
    std::string reason = r.detail.evaluation.reason;
    for (char& c : reason)
      if (c == ',' || c == '\n' || c == '"') c = ' ';
    out << "," << Fmt(r.wall_time, "%.6f") << "," << reason << "\n";
  }
}
}  // namespace

namespace {

std::string ObjectiveText(const TuningSpec& spec) {
  std::string text;
  for (std::size_t k = 0; k < spec.objective.weights.size(); ++k) {
    const auto& [metric, weight] = spec.objective.weights[k];
    if (k > 0) text += " + ";
    if (weight != 1.0) text += Fmt(weight, "%g") + " ";
    text += metric;
  }
  return text;
}

}  // namespace

nlohmann::json TuneSummaryJson(const TuneSummary& s, const TuningSpec& spec) {
  nlohmann::json j;
  j["format"] = "petune-tune-1";
  j["status"] = TuneStatusName(s.status);
  j["method"] = spec.method.name;
  j["seed"] = s.seed;
  j["budget"] = s.budget;
  j["evaluations"] = s.optimize.evaluations;
  j["replayed"] = s.optimize.replayed;
  j["wall_time"] = s.optimize.wall_time;
  nlohmann::json terms = nlohmann::json::array();
  for (const auto& [metric, weight] : spec.objective.weights)
    terms.push_back({{"metric", metric}, {"weight", weight}});
  j["objective"] = {{"text", ObjectiveText(spec)}, {"terms", terms}};
  nlohmann::json constraints = nlohmann::json::array();
  for (std::size_t k = 0; k < spec.objective.constraints.size(); ++k)
    constraints.push_back(
        {{"text", spec.objective.constraints[k].text},
         {"limit", k < s.limits.size() ? internal::NumberOrNull(s.limits[k]) : nlohmann::json()}});
  j["constraints"] = constraints;
  if (!s.stages.empty()) {
    nlohmann::json stages = nlohmann::json::array();
    for (const ParetoStage& st : s.stages)
      stages.push_back({{"name", st.name}, {"first", st.first}, {"end", st.end}});
    j["stages"] = stages;
  }
  j["best_index"] = s.optimize.best_index;
  j["best_objective"] =
      s.best_fitness.empty() ? nlohmann::json() : internal::NumberOrNull(s.best_fitness[0]);
  j["baseline_objective"] =
      s.baseline_fitness.empty() ? nlohmann::json() : internal::NumberOrNull(s.baseline_fitness[0]);
  j["best_feasible"] = s.best_feasible;
  j["hint"] = s.hint.empty() ? nlohmann::json() : nlohmann::json(s.hint);
  j["warnings"] = s.warnings;
  j["baseline_metrics"] = internal::MetricsJson(s.baseline.metrics);
  j["best_metrics"] = internal::MetricsJson(s.best.metrics);
  j["spec_hash"] = SpecHash(spec.source);
  j["problem"] = io::ProblemToJson(s.start_problem);  // the starting problem
  return j;
}

std::string ReportMarkdown(const TuneSummary& s, const TuningSpec& spec) {
  std::ostringstream os;
  os << "# petune tune report\n\n";
  os << "Status: **" << TuneStatusName(s.status) << "** — " << s.optimize.BriefReport() << "\n\n";
  os << "Method `" << spec.method.name << "`, budget " << s.budget << ", seed " << s.seed
     << ", wall time " << Fmt(s.optimize.wall_time, "%.2f") << " s.\n\n";
  if (!s.stages.empty()) os << "Stages (evaluations): " << StagesText(s.stages) << ".\n\n";
  if (!s.hint.empty()) {
    std::string hint = s.hint;
    hint[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(hint[0])));
    os << "**No feasible design.** " << hint << "\n\n";
  }
  if (!s.warnings.empty()) {
    // Where a user looks (issue 27, item 3): `simulate best.json` prints
    // the same on stderr.
    os << "## Warnings about the best design\n\n";
    for (const std::string& w : s.warnings) os << "- " << w << "\n";
    os << "\n";
  }
  os << "## Objective\n\nminimise `" << ObjectiveText(spec) << "`\n\n";
  for (std::size_t k = 0; k < spec.objective.constraints.size(); ++k)
    os << "- subject to `" << spec.objective.constraints[k].text << "` (limit " << Fmt(s.limits[k])
       << ")\n";
  os << "\n## Free parameters\n\n| variable | start | best |\n|---|---|---|\n";
  const ParameterSpace space(s.start_problem, spec.parameters);
  const Vector start = space.External(space.Initial());
  for (std::size_t k = 0; k < s.variable_names.size(); ++k)
    os << "| `" << s.variable_names[k] << "` | " << Fmt(start[k]) << " | "
       << (k < s.best_external.size() ? Fmt(s.best_external[k]) : "-") << " |\n";
  os << "\n## Best design against the starting design\n\n| metric | start | best "
        "|\n|---|---|---|\n";
  // Every metric of the table both runs have (not the per-follower counts);
  // an undefined one (not converged, no trigger) says so.
  const auto cell = [](const objectives::MetricValues& m, const std::string& name) {
    const double v = MetricOrNaN(m, name);
    return std::isnan(v) ? std::string("undefined") : Fmt(v);
  };
  for (const MetricName& m : ExpandMetricNames(0, false)) {
    const MetricSource source = m.definition->source;
    if ((source != MetricSource::kSimulation && source != MetricSource::kTheory) ||
        s.baseline.metrics.count(m.name) == 0 || s.best.metrics.count(m.name) == 0)
      continue;
    os << "| `" << m.name << "` | " << cell(s.baseline.metrics, m.name) << " | "
       << cell(s.best.metrics, m.name) << " |\n";
  }
  // The design quantities the constraints bound (T, K_norm, ...), by key.
  for (const Constraint& c : spec.objective.constraints) {
    const objectives::DesignQuantityName q =
        objectives::ParseDesignQuantityName(c.metric, s.start_problem.system.N());
    if (q.definition == nullptr) continue;
    const std::string key =
        objectives::DesignQuantityKey(c.metric, q, c.op == ConstraintOp::kLessEqual);
    if (s.baseline.metrics.count(key) == 0 || s.best.metrics.count(key) == 0) continue;
    os << "| `" << key << "` (design) | " << cell(s.baseline.metrics, key) << " | "
       << cell(s.best.metrics, key) << " |\n";
  }
  os << "\nBaseline status: " << objectives::EvaluationStatusName(s.baseline.status)
     << "; best status: " << objectives::EvaluationStatusName(s.best.status) << "\n\n";
  os << "## Certificate of the best design\n\n";
  try {
    const theory::CertificationReport c = theory::Certify(s.best_problem);
    os << c.BriefReport()
       << "\n\n| check | follower | value | limit | margin |\n|---|---|---|---|---|\n";
    // Follower 0 is a network-wide check (T < T_max bounds PETM-A's common
    // period), not a follower's.
    for (const theory::Check& ch : c.checks)
      if (!std::isnan(ch.margin))
        os << "| " << ch.name << " | "
           << (ch.follower > 0 ? std::to_string(ch.follower) : std::string("all (network)"))
           << " | " << Fmt(ch.value) << " | " << Fmt(ch.limit) << " | "
           << Fmt(100 * ch.margin, "%.1f") << " % |\n";
  } catch (const std::exception& e) {
    os << "certification failed: " << e.what() << "\n";
  }
  return os.str();
}

}  // namespace petune::tuning
