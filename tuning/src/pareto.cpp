#include "petune/tuning/pareto.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <pagmo/algorithms/moead.hpp>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/algorithms/nspso.hpp>
#include <pagmo/batch_evaluators/member_bfe.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/threading.hpp>
#include <pagmo/utils/hypervolume.hpp>
#include <random>
#include <sstream>

#include "format.hpp"
#include "petune/core/errors.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/tuning/evaluator.hpp"
#include "petune/tuning/journal.hpp"
#include "petune/tuning/problem.hpp"
#include "run_setup.hpp"

namespace petune::tuning {
namespace {

using nlohmann::json;

std::string Fmt(double x, const char* format = "%.17g") {
  return internal::FormatNumber(x, format);
}

using internal::NumberOrNull;

using internal::MetricOrNaN;
using internal::MetricsJson;

// The pagmo UDP: every fitness call goes through the EvaluationLog (budget,
// journal, replay), batches through the BatchEvaluator's thread pool.
struct LogUdp {
  EvaluationLog* log = nullptr;
  std::size_t nobj = 2;
  Vector lower, upper;
  double failure = 1e9;
  double tolerance = 0.0;

  Vector Objectives(const EvaluationRecord* r) const {
    Vector f(nobj, failure);
    if (r == nullptr) return f;
    const Vector& fit = r->detail.fitness;
    const double violation = ConstraintViolation(fit, nobj);
    for (std::size_t k = 0; k < nobj && k < fit.size(); ++k) {
      double v = std::isfinite(fit[k]) ? std::min(fit[k], failure) : failure;
      // Spec constraints: penalised (pagmo's MO algorithms take none).
      if (violation > tolerance) v += failure * std::min(1.0, violation);
      f[k] = v;
    }
    return f;
  }
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    const std::vector<const EvaluationRecord*> r = log->Evaluate({x});
    return Objectives(r.empty() ? nullptr : r[0]);
  }
  pagmo::vector_double batch_fitness(const pagmo::vector_double& dvs) const {
    const std::size_t dim = lower.size();
    const std::size_t n = dim == 0 ? 0 : dvs.size() / dim;
    std::vector<Vector> xs(n);
    for (std::size_t i = 0; i < n; ++i)
      xs[i].assign(dvs.begin() + static_cast<std::ptrdiff_t>(i * dim),
                   dvs.begin() + static_cast<std::ptrdiff_t>((i + 1) * dim));
    const std::vector<const EvaluationRecord*> r = log->Evaluate(xs);
    pagmo::vector_double out;
    out.reserve(n * nobj);
    for (std::size_t i = 0; i < n; ++i) {
      const Vector f = Objectives(i < r.size() ? r[i] : nullptr);
      out.insert(out.end(), f.begin(), f.end());
    }
    return out;
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {lower, upper};
  }
  pagmo::vector_double::size_type get_nobj() const { return nobj; }
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::none; }
  std::string get_name() const { return "petune pareto problem"; }
};

// The ε-constraint subproblem: f0 subject to f1 <= ε (normalised) and the
// spec's constraints. Every evaluation goes through the run's EvaluationLog,
// so each point is simulated once, journalled, and replayed on resume. The
// sub-run must call Evaluate from one thread (Optimize with a 1-thread pool).
class LoggedEpsilonProblem final : public TuningProblem {
 public:
  // `start`: the already evaluated starting point, which every sub-run
  // evaluates first (taken from it instead of simulated again); may be null.
  LoggedEpsilonProblem(const SimulationProblem& base, EvaluationLog& log,
                       const EvaluationRecord* start, double epsilon, double failure)
      : base_(base), log_(log), start_(start), epsilon_(epsilon), failure_(failure) {}
  Vector fitness(const Vector& x) const override { return Evaluate(x).fitness; }
  std::pair<Vector, Vector> get_bounds() const override { return base_.get_bounds(); }
  std::size_t get_nic() const override { return base_.get_nic() + base_.get_nobj() - 1; }
  EvaluationDetail Evaluate(const Vector& x) const override {
    const std::size_t nobj = base_.get_nobj();
    std::vector<const EvaluationRecord*> r;
    if (start_ != nullptr && x == start_->x) {
      r.push_back(start_);
    } else {
      r = log_.Evaluate({x});
    }
    EvaluationDetail d;
    if (r.empty()) {
      // Budget or stop reached between the sub-run's own checks: a failure
      // value it never keeps (its stop predicate ends it next).
      d.fitness.assign(1 + get_nic(), failure_);
      d.evaluation.status = objectives::EvaluationStatus::kInvalid;
      d.evaluation.reason = "not evaluated (budget or stop)";
      return d;
    }
    d = r[0]->detail;
    Vector f{d.fitness[0]};
    const double scale = std::abs(epsilon_) > 0 ? std::abs(epsilon_) : 1.0;
    for (std::size_t k = 1; k < nobj; ++k) f.push_back((d.fitness[k] - epsilon_) / scale);
    f.insert(f.end(), d.fitness.begin() + static_cast<std::ptrdiff_t>(nobj), d.fitness.end());
    d.fitness = std::move(f);
    return d;
  }

 private:
  const SimulationProblem& base_;
  EvaluationLog& log_;
  const EvaluationRecord* start_;
  double epsilon_;
  double failure_;
};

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

bool Dominates(const Vector& a, const Vector& b) {
  bool strictly = false;
  for (std::size_t k = 0; k < a.size() && k < b.size(); ++k) {
    if (a[k] > b[k]) return false;
    if (a[k] < b[k]) strictly = true;
  }
  return strictly;
}

bool ParetoArchive::Add(std::int64_t id, const Vector& objectives, const Vector& x) {
  if (objectives.size() != nobj_) throw Error("ParetoArchive: wrong objective count");
  for (const ParetoPoint& p : points_)
    if (Dominates(p.objectives, objectives) || p.objectives == objectives) return false;
  points_.erase(
      std::remove_if(points_.begin(), points_.end(),
                     [&](const ParetoPoint& p) { return Dominates(objectives, p.objectives); }),
      points_.end());
  points_.push_back({id, objectives, x});
  return true;
}

std::vector<ParetoPoint> ParetoArchive::Front() const {
  std::vector<ParetoPoint> out = points_;
  std::sort(out.begin(), out.end(), [](const ParetoPoint& a, const ParetoPoint& b) {
    if (a.objectives != b.objectives) return a.objectives < b.objectives;
    return a.id < b.id;
  });
  return out;
}

double ParetoArchive::Hypervolume(const Vector& reference) const {
  std::vector<pagmo::vector_double> pts;
  for (const ParetoPoint& p : points_) {
    bool inside = true;
    for (std::size_t k = 0; k < nobj_; ++k)
      if (!(p.objectives[k] < reference[k])) inside = false;
    if (inside) pts.push_back(p.objectives);
  }
  if (pts.empty()) return 0.0;
  const pagmo::hypervolume hv(pts, true);
  return hv.compute(reference);
}

std::int64_t ParetoArchive::Knee(const Vector& reference) const {
  const std::vector<ParetoPoint> front = Front();
  if (front.empty()) return -1;
  // The candidates: the points inside the reference box when there are any.
  std::vector<std::size_t> candidates;
  for (std::size_t i = 0; i < front.size(); ++i) {
    bool inside = reference.size() == nobj_;
    for (std::size_t k = 0; inside && k < nobj_; ++k)
      inside = front[i].objectives[k] < reference[k];
    if (inside) candidates.push_back(i);
  }
  if (candidates.empty())
    for (std::size_t i = 0; i < front.size(); ++i) candidates.push_back(i);
  Vector lo(nobj_, std::numeric_limits<double>::infinity()), hi(nobj_, -lo[0]);
  for (std::size_t i : candidates)
    for (std::size_t k = 0; k < nobj_; ++k) {
      lo[k] = std::min(lo[k], front[i].objectives[k]);
      hi[k] = std::max(hi[k], front[i].objectives[k]);
    }
  std::int64_t best = static_cast<std::int64_t>(candidates.front());
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i : candidates) {
    double d = 0.0;
    for (std::size_t k = 0; k < nobj_; ++k) {
      const double span = hi[k] - lo[k];
      const double z = span > 0 ? (front[i].objectives[k] - lo[k]) / span : 0.0;
      d += z * z;
    }
    if (d < best_d) {
      best_d = d;
      best = static_cast<std::int64_t>(i);
    }
  }
  return best;
}

const std::vector<std::string>& ParetoAlgorithmNames() {
  static const std::vector<std::string> names{"nsga2", "moead", "nspso", "epsilon"};
  return names;
}

bool ParetoSettings::IsValid(std::string* error) const {
  const auto& names = ParetoAlgorithmNames();
  if (std::find(names.begin(), names.end(), algorithm) == names.end()) {
    *error = "algorithm: unknown '" + algorithm + "' (nsga2, moead, nspso, epsilon)";
    return false;
  }
  if (population < 4 || population > 100000) {
    *error = "population: must be in [4, 100000]";
    return false;
  }
  if (algorithm == "nsga2" && (population % 4 != 0 || population < 8)) {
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
  for (const auto& [k, v] : section.items()) {
    const std::string path = "pareto." + k;
    if (k == "algorithm") {
      if (!v.is_string()) throw InputError(path, "expected a string");
      s.algorithm = v.get<std::string>();
    } else if (k == "population" || k == "generations" || k == "epsilon_steps") {
      if (!v.is_number_integer()) throw InputError(path, "expected an integer");
      const int n = v.get<int>();
      (k == "population" ? s.population : k == "generations" ? s.generations : s.epsilon_steps) = n;
    } else if (k == "epsilon_method") {
      if (!v.is_string()) throw InputError(path, "expected a string");
      s.epsilon_method = v.get<std::string>();
    } else if (k == "reference") {
      if (!v.is_array() || v.size() != nobj)
        throw InputError(path, "expected " + std::to_string(nobj) + " numbers (one per objective)");
      for (const json& r : v) {
        if (!r.is_number()) throw InputError(path, "expected numbers");
        s.reference.push_back(r.get<double>());
      }
    } else {
      throw InputError(path,
                       "unknown key (algorithm, population, generations, reference, "
                       "epsilon_steps, epsilon_method)");
    }
  }
  std::string error;
  if (!s.IsValid(&error)) throw InputError("pareto", error);
  return s;
}

bool ParetoOptions::IsValid(std::string* error) const {
  return internal::ValidRunOptions(constraint_tolerance, resume, journal_path, error);
}

bool FrontFeasible(const EvaluationRecord& r, std::size_t nobj, double tolerance) {
  if (r.detail.evaluation.status != objectives::EvaluationStatus::kOk) return false;
  if (r.detail.fitness.size() < nobj) return false;
  for (std::size_t k = 0; k < nobj; ++k)
    if (!std::isfinite(r.detail.fitness[k])) return false;
  for (std::size_t k = nobj; k < r.detail.fitness.size(); ++k)
    if (!(r.detail.fitness[k] <= tolerance)) return false;
  return true;
}

std::string ParetoSummary::BriefReport() const {
  std::ostringstream os;
  os << "pareto " << status << ": " << algorithm << ", " << evaluations << " evaluations ("
     << replayed << " replayed), front of " << front.size() << " points, hypervolume "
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
  const TuningSpec spec = internal::WithSeed(spec_in, options.seed);
  const std::size_t nobj = spec.objective.objectives.size();
  const ParetoSettings settings = ParseParetoSettings(spec.pareto, nobj);
  const auto start = std::chrono::steady_clock::now();

  ParetoSummary s;
  s.algorithm = settings.algorithm;
  s.seed = spec.seed;
  s.objective_names = spec.objective.objectives;
  s.start_problem = problem;
  s.baseline = EvaluateBaseline(problem, spec);
  const SimulationProblem sp(problem, spec, s.baseline.metrics);
  s.variable_names = sp.space().names();
  const Vector baseline_fitness = sp.FitnessFromMetrics(s.baseline.metrics);
  s.baseline_objectives.assign(baseline_fitness.begin(),
                               baseline_fitness.begin() + static_cast<std::ptrdiff_t>(nobj));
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
  const json meta = {{"spec", spec.source},
                     {"problem", base_json},
                     {"seed", spec.seed},
                     {"initial", initial_x},
                     {"format", "petune-pareto-journal-1"}};
  OptimizeOptions oo;
  const std::unique_ptr<Journal> journal =
      options.journal_path.empty()
          ? nullptr
          : Journal::ForRun(options.journal_path, options.resume, meta, &oo.replay);
  ThreadPool pool(options.threads);
  const BatchEvaluator evaluator(sp, pool);
  oo.budget = spec.budget;
  oo.seed = spec.seed;
  oo.pool = &pool;
  oo.journal = journal.get();
  oo.stop = options.stop;
  oo.constraint_tolerance = options.constraint_tolerance;
  EvaluationLog log(evaluator, oo);

  // Reference point (docs/pareto.md).
  bool have_reference = !settings.reference.empty();
  if (have_reference) {
    s.reference = settings.reference;
    s.reference_rule = "spec (pareto.reference)";
  } else if (s.baseline.status == objectives::EvaluationStatus::kOk) {
    for (double b : s.baseline_objectives) s.reference.push_back(b > 0 ? 1.1 * b : 1.0);
    s.reference_rule = "1.1 x the starting design's objectives";
    have_reference = true;
  }

  std::size_t harvested = 0;
  std::int64_t generation = 0;
  auto harvest = [&] {
    const auto& records = log.records();
    for (; harvested < records.size(); ++harvested) {
      const EvaluationRecord& r = records[harvested];
      if (FrontFeasible(r, nobj, options.constraint_tolerance))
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

  const unsigned seed32 = static_cast<unsigned>(spec.seed & 0xffffffffu);
  const Vector lower = sp.space().lower(), upper = sp.space().upper();
  const std::size_t dim = lower.size();
  const Vector x0 = sp.space().Initial();
  std::vector<Vector> starts{x0};
  for (const Vector& x : initial_x) starts.push_back(x);
  // The evaluations of the initial designs are first[1], first[2], ...
  auto note_initial = [&](const std::vector<const EvaluationRecord*>& first) {
    for (std::size_t k = 1; k < first.size() && k <= options.initial_designs.size(); ++k)
      s.initial_points.push_back({options.initial_designs[k - 1].label, first[k]->index});
  };

  if (settings.algorithm == "epsilon") {
    // ε-constraint sweep: minimise objective 0 subject to objective 1 <= ε for
    // ε from 1.0 down to 0.5 x the starting design's value (objectives beyond
    // the second stay free), each from the starting design. The sub-runs
    // evaluate through `log` (LoggedEpsilonProblem), one point at a time.
    const std::vector<const EvaluationRecord*> first = log.Evaluate(starts);
    const EvaluationRecord* start_record = first.empty() ? nullptr : first[0];
    note_initial(first);
    harvest();
    const std::int64_t per = std::max<std::int64_t>(
        1, (spec.budget - log.size()) / static_cast<std::int64_t>(settings.epsilon_steps));
    MethodSpec method;
    method.name = settings.epsilon_method;
    method.initial_step = 0.2;
    const double b1 = s.baseline_objectives[1];
    ThreadPool serial(1);  // the sub-run calls the log from this thread only
    for (int k = 0; k < settings.epsilon_steps && !log.Exhausted() && !log.StopRequested(); ++k) {
      const double eps = b1 * (1.0 - 0.5 * k / (settings.epsilon_steps - 1));
      const LoggedEpsilonProblem ep(sp, log, start_record, eps, spec.metrics.failure_value);
      OptimizeOptions so;
      so.budget = std::min(per, spec.budget - log.size());
      so.seed = spec.seed + static_cast<std::uint64_t>(k);
      so.pool = &serial;
      so.stop = [&log] { return log.StopRequested() || log.Exhausted(); };
      so.constraint_tolerance = options.constraint_tolerance;
      const OptimizeSummary sub = Optimize(ep, method, x0, so);
      harvest();
      if (sub.status == "stopped") break;
    }
  } else {
    LogUdp udp;
    udp.log = &log;
    udp.nobj = nobj;
    udp.lower = lower;
    udp.upper = upper;
    udp.failure = spec.metrics.failure_value;
    udp.tolerance = options.constraint_tolerance;
    const pagmo::problem prob(udp);
    // Initial population: the starting design, the given initial designs,
    // then uniform points.
    std::mt19937_64 rng(spec.seed);
    std::vector<Vector> xs = starts;
    if (xs.size() > static_cast<std::size_t>(settings.population)) {
      s.notes.push_back("only the first " + std::to_string(settings.population - 1) +
                        " initial designs fit the population");
      xs.resize(static_cast<std::size_t>(settings.population));
    }
    while (xs.size() < static_cast<std::size_t>(settings.population)) {
      Vector x(dim);
      for (std::size_t j = 0; j < dim; ++j) {
        const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
        x[j] = lower[j] + u * (upper[j] - lower[j]);
      }
      xs.push_back(std::move(x));
    }
    const std::vector<const EvaluationRecord*> first = log.Evaluate(xs);
    pagmo::population pop(prob, 0u, seed32);
    for (std::size_t i = 0; i < first.size(); ++i) pop.push_back(xs[i], udp.Objectives(first[i]));
    note_initial(first);
    harvest();
    const auto pop_size = static_cast<std::int64_t>(settings.population);
    if (static_cast<std::int64_t>(first.size()) == pop_size) {
      pagmo::algorithm algo;
      if (settings.algorithm == "nsga2") {
        pagmo::nsga2 a(1u, 0.95, 10., 1.0 / static_cast<double>(dim), 50., seed32);
        a.set_bfe(pagmo::bfe{pagmo::member_bfe{}});
        algo = pagmo::algorithm(a);
      } else if (settings.algorithm == "nspso") {
        pagmo::nspso a(1u, 0.6, 2.0, 2.0, 1.0, 0.5, 60u, "crowding distance", false, seed32);
        a.set_bfe(pagmo::bfe{pagmo::member_bfe{}});
        algo = pagmo::algorithm(a);
      } else {
        const auto neighbours =
            static_cast<pagmo::population::size_type>(std::min<std::int64_t>(20, pop_size - 1));
        algo =
            pagmo::algorithm(pagmo::moead(1u, nobj == 2 ? "grid" : "low discrepancy", "tchebycheff",
                                          neighbours, 1.0, 0.5, 20., 0.9, 2u, true, seed32));
      }
      while (!log.StopRequested() && spec.budget - log.size() >= pop_size &&
             (settings.generations == 0 || generation <= settings.generations)) {
        pop = algo.evolve(pop);
        harvest();
      }
    }
  }

  s.history.assign(log.records().begin(), log.records().end());
  s.evaluations = log.size();
  s.replayed = log.progress().replayed;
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
    s.status = "stopped";
  else
    s.status = s.front.empty() ? "infeasible" : "front";
  return s;
}

std::string SpecHash(const json& spec) {
  const std::string text = spec.dump();  // nlohmann objects are key-sorted: canonical
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  char b[32];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

namespace {

json PointJson(const ParetoSummary& s, const ParameterSpace& space, const EvaluationRecord& r,
               std::size_t nobj) {
  json p;
  p["id"] = r.index;
  json obj = json::object();
  for (std::size_t k = 0; k < nobj; ++k)
    obj[s.objective_names[k]] = NumberOrNull(r.detail.fitness[k]);
  p["objectives"] = obj;
  json par = json::object();
  const Vector ext = space.External(r.x);
  for (std::size_t k = 0; k < ext.size(); ++k) par[s.variable_names[k]] = NumberOrNull(ext[k]);
  p["parameters"] = par;
  p["x"] = r.x;
  p["status"] = objectives::EvaluationStatusName(r.detail.evaluation.status);
  p["reason"] = r.detail.evaluation.reason;
  p["metrics"] = MetricsJson(r.detail.evaluation.metrics);
  p["margins"] = internal::CertificateMargins(p["metrics"]);
  p["design"] = r.detail.parameters;
  return p;
}

}  // namespace

json FrontJson(const ParetoSummary& s, const TuningSpec& spec) {
  const std::size_t nobj = s.objective_names.size();
  const ParameterSpace space(s.start_problem, spec.parameters);
  json j;
  j["format"] = "petune-front-1";
  j["status"] = s.status;
  j["algorithm"] = s.algorithm;
  j["seed"] = s.seed;
  j["spec_hash"] = SpecHash(spec.source);
  j["objectives"] = s.objective_names;
  j["reference"] = s.reference;
  j["reference_rule"] = s.reference_rule;
  j["hypervolume"] = s.hypervolume.empty() ? 0.0 : s.hypervolume.back().hypervolume;
  j["evaluations"] = s.evaluations;
  j["knee"] = s.knee >= 0 ? json(s.front[static_cast<std::size_t>(s.knee)].id) : json();
  j["knee_rule"] =
      "among the front points inside the reference box (all when none is): objectives scaled "
      "to [0,1] over them; the point closest to the ideal (0,...,0)";
  j["baseline"] = {{"objectives", s.baseline_objectives},
                   {"status", objectives::EvaluationStatusName(s.baseline.status)},
                   {"metrics", MetricsJson(s.baseline.metrics)}};
  j["problem"] = io::ProblemToJson(s.start_problem);
  j["spec"] = spec.source;
  json points = json::array();
  for (const ParetoPoint& p : s.front)
    points.push_back(PointJson(s, space, s.history[static_cast<std::size_t>(p.id)], nobj));
  j["points"] = points;
  json initial = json::array();
  for (const auto& [label, id] : s.initial_points) {
    const EvaluationRecord& r = s.history[static_cast<std::size_t>(id)];
    json o = json::object();
    for (std::size_t k = 0; k < nobj && k < r.detail.fitness.size(); ++k)
      o[s.objective_names[k]] = NumberOrNull(r.detail.fitness[k]);
    const bool on_front = std::any_of(s.front.begin(), s.front.end(),
                                      [&](const ParetoPoint& p) { return p.id == id; });
    initial.push_back({{"label", label},
                       {"id", id},
                       {"status", objectives::EvaluationStatusName(r.detail.evaluation.status)},
                       {"objectives", o},
                       {"on_front", on_front}});
  }
  j["initial_designs"] = initial;
  j["notes"] = s.notes;
  json li = json::array();
  for (std::int64_t i : s.least_infeasible)
    li.push_back(PointJson(s, space, s.history[static_cast<std::size_t>(i)], nobj));
  j["least_infeasible"] = li;
  return j;
}

void WriteFrontCsv(const std::string& path, const ParetoSummary& s, const TuningSpec& spec) {
  std::ofstream out(path);
  if (!out) throw Error("cannot write " + path);
  const std::size_t nobj = s.objective_names.size();
  const ParameterSpace space(s.start_problem, spec.parameters);
  const std::vector<std::string> margins{"margin_T", "margin_Ts"};
  out << "id,knee";
  for (const std::string& n : s.objective_names) out << "," << n;
  for (const std::string& n : s.variable_names) out << "," << n;
  for (const std::string& n : margins) out << "," << n;
  out << "\n";
  for (std::size_t i = 0; i < s.front.size(); ++i) {
    const EvaluationRecord& r = s.history[static_cast<std::size_t>(s.front[i].id)];
    out << r.index << "," << (static_cast<std::int64_t>(i) == s.knee ? 1 : 0);
    for (std::size_t k = 0; k < nobj; ++k) out << "," << Fmt(r.detail.fitness[k]);
    for (double v : space.External(r.x)) out << "," << Fmt(v);
    for (const std::string& n : margins)
      out << "," << Fmt(MetricOrNaN(r.detail.evaluation.metrics, n));
    out << "\n";
  }
}

void WriteHypervolumeCsv(const std::string& path, const ParetoSummary& s) {
  std::ofstream out(path);
  if (!out) throw Error("cannot write " + path);
  out << "generation,evaluations,front_size,hypervolume\n";
  for (const HypervolumeEntry& e : s.hypervolume)
    out << e.generation << "," << e.evaluations << "," << e.front_size << "," << Fmt(e.hypervolume)
        << "\n";
}

const json& PickFrontPoint(const json& front, const std::string& pick) {
  if (!front.contains("points") || !front["points"].is_array() || front["points"].empty())
    throw InputError("front.json", "the front is empty");
  const json& points = front["points"];
  auto by_id = [&](std::int64_t id) -> const json& {
    for (const json& p : points)
      if (p["id"].get<std::int64_t>() == id) return p;
    throw InputError("--pick", "no front point with id " + std::to_string(id));
  };
  if (pick == "knee") {
    if (front["knee"].is_null()) throw InputError("--pick", "the front has no knee");
    return by_id(front["knee"].get<std::int64_t>());
  }
  if (pick.rfind("best:", 0) == 0) {
    const std::string metric = pick.substr(5);
    const json* best = nullptr;
    for (const json& p : points) {
      if (!p["metrics"].contains(metric))
        throw InputError("--pick", "unknown metric '" + metric + "'");
      const json& v = p["metrics"][metric];
      if (!v.is_number()) continue;
      if (best == nullptr || v.get<double>() < (*best)["metrics"][metric].get<double>()) best = &p;
    }
    if (best == nullptr) throw InputError("--pick", "no point has a value of '" + metric + "'");
    return *best;
  }
  std::size_t used = 0;
  long long id = 0;
  try {
    id = std::stoll(pick, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != pick.size())
    throw InputError("--pick", "expected knee, best:METRIC or a point id, got '" + pick + "'");
  return by_id(id);
}

json PointProblemJson(const json& front, const json& point) {
  json problem = front["problem"];
  problem["design"] = point["design"];
  return problem;
}

json PointProvenance(const json& front, const json& point, const std::string& version) {
  return {{"petune_version", version},   {"spec_hash", front.value("spec_hash", "")},
          {"seed", front["seed"]},       {"algorithm", front["algorithm"]},
          {"point_id", point["id"]},     {"objectives", point["objectives"]},
          {"metrics", point["metrics"]}, {"certificate_margins", point["margins"]}};
}

}  // namespace petune::tuning
