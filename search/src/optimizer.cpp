#include "petune/search/optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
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

void EvaluationLog::CheckReplay(std::int64_t index, const Vector& x) const {
  const EvaluationRecord& stored = options_.replay[static_cast<std::size_t>(index)];
  if (stored.detail.fitness.size() != problem().get_nobj() + problem().get_nic())
    throw InputError("--resume",
                     "evaluation " + std::to_string(index) + " of the journal is damaged (" +
                         std::to_string(stored.detail.fitness.size()) +
                         " fitness values, expected " +
                         std::to_string(problem().get_nobj() + problem().get_nic()) + ")");
  if (stored.x != x)
    throw Error("resume: evaluation " + std::to_string(index) +
                " differs from the journal (the spec, the problem or petune changed)");
}

const EvaluationRecord& EvaluationLog::Record(EvaluationRecord r, bool fresh) {
  if (fresh) {
    r.wall_time = r.detail.wall_time;
    r.seed = options_.seed;
    if (options_.journal != nullptr) options_.journal->Append(r);
  } else {
    ++replayed_;
  }
  records_.push_back(std::move(r));
  const EvaluationRecord& rec = records_.back();
  if (best_ < 0 || Better(rec, records_[static_cast<std::size_t>(best_)])) best_ = rec.index;
  if (options_.on_evaluation) options_.on_evaluation(rec, progress());
  return rec;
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
      CheckReplay(index, xs[k]);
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
    if (next < fresh_at.size() && fresh_at[next] == k) {
      EvaluationRecord r;
      r.index = index;
      r.x = xs[k];
      r.detail = std::move(computed[next]);
      ++next;
      out.push_back(&Record(std::move(r), true));
    } else {
      out.push_back(&Record(options_.replay[static_cast<std::size_t>(index)], false));
    }
  }
  return out;
}

std::int64_t EvaluationLog::EvaluateSteady(
    std::int64_t count, std::int64_t lag, const std::function<Vector(std::int64_t)>& propose,
    const std::function<void(const EvaluationRecord&)>& accept) {
  if (lag < 1) throw InputError("lag", "must be >= 1");
  if (Exhausted() || count <= 0) return 0;
  if (options_.stop && options_.stop()) {
    stopped_ = true;
    return 0;
  }
  const std::int64_t n = std::min(count, options_.budget - size());
  const std::int64_t first = size();
  const auto replayed_until = static_cast<std::int64_t>(options_.replay.size());
  // Points proposed and not yet accepted (k from `accepted` on), with their
  // results once known.
  struct Slot {
    Vector x;
    bool done = false;
    EvaluationDetail detail;
    std::exception_ptr error;
  };
  std::deque<Slot> window;
  std::int64_t proposed = 0, accepted = 0;
  std::exception_ptr failure;
  bool go = true;
  // The fixed order: a proposal as soon as fewer than `lag` are outstanding,
  // then the oldest outstanding result when it is known.
  auto advance = [&](std::vector<StreamWork>& hand_out) {
    for (;;) {
      while (proposed < n && proposed - accepted < lag) {
        Slot slot;
        slot.x = propose(proposed);
        const std::int64_t index = first + proposed;
        if (index < replayed_until) {
          CheckReplay(index, slot.x);
          slot.done = true;
        } else {
          hand_out.push_back({proposed, slot.x});
        }
        window.push_back(std::move(slot));
        ++proposed;
      }
      if (window.empty() || !window.front().done) return;
      Slot& slot = window.front();
      if (slot.error) {
        try {
          std::rethrow_exception(slot.error);
        } catch (const Cancelled&) {
          stopped_ = true;  // Ctrl-C inside a simulation: nothing more is journalled
        } catch (...) {
          failure = slot.error;
        }
        go = false;
        return;
      }
      const std::int64_t index = first + accepted;
      const EvaluationRecord* rec = nullptr;
      if (index < replayed_until) {
        rec = &Record(options_.replay[static_cast<std::size_t>(index)], false);
      } else {
        EvaluationRecord r;
        r.index = index;
        r.x = std::move(slot.x);
        r.detail = std::move(slot.detail);
        rec = &Record(std::move(r), true);
      }
      window.pop_front();
      ++accepted;
      accept(*rec);
    }
  };
  try {
    evaluator_.Stream([&](std::vector<StreamResult>& arrived, std::vector<StreamWork>& hand_out) {
      for (StreamResult& r : arrived) {
        Slot& slot = window[static_cast<std::size_t>(r.ticket - accepted)];
        slot.done = true;
        slot.detail = std::move(r.detail);
        slot.error = r.error;
      }
      if (go && options_.stop && options_.stop()) {
        stopped_ = true;
        go = false;
      }
      if (go) advance(hand_out);
      return go && accepted < n;
    });
  } catch (const Cancelled&) {
    stopped_ = true;  // the backend was interrupted: what was in flight is lost
  }
  if (failure) std::rethrow_exception(failure);
  return accepted;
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
