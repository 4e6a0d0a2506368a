#include "petune/search/optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <random>

#include "methods/registry.hpp"
#include "petune/core/errors.hpp"
#include "petune/search/internal/journal.hpp"

namespace petune::tuning {

namespace {

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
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

bool EvaluationLog::Feasible(const EvaluationRecord& r) const {
  return tuning::Feasible(r.detail, problem().get_nobj(), options_.constraint_tolerance);
}

bool EvaluationLog::Better(const EvaluationRecord& a, const EvaluationRecord& b) const {
  return BetterEvaluation(a.detail, b.detail, problem().get_nobj(), options_.constraint_tolerance);
}

Progress EvaluationLog::progress() const {
  Progress p;
  p.done = size();
  p.budget = options_.budget;
  p.replayed = replayed_;
  if (const EvaluationRecord* b = best()) {
    p.has_best = true;
    p.best_index = b->index;
    p.best_objective = b->detail.fitness[0];
    p.best_feasible = Feasible(*b);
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
      const EvaluationRecord& stored = options_.replay[index];
      if (stored.detail.fitness.size() != problem().get_nobj() + problem().get_nic())
        throw InputError("--resume",
                         "evaluation " + std::to_string(index) + " of the journal is damaged (" +
                             std::to_string(stored.detail.fitness.size()) +
                             " fitness values, expected " +
                             std::to_string(problem().get_nobj() + problem().get_nic()) + ")");
      if (stored.x != xs[k])
        throw Error("resume: evaluation " + std::to_string(index) +
                    " differs from the journal (the spec, the problem or petune changed)");
    } else {
      fresh.push_back(xs[k]);
      fresh_at.push_back(k);
    }
  }
  std::vector<EvaluationDetail> computed;
  try {
    computed = evaluator_.Evaluate(fresh);
  } catch (const Cancelled&) {
    // Ctrl-C reached inside a simulation: the batch is no evaluation (none
    // of it is journalled; a resume simulates it again).
    stopped_ = true;
    return out;
  }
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
    if (best_ < 0 || Better(rec, records_[best_])) best_ = index;
    if (options_.on_evaluation) options_.on_evaluation(rec, progress());
    out.push_back(&rec);
  }
  return out;
}

const char* OptimizeStatusName(OptimizeStatus status) {
  switch (status) {
    case OptimizeStatus::kNotRun:
      return "not run";
    case OptimizeStatus::kBudgetExhausted:
      return "budget exhausted";
    case OptimizeStatus::kConverged:
      return "converged";
    case OptimizeStatus::kStopped:
      return "stopped";
  }
  return "not run";
}

std::string OptimizeSummary::BriefReport() const {
  char b[256];
  const int n =
      std::snprintf(b, sizeof b, "%s: %s after %lld evaluations (%lld replayed), ", method.c_str(),
                    OptimizeStatusName(status), static_cast<long long>(evaluations),
                    static_cast<long long>(replayed));
  std::string report(b, static_cast<std::size_t>(std::max(0, std::min(n, int{sizeof b} - 1))));
  // Nothing evaluated has no best (it read "best #-1 f = 0").
  if (best_index < 0 || best_fitness.empty()) return report + "no best design yet";
  std::snprintf(b, sizeof b, "best #%lld f = %.6g%s", static_cast<long long>(best_index),
                best_fitness[0], best_feasible ? " (feasible)" : " (infeasible)");
  return report + b;
}

const std::vector<std::string>& LocalMethodNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const internal::MethodEntry& m : internal::Methods())
      if (internal::IsNloptLocal(m.name)) out.emplace_back(m.name);
    return out;
  }();
  return names;
}

const std::vector<std::string>& MethodNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const internal::MethodEntry& m : internal::Methods()) out.emplace_back(m.name);
    return out;
  }();
  return names;
}

OptimizeSummary Optimize(const TuningProblem& problem, const MethodSpec& method, const Vector& x0,
                         const OptimizeOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("options", error);
  const auto [lb, ub] = problem.get_bounds();
  if (x0.size() != lb.size()) throw InputError("x0", "wrong dimension");
  const internal::MethodEntry* entry = internal::FindMethod(method.name);
  if (entry == nullptr) throw InputError("method.name", "unknown method '" + method.name + "'");

  OptimizeSummary s;
  s.method = method.name;
  const auto start = std::chrono::steady_clock::now();
  BatchEvaluator evaluator(problem, *options.pool, options.backend);
  EvaluationLog log(evaluator, options);
  internal::MethodRun run{*entry,
                          log,
                          method,
                          x0,
                          options.seed,
                          options.budget,
                          options.planned_budget > 0 ? options.planned_budget : options.budget,
                          options.constraint_tolerance};
  s.message = entry->run(run);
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
    s.status = OptimizeStatus::kStopped;
  } else if (log.size() >= options.budget) {
    s.status = OptimizeStatus::kBudgetExhausted;
  } else {
    s.status = OptimizeStatus::kConverged;
  }
  return s;
}

}  // namespace petune::tuning
