// tune's memetic method (docs/tuning.md, "memetic"): `chains` local solves
// side by side. Each chain runs a local NLopt solver (AUGLAG around it for
// constraints, as tune's local methods do) for a segment of evaluations,
// then restarts from the best point of the run or of its own, kicked along
// one of the problem's coordinate groups (TuningProblem::coordinate_groups:
// all followers of one parameter, or one follower's thresholds), which
// moves several variables by up to a decade at once, as the good designs
// do. The chains run in lock-step rounds: each live chain asks for one
// point, the round is evaluated as one batch on the pool (every thread
// busy), in chain order, and each chain sees only its own answers, so a run
// is the same for a seed on any thread count and replays from its journal.
// RunLocalSolves (petune/search/local_solves.hpp; petune pareto's
// refinement stage) runs its solves on the same rounds.
#include <nlopt.h>

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "nlopt_support.hpp"
#include "petune/core/errors.hpp"
#include "petune/search/local_solves.hpp"
#include "registry.hpp"

namespace petune::tuning::internal {

constexpr double kHugeValue = 1e300;

// The lock-step rounds of the chains (see the file comment).
class Rounds {
 public:
  Rounds(EvaluationLog& log, std::size_t chains) : log_(log), slots_(chains) {}

  // A chain's point: blocks until its round is evaluated. nullptr when the
  // run has no more evaluations (budget, stop, an error elsewhere).
  const EvaluationRecord* Ask(std::size_t chain, const Vector& x) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (closed_) return nullptr;
    Slot& slot = slots_[chain];
    slot.x = x;
    slot.state = State::kWaiting;
    to_coordinator_.notify_one();
    to_chains_.wait(lock, [&] { return slot.state == State::kAnswered; });
    slot.state = State::kRunning;
    return slot.result;
  }

  // A chain's thread ends (error: what it threw, else null).
  void Finish(std::size_t chain, std::exception_ptr error) {
    std::lock_guard<std::mutex> lock(mutex_);
    slots_[chain].state = State::kDone;
    slots_[chain].error = error;
    if (error) closed_ = true;
    to_coordinator_.notify_one();
  }

  bool closed() {
    std::lock_guard<std::mutex> lock(mutex_);
    return closed_;
  }

  // Runs body(k) for every slot k on a thread of its own (its points through
  // Ask) while this thread evaluates the rounds; returns when every body has
  // returned, rethrowing the first error (Drive's order).
  void Run(const std::function<void(std::size_t)>& body) {
    std::vector<std::thread> threads;
    for (std::size_t k = 0; k < slots_.size(); ++k)
      threads.emplace_back([&, k] {
        std::exception_ptr error;
        try {
          body(k);
        } catch (...) {
          error = std::current_exception();
        }
        Finish(k, error);
      });
    std::exception_ptr error;
    try {
      Drive();
    } catch (...) {
      error = std::current_exception();
    }
    for (std::thread& t : threads) t.join();
    if (error) std::rethrow_exception(error);
  }

 private:
  // The coordinator: evaluates rounds until every chain has finished, then
  // rethrows the first error (the log's, else the lowest chain's).
  void Drive() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      to_coordinator_.wait(lock, [&] {
        return std::none_of(slots_.begin(), slots_.end(), [](const Slot& s) {
          // An answered chain has not resumed yet: it runs.
          return s.state == State::kRunning || s.state == State::kAnswered;
        });
      });
      std::vector<std::size_t> waiting;
      for (std::size_t k = 0; k < slots_.size(); ++k)
        if (slots_[k].state == State::kWaiting) waiting.push_back(k);
      if (waiting.empty()) break;
      std::vector<const EvaluationRecord*> results;
      if (!closed_) {
        std::vector<Vector> xs;
        for (std::size_t k : waiting) xs.push_back(slots_[k].x);
        // No chain runs while the round is evaluated (all of them wait), so
        // the log is written here alone and read by the chains only between
        // rounds.
        lock.unlock();
        try {
          results = log_.Evaluate(xs);
        } catch (...) {
          log_error_ = std::current_exception();
        }
        lock.lock();
        if (results.size() < xs.size()) closed_ = true;
      }
      for (std::size_t i = 0; i < waiting.size(); ++i) {
        Slot& slot = slots_[waiting[i]];
        slot.result = i < results.size() ? results[i] : nullptr;
        slot.state = State::kAnswered;
      }
      to_chains_.notify_all();
    }
    if (log_error_) std::rethrow_exception(log_error_);
    for (const Slot& s : slots_)
      if (s.error) std::rethrow_exception(s.error);
  }

  enum class State { kRunning, kWaiting, kAnswered, kDone };
  struct Slot {
    State state = State::kRunning;
    Vector x;
    const EvaluationRecord* result = nullptr;
    std::exception_ptr error;
  };
  EvaluationLog& log_;
  std::vector<Slot> slots_;
  std::mutex mutex_;
  std::condition_variable to_coordinator_, to_chains_;
  bool closed_ = false;
  std::exception_ptr log_error_;
};

namespace {

// A kick's size (fraction of each range) and the odds that a restart
// starts at the run's best rather than the chain's own.
constexpr double kKickLow = 0.1, kKickHigh = 0.4;
constexpr double kFromRunBest = 0.5;

struct MemeticSettings {
  const NloptTraits* local = nullptr;
  std::int64_t segment = 0;       // evaluations of a chain between kicks
  std::int64_t local_budget = 0;  // AUGLAG's subsidiary solves
  double penalty = 0.0;           // > 0: minimise f + penalty · violation (no AUGLAG)
};

// One chain: its local solves, its best point and its random numbers.
class Chain {
 public:
  Chain(std::size_t index, Rounds& rounds, const EvaluationLog& log, const MethodSpec& method,
        const MemeticSettings& settings, std::uint64_t seed)
      : index_(index),
        rounds_(rounds),
        log_(log),
        method_(method),
        settings_(settings),
        engine_(seed ^ (0x9E3779B97F4A7C15ull * (index + 1))) {
    const auto bounds = log.problem().get_bounds();
    lower_ = bounds.first;
    upper_ = bounds.second;
    groups_ = log.problem().coordinate_groups();
    if (groups_.empty())
      for (std::size_t k = 0; k < lower_.size(); ++k) groups_.push_back({k});
  }

  void Run(const Vector& x0) {
    Vector start = index_ == 0 ? x0 : Kick(x0);
    while (!rounds_.closed()) {
      Solve(start);
      if (rounds_.closed() || best_ == nullptr) break;
      const EvaluationRecord* run_best = log_.best();
      const bool from_run = run_best != nullptr && Uniform01() < kFromRunBest;
      start = Kick(from_run ? run_best->x : best_->x);
      ++restarts_;
    }
  }

  std::int64_t restarts() const { return restarts_; }

 private:
  double Uniform01() { return std::uniform_real_distribution<double>(0.0, 1.0)(engine_); }

  // x moved along one coordinate group: every member by the same fraction
  // of its range (a decade of a log-scaled threshold is a third of
  // [0.05, 50]), up or down; sometimes along two groups.
  Vector Kick(Vector x) {
    const int moves = Uniform01() < 0.3 ? 2 : 1;
    for (int m = 0; m < moves; ++m) {
      const std::vector<std::size_t>& group =
          groups_[std::uniform_int_distribution<std::size_t>(0, groups_.size() - 1)(engine_)];
      const double size = kKickLow + (kKickHigh - kKickLow) * Uniform01();
      const double sign = Uniform01() < 0.5 ? -1.0 : 1.0;
      for (std::size_t k : group) {
        double v = x[k] + sign * size * (upper_[k] - lower_[k]);
        // Reflect once at the bound, so that a kick away from a bound moves.
        if (v > upper_[k]) v = std::max(lower_[k], 2 * upper_[k] - v);
        if (v < lower_[k]) v = std::min(upper_[k], 2 * lower_[k] - v);
        x[k] = v;
      }
    }
    return x;
  }

  struct SolveData {
    Chain* chain = nullptr;
    nlopt_opt top = nullptr;
    Vector last_x, last_fitness;
    bool ended = false;
    double penalty = 0.0;  // > 0: the objective is f + penalty · violation
  };

  const Vector* FitnessAt(SolveData* d, unsigned n, const double* x) {
    if (d->ended) return nullptr;
    const Vector xv(x, x + n);
    if (!d->last_x.empty() && d->last_x == xv) return &d->last_fitness;
    const EvaluationRecord* r = rounds_.Ask(index_, xv);
    if (r == nullptr) {
      d->ended = true;
      nlopt_force_stop(d->top);
      return nullptr;
    }
    if (best_ == nullptr || log_.Better(*r, *best_)) best_ = r;
    d->last_x = xv;
    d->last_fitness = r->detail.fitness;
    return &d->last_fitness;
  }

  static double Objective(unsigned n, const double* x, double* grad, void* data) {
    auto* d = static_cast<SolveData*>(data);
    if (grad != nullptr) std::fill(grad, grad + n, 0.0);
    const Vector* f = d->chain->FitnessAt(d, n, x);
    if (f == nullptr) return kHugeValue;
    const double penalty = d->penalty;
    if (penalty <= 0) return (*f)[0];
    const std::size_t nobj = d->chain->log_.problem().get_nobj();
    return (*f)[0] + penalty * ConstraintViolation(*f, nobj);
  }

  static void Constraints(unsigned m, double* result, unsigned n, const double* x, double* grad,
                          void* data) {
    auto* d = static_cast<SolveData*>(data);
    if (grad != nullptr) std::fill(grad, grad + static_cast<std::size_t>(m) * n, 0.0);
    const Vector* f = d->chain->FitnessAt(d, n, x);
    const std::size_t nobj = d->chain->log_.problem().get_nobj();
    for (unsigned k = 0; k < m; ++k) result[k] = f == nullptr ? kHugeValue : (*f)[nobj + k];
  }

  // One segment: the local solver (under AUGLAG when it needs one) from
  // `start`, restarted from the chain's best with fresh multipliers while
  // that improves it, until the segment's evaluations are used.
  void Solve(const Vector& start) {
    const TuningProblem& problem = log_.problem();
    const unsigned n = static_cast<unsigned>(start.size());
    const std::size_t nic = problem.get_nic();
    const bool penalised = nic > 0 && settings_.penalty > 0;
    const bool auglag = nic > 0 && !settings_.local->constraints && !penalised;
    constexpr std::int64_t kNoLimit = std::int64_t{1} << 30;
    Opt algorithm(settings_.local->algorithm, n);
    Configure(algorithm.get(), problem, method_, auglag ? settings_.local_budget : kNoLimit);
    std::unique_ptr<Opt> outer;
    if (auglag) {
      outer = std::make_unique<Opt>(NLOPT_AUGLAG, n);
      Configure(outer->get(), problem, method_, kNoLimit);
      nlopt_set_local_optimizer(outer->get(), algorithm.get());
    }
    nlopt_opt top = outer ? outer->get() : algorithm.get();
    SolveData data;
    data.chain = this;
    data.top = top;
    data.penalty = penalised ? settings_.penalty : 0.0;
    nlopt_set_min_objective(top, Objective, &data);
    if (nic > 0 && !penalised) {
      const Vector tol(nic, 0.0);
      nlopt_add_inequality_mconstraint(top, static_cast<unsigned>(nic), Constraints, &data,
                                       tol.data());
    }
    std::int64_t left = settings_.segment;
    Vector x = start;
    for (;;) {
      nlopt_set_maxeval(top, static_cast<int>(std::max<std::int64_t>(left, 1)));
      const EvaluationRecord* best_before = best_;
      double f = 0.0;
      data.last_x.clear();
      nlopt_optimize(top, x.data(), &f);
      left -= nlopt_get_numevals(top);
      if (data.ended || left <= 0 || best_ == nullptr || best_ == best_before) break;
      x = best_->x;
    }
  }

  std::size_t index_;
  Rounds& rounds_;
  const EvaluationLog& log_;
  const MethodSpec& method_;
  const MemeticSettings& settings_;
  std::mt19937_64 engine_;
  Vector lower_, upper_;
  std::vector<std::vector<std::size_t>> groups_;
  const EvaluationRecord* best_ = nullptr;
  std::int64_t restarts_ = 0;
};

}  // namespace

std::string RunMemeticMethod(MethodRun& run) {
  const MethodSpec& m = run.method;
  MemeticSettings settings;
  const MethodEntry* local = FindMethod(m.local_given ? m.local : "sbplx");
  if (local == nullptr || local->family != MethodFamily::kNlopt || !local->nlopt.local)
    throw InputError("method.local", "unknown local solver '" + m.local + "'");
  settings.local = &local->nlopt;
  const std::size_t chains = m.chains > 0 ? static_cast<std::size_t>(m.chains) : 4;
  // From the planned budget, so that --budget extends a run.
  settings.segment =
      m.segment > 0
          ? m.segment
          : std::max<std::int64_t>(run.planned_budget / static_cast<std::int64_t>(chains) / 4, 50);
  settings.local_budget =
      m.local_budget > 0 ? m.local_budget : std::max<std::int64_t>(settings.segment / 4, 20);
  settings.penalty = m.penalty;
  Rounds rounds(run.log, chains);
  std::vector<std::unique_ptr<Chain>> members;
  for (std::size_t k = 0; k < chains; ++k)
    members.push_back(std::make_unique<Chain>(k, rounds, run.log, m, settings, run.seed));
  rounds.Run([&](std::size_t k) { members[k]->Run(run.x0); });
  std::int64_t restarts = 0;
  for (const auto& c : members) restarts += c->restarts();
  return std::to_string(chains) + " chains, " + std::to_string(restarts) + " restarts";
}

}  // namespace petune::tuning::internal

namespace petune::tuning {
namespace {

// One slot of RunLocalSolves: its solves one after the other.
class SolveSlot {
 public:
  SolveSlot(std::size_t index, internal::Rounds& rounds, const EvaluationLog& log,
            const internal::NloptTraits& method, const MethodSpec& configured)
      : index_(index), rounds_(rounds), log_(log), method_(method), configured_(configured) {}

  void Run(const LocalSolve& solve) {
    const TuningProblem& problem = log_.problem();
    const unsigned n = static_cast<unsigned>(solve.start.size());
    const bool auglag = solve.constraints > 0 && !method_.constraints;
    internal::Opt algorithm(method_.algorithm, n);
    internal::Configure(algorithm.get(), problem, configured_,
                        auglag ? std::max<std::int64_t>(solve.budget / 4, 10) : solve.budget);
    std::unique_ptr<internal::Opt> outer;
    if (auglag) {
      outer = std::make_unique<internal::Opt>(NLOPT_AUGLAG, n);
      internal::Configure(outer->get(), problem, configured_, solve.budget);
      nlopt_set_local_optimizer(outer->get(), algorithm.get());
    }
    top_ = outer ? outer->get() : algorithm.get();
    solve_ = &solve;
    last_x_.clear();
    ended_ = false;
    nlopt_set_min_objective(top_, Objective, this);
    if (solve.constraints > 0) {
      const Vector tol(solve.constraints, 0.0);
      nlopt_add_inequality_mconstraint(top_, static_cast<unsigned>(solve.constraints), Constraints,
                                       this, tol.data());
    }
    Vector x = solve.start;
    double f = 0.0;
    nlopt_optimize(top_, x.data(), &f);
  }

 private:
  const Vector* ViewAt(unsigned n, const double* x) {
    if (ended_) return nullptr;
    const Vector xv(x, x + n);
    if (!last_x_.empty() && last_x_ == xv) return &last_view_;
    const EvaluationRecord* r = solve_->start_record != nullptr && xv == solve_->start
                                    ? solve_->start_record
                                    : rounds_.Ask(index_, xv);
    if (r == nullptr) {
      ended_ = true;
      nlopt_force_stop(top_);
      return nullptr;
    }
    last_x_ = xv;
    last_view_ = solve_->view(*r);
    return &last_view_;
  }
  static double Objective(unsigned n, const double* x, double* grad, void* data) {
    auto* s = static_cast<SolveSlot*>(data);
    if (grad != nullptr) std::fill(grad, grad + n, 0.0);
    const Vector* v = s->ViewAt(n, x);
    return v == nullptr ? internal::kHugeValue : (*v)[0];
  }
  static void Constraints(unsigned m, double* result, unsigned n, const double* x, double* grad,
                          void* data) {
    auto* s = static_cast<SolveSlot*>(data);
    if (grad != nullptr) std::fill(grad, grad + static_cast<std::size_t>(m) * n, 0.0);
    const Vector* v = s->ViewAt(n, x);
    for (unsigned k = 0; k < m; ++k) result[k] = v == nullptr ? internal::kHugeValue : (*v)[1 + k];
  }

  std::size_t index_;
  internal::Rounds& rounds_;
  const EvaluationLog& log_;
  const internal::NloptTraits& method_;
  const MethodSpec& configured_;
  nlopt_opt top_ = nullptr;
  const LocalSolve* solve_ = nullptr;
  Vector last_x_, last_view_;
  bool ended_ = false;
};

}  // namespace

void RunLocalSolves(EvaluationLog& log, const std::vector<LocalSolve>& solves,
                    const LocalSolveOptions& options) {
  const internal::MethodEntry* entry = internal::FindMethod(options.method);
  if (entry == nullptr || entry->family != internal::MethodFamily::kNlopt || !entry->nlopt.local)
    throw InputError("method", "not a local method: '" + options.method + "'");
  if (solves.empty() || log.Exhausted()) return;
  MethodSpec configured;
  configured.initial_step = options.initial_step;
  const std::size_t parallel = std::max<std::size_t>(1, std::min(options.parallel, solves.size()));
  internal::Rounds rounds(log, parallel);
  std::vector<std::unique_ptr<SolveSlot>> slots;
  for (std::size_t k = 0; k < parallel; ++k)
    slots.push_back(std::make_unique<SolveSlot>(k, rounds, log, entry->nlopt, configured));
  rounds.Run([&](std::size_t k) {
    for (std::size_t j = k; j < solves.size() && !rounds.closed(); j += parallel)
      slots[k]->Run(solves[j]);
  });
}

}  // namespace petune::tuning
