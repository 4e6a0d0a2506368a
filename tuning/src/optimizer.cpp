#include "petune/tuning/optimizer.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <random>

#include "petune/core/errors.hpp"

namespace petune::tuning {

Vector RunCeres(EvaluationLog& log, const MethodSpec& method, const Vector& x0,
                std::string* message);  // ceres_tuning.cpp

namespace {

constexpr double kHuge = 1e300;

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// ---------------------------------------------------------------------------
// NLopt. The C callbacks never let an exception cross NLopt: they store it,
// force-stop the solver and Optimize rethrows it afterwards.

struct NloptData {
  EvaluationLog* log = nullptr;
  nlopt_opt opt = nullptr;  // the outermost solver (force_stop reaches its children)
  std::size_t nobj = 1, nic = 0;
  Vector last_x, last_fitness;
  std::exception_ptr error;
  bool out_of_budget = false;
};

// Evaluates x (once: objective and constraints of one point share it).
const Vector* FitnessAt(NloptData* d, unsigned n, const double* x) {
  if (d->error || d->out_of_budget) return nullptr;
  const Vector xv(x, x + n);
  if (!d->last_x.empty() && d->last_x == xv) return &d->last_fitness;
  try {
    const std::vector<const EvaluationRecord*> r = d->log->Evaluate({xv});
    if (r.empty()) {
      d->out_of_budget = true;
      nlopt_force_stop(d->opt);
      return nullptr;
    }
    d->last_x = xv;
    d->last_fitness = r[0]->detail.fitness;
    return &d->last_fitness;
  } catch (...) {
    d->error = std::current_exception();
    nlopt_force_stop(d->opt);
    return nullptr;
  }
}

double NloptObjective(unsigned n, const double* x, double* grad, void* data) {
  auto* d = static_cast<NloptData*>(data);
  if (grad != nullptr) std::fill(grad, grad + n, 0.0);  // derivative-free algorithms only
  const Vector* f = FitnessAt(d, n, x);
  return f == nullptr ? kHuge : (*f)[0];
}

void NloptConstraints(unsigned m, double* result, unsigned n, const double* x, double* grad,
                      void* data) {
  auto* d = static_cast<NloptData*>(data);
  if (grad != nullptr) std::fill(grad, grad + static_cast<std::size_t>(m) * n, 0.0);
  const Vector* f = FitnessAt(d, n, x);
  for (unsigned k = 0; k < m; ++k) result[k] = f == nullptr ? kHuge : (*f)[d->nobj + k];
}

struct AlgorithmInfo {
  const char* name;
  nlopt_algorithm algorithm;
  bool constraints;  // inequality constraints natively
  bool global;
};

const AlgorithmInfo kAlgorithms[] = {
    {"cobyla", NLOPT_LN_COBYLA, true, false},
    {"bobyqa", NLOPT_LN_BOBYQA, false, false},
    {"neldermead", NLOPT_LN_NELDERMEAD, false, false},
    {"sbplx", NLOPT_LN_SBPLX, false, false},
    {"direct_l", NLOPT_GN_DIRECT_L, false, true},
    {"crs2", NLOPT_GN_CRS2_LM, false, true},
    {"isres", NLOPT_GN_ISRES, true, true},
    {"mlsl", NLOPT_G_MLSL_LDS, false, true},
};

const AlgorithmInfo* FindAlgorithm(const std::string& name) {
  for (const AlgorithmInfo& a : kAlgorithms)
    if (name == a.name) return &a;
  return nullptr;
}

class Opt {
 public:
  Opt(nlopt_algorithm a, unsigned n) : opt_(nlopt_create(a, n)) {
    if (opt_ == nullptr) throw Error("NLopt: cannot create the solver");
  }
  ~Opt() { nlopt_destroy(opt_); }
  Opt(const Opt&) = delete;
  Opt& operator=(const Opt&) = delete;
  nlopt_opt get() const { return opt_; }

 private:
  nlopt_opt opt_;
};

void Configure(nlopt_opt opt, const TuningProblem& problem, const MethodSpec& m,
               std::int64_t maxeval) {
  const auto [lb, ub] = problem.get_bounds();
  nlopt_set_lower_bounds(opt, lb.data());
  nlopt_set_upper_bounds(opt, ub.data());
  Vector step(lb.size());
  for (std::size_t k = 0; k < lb.size(); ++k) step[k] = m.initial_step * (ub[k] - lb[k]);
  nlopt_set_initial_step(opt, step.data());
  if (m.xtol_rel > 0) nlopt_set_xtol_rel(opt, m.xtol_rel);
  if (m.ftol_rel > 0) nlopt_set_ftol_rel(opt, m.ftol_rel);
  if (m.population > 0) nlopt_set_population(opt, static_cast<unsigned>(m.population));
  nlopt_set_maxeval(opt, static_cast<int>(std::min<std::int64_t>(maxeval, 1 << 30)));
}

std::string RunNlopt(EvaluationLog& log, const MethodSpec& m, const Vector& x0, std::uint64_t seed,
                     std::int64_t budget) {
  const TuningProblem& problem = log.problem();
  const AlgorithmInfo* info = FindAlgorithm(m.name);
  const unsigned n = static_cast<unsigned>(x0.size());
  const std::size_t nic = problem.get_nic();
  const std::int64_t local_budget =
      m.local_budget > 0 ? m.local_budget : std::max<std::int64_t>(budget / 10, 20);
  const bool auglag = nic > 0 && !info->constraints;

  // Build inside out: the algorithm (with MLSL's local solver), then AUGLAG around it.
  Opt algorithm(info->algorithm, n);
  Configure(algorithm.get(), problem, m, auglag ? local_budget : budget);
  std::unique_ptr<Opt> local;
  if (info->algorithm == NLOPT_G_MLSL_LDS) {
    const AlgorithmInfo* li = FindAlgorithm(m.local);
    local = std::make_unique<Opt>(li->algorithm, n);
    Configure(local->get(), problem, m, local_budget);
    if (m.xtol_rel <= 0) nlopt_set_xtol_rel(local->get(), 1e-6);
    nlopt_set_local_optimizer(algorithm.get(), local->get());
  }
  std::unique_ptr<Opt> outer;
  if (auglag) {
    outer = std::make_unique<Opt>(NLOPT_AUGLAG, n);
    Configure(outer->get(), problem, m, budget);
    nlopt_set_local_optimizer(outer->get(), algorithm.get());
  }
  nlopt_opt top = outer ? outer->get() : algorithm.get();

  NloptData data;
  data.log = &log;
  data.opt = top;
  data.nobj = problem.get_nobj();
  data.nic = nic;
  nlopt_set_min_objective(top, NloptObjective, &data);
  if (nic > 0) {
    const Vector tol(nic, 0.0);
    nlopt_add_inequality_mconstraint(top, static_cast<unsigned>(nic), NloptConstraints, &data,
                                     tol.data());
  }
  nlopt_srand(seed);  // CRS2, ISRES, MLSL: reproducible from the run's seed
  Vector x = x0;
  double f = 0.0;
  const nlopt_result rc = nlopt_optimize(top, x.data(), &f);
  if (data.error) std::rethrow_exception(data.error);
  switch (rc) {
    case NLOPT_SUCCESS:
      return "success";
    case NLOPT_STOPVAL_REACHED:
      return "stopval reached";
    case NLOPT_FTOL_REACHED:
      return "ftol reached";
    case NLOPT_XTOL_REACHED:
      return "xtol reached";
    case NLOPT_MAXEVAL_REACHED:
      return "maxeval reached";
    case NLOPT_MAXTIME_REACHED:
      return "maxtime reached";
    case NLOPT_FORCED_STOP:
      return data.out_of_budget ? "budget or stop" : "forced stop";
    case NLOPT_ROUNDOFF_LIMITED:
      return "roundoff limited";
    default:
      return std::string("NLopt failure: ") + nlopt_result_to_string(rc);
  }
}

// ---------------------------------------------------------------------------
// Uniform random search in batches (the batches run on the thread pool).

double Unit(std::mt19937_64& engine) { return static_cast<double>(engine() >> 11) * 0x1.0p-53; }

std::string RunRandom(EvaluationLog& log, const MethodSpec& m, const Vector& x0,
                      std::uint64_t seed) {
  const auto [lb, ub] = log.problem().get_bounds();
  std::mt19937_64 engine(seed);
  const std::size_t batch = m.batch > 0 ? static_cast<std::size_t>(m.batch) : 32;
  bool first = m.start_at_initial;
  while (!log.Exhausted()) {
    std::vector<Vector> xs;
    for (std::size_t b = 0; b < batch; ++b) {
      if (first) {
        xs.push_back(x0);
        first = false;
        continue;
      }
      Vector x(lb.size());
      for (std::size_t k = 0; k < x.size(); ++k) x[k] = lb[k] + (ub[k] - lb[k]) * Unit(engine);
      xs.push_back(std::move(x));
    }
    if (log.Evaluate(xs).size() < xs.size()) break;
  }
  return "sampled";
}

}  // namespace

bool OptimizeOptions::IsValid(std::string* error) const {
  if (budget <= 0) {
    *error = "budget must be positive";
    return false;
  }
  if (pool == nullptr) {
    *error = "a thread pool is required";
    return false;
  }
  if (!(constraint_tolerance >= 0)) {
    *error = "constraint_tolerance must be >= 0";
    return false;
  }
  return true;
}

EvaluationLog::EvaluationLog(const BatchEvaluator& evaluator, const OptimizeOptions& options)
    : evaluator_(evaluator), options_(options), start_(std::chrono::steady_clock::now()) {}

bool EvaluationLog::Exhausted() const { return stopped_ || size() >= options_.budget; }

bool EvaluationLog::Better(const Vector& a, const Vector& b) const {
  const std::size_t nobj = problem().get_nobj();
  const double va = ConstraintViolation(a, nobj), vb = ConstraintViolation(b, nobj);
  const bool fa = va <= options_.constraint_tolerance * problem().get_nic();
  const bool fb = vb <= options_.constraint_tolerance * problem().get_nic();
  if (fa != fb) return fa;
  if (fa) return a[0] < b[0];
  return va < vb;
}

Progress EvaluationLog::progress() const {
  Progress p;
  p.done = size();
  p.budget = options_.budget;
  p.replayed = replayed_;
  if (const EvaluationRecord* b = best()) {
    p.has_best = true;
    p.best_objective = b->detail.fitness[0];
    p.best_feasible = ConstraintViolation(b->detail.fitness, problem().get_nobj()) <=
                      options_.constraint_tolerance * problem().get_nic();
  }
  p.elapsed = Seconds(start_);
  const double fresh = static_cast<double>(p.done - p.replayed);
  p.per_second = p.elapsed > 0 ? fresh / p.elapsed : 0.0;
  p.eta = p.per_second > 0 ? (p.budget - p.done) / p.per_second : 0.0;
  return p;
}

std::vector<const EvaluationRecord*> EvaluationLog::Evaluate(const std::vector<Vector>& xs) {
  std::vector<const EvaluationRecord*> out;
  if (Exhausted()) return out;
  if (options_.stop && options_.stop()) {
    stopped_ = true;
    return out;
  }
  const std::size_t n = static_cast<std::size_t>(
      std::min<std::int64_t>(static_cast<std::int64_t>(xs.size()), options_.budget - size()));
  const std::int64_t first = size();
  std::vector<Vector> fresh;
  std::vector<std::size_t> fresh_at;
  for (std::size_t k = 0; k < n; ++k) {
    const std::int64_t index = first + static_cast<std::int64_t>(k);
    if (index < static_cast<std::int64_t>(options_.replay.size())) {
      if (options_.replay[index].x != xs[k])
        throw Error("resume: evaluation " + std::to_string(index) +
                    " differs from the journal (the spec, the problem or petune changed)");
    } else {
      fresh.push_back(xs[k]);
      fresh_at.push_back(k);
    }
  }
  std::vector<EvaluationDetail> computed = evaluator_.Evaluate(fresh);
  std::size_t next = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::int64_t index = first + static_cast<std::int64_t>(k);
    EvaluationRecord r;
    if (next < fresh_at.size() && fresh_at[next] == k) {
      r.index = index;
      r.x = xs[k];
      r.detail = std::move(computed[next]);
      r.wall_time = r.detail.wall_time;
      r.seed = options_.seed;
      ++next;
      if (options_.journal != nullptr) options_.journal->Append(r);
    } else {
      r = options_.replay[index];
      ++replayed_;
    }
    records_.push_back(std::move(r));
    const EvaluationRecord& rec = records_.back();
    if (best_ < 0 || Better(rec.detail.fitness, records_[best_].detail.fitness)) best_ = index;
    if (options_.on_evaluation) options_.on_evaluation(rec, progress());
    out.push_back(&rec);
  }
  return out;
}

std::string OptimizeSummary::BriefReport() const {
  char b[256];
  std::snprintf(b, sizeof b, "%s: %s after %lld evaluations (%lld replayed), best #%lld f = %.6g%s",
                method.c_str(), status.c_str(), static_cast<long long>(evaluations),
                static_cast<long long>(replayed), static_cast<long long>(best_index),
                best_fitness.empty() ? 0.0 : best_fitness[0],
                best_feasible ? " (feasible)" : (best_fitness.empty() ? "" : " (infeasible)"));
  return b;
}

const std::vector<std::string>& MethodNames() {
  static const std::vector<std::string> names = {"cobyla",   "bobyqa", "neldermead", "sbplx",
                                                 "direct_l", "crs2",   "isres",      "mlsl",
                                                 "random",   "ceres"};
  return names;
}

OptimizeSummary Optimize(const TuningProblem& problem, const MethodSpec& method, const Vector& x0,
                         const OptimizeOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("options", error);
  const auto [lb, ub] = problem.get_bounds();
  if (x0.size() != lb.size()) throw InputError("x0", "wrong dimension");
  const bool nlopt = FindAlgorithm(method.name) != nullptr;
  if (!nlopt && method.name != "random" && method.name != "ceres")
    throw InputError("method.name", "unknown method '" + method.name + "'");
  if (method.name == "mlsl" && FindAlgorithm(method.local) == nullptr)
    throw InputError("method.local", "unknown local solver '" + method.local + "'");
  if (method.name == "ceres" && !problem.has_residuals())
    throw InputError("method.name", "ceres needs a least-squares problem (residuals)");

  OptimizeSummary s;
  s.method = method.name;
  const auto start = std::chrono::steady_clock::now();
  BatchEvaluator evaluator(problem, *options.pool);
  EvaluationLog log(evaluator, options);
  if (nlopt) {
    s.message = RunNlopt(log, method, x0, options.seed, options.budget);
  } else if (method.name == "random") {
    s.message = RunRandom(log, method, x0, options.seed);
  } else {
    RunCeres(log, method, x0, &s.message);
  }
  s.wall_time = Seconds(start);
  s.evaluations = log.size();
  s.replayed = log.progress().replayed;
  if (const EvaluationRecord* b = log.best()) {
    s.best_index = b->index;
    s.best_x = b->x;
    s.best_fitness = b->detail.fitness;
    s.best_feasible = log.progress().best_feasible;
  }
  s.history.assign(log.records().begin(), log.records().end());
  if (log.StopRequested()) {
    s.status = "stopped";
  } else if (log.size() >= options.budget) {
    s.status = "budget exhausted";
  } else {
    s.status = "converged";
  }
  return s;
}

}  // namespace petune::tuning
