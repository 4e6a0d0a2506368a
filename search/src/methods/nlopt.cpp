// tune's NLopt methods (COBYLA, BOBYQA, Nelder-Mead, Subplex, DIRECT-L,
// CRS2, ISRES, MLSL; AUGLAG around those without native constraints).
#include <nlopt.h>

#include <algorithm>
#include <exception>
#include <memory>
#include <string_view>

#include "nlopt_support.hpp"
#include "petune/core/errors.hpp"
#include "registry.hpp"

namespace petune::tuning::internal {
namespace {

constexpr double kHuge = 1e300;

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

// An NLopt method of the registry by name (mlsl's local solver), or nullptr.
const NloptTraits* FindNlopt(std::string_view name) {
  const MethodEntry* m = FindMethod(name);
  return m != nullptr && m->family == MethodFamily::kNlopt ? &m->nlopt : nullptr;
}

std::string RunNlopt(EvaluationLog& log, const NloptTraits* info, const NloptTraits* local_info,
                     const MethodSpec& m, const Vector& x0, std::uint64_t seed,
                     std::int64_t planned_budget) {
  const TuningProblem& problem = log.problem();
  const unsigned n = static_cast<unsigned>(x0.size());
  const std::size_t nic = problem.get_nic();
  const bool auglag = nic > 0 && !info->constraints;
  // Each subsidiary solve of AUGLAG (and each local solve of MLSL) gets a
  // tenth of the budget by default; AUGLAG ends when one of them ends on that
  // limit, so it is restarted below from the best point until the budget is
  // used. From the planned budget, so that --budget extends a run.
  const std::int64_t local_budget =
      m.local_budget > 0 ? m.local_budget : std::max<std::int64_t>(planned_budget / 10, 20);

  // The run's budget is enforced by the EvaluationLog (the callbacks stop
  // the solver when it is exhausted), not by NLopt's maxeval: NLopt counts
  // the repeated points the log serves from its cache, so its count runs
  // ahead of the log's (a run ended one evaluation short), and a solver that
  // knows the budget behaves differently near its end, so that a run
  // extended with --resume --budget would not replay. Only the subsidiary
  // solves have a limit of their own.
  constexpr std::int64_t kNoLimit = std::int64_t{1} << 30;
  // Build inside out: the algorithm (with MLSL's local solver), then AUGLAG around it.
  Opt algorithm(info->algorithm, n);
  Configure(algorithm.get(), problem, m, auglag ? local_budget : kNoLimit);
  std::unique_ptr<Opt> local;
  if (info->algorithm == NLOPT_G_MLSL_LDS) {
    local = std::make_unique<Opt>(local_info->algorithm, n);
    Configure(local->get(), problem, m, local_budget);
    if (m.xtol_rel <= 0) nlopt_set_xtol_rel(local->get(), 1e-6);
    nlopt_set_local_optimizer(algorithm.get(), local->get());
  }
  std::unique_ptr<Opt> outer;
  if (auglag) {
    outer = std::make_unique<Opt>(NLOPT_AUGLAG, n);
    Configure(outer->get(), problem, m, kNoLimit);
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
  nlopt_result rc = nlopt_optimize(top, x.data(), &f);
  if (data.error) std::rethrow_exception(data.error);
  // AUGLAG ended before the budget (a subsidiary solve stopped on its own
  // limit, which ends AUGLAG): go on from the best point with fresh
  // multipliers while that improves it.
  while (auglag && rc > 0 && !data.out_of_budget && !log.Exhausted() && log.best() != nullptr) {
    const std::int64_t before = log.size();
    const EvaluationRecord* best_before = log.best();
    x = log.best()->x;
    data.last_x.clear();
    rc = nlopt_optimize(top, x.data(), &f);
    if (data.error) std::rethrow_exception(data.error);
    if (log.size() == before || log.best() == best_before) break;
  }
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

}  // namespace

std::string RunNloptMethod(MethodRun& run) {
  const NloptTraits& info = run.entry.nlopt;
  const NloptTraits* local = nullptr;
  if (info.algorithm == NLOPT_G_MLSL_LDS) {
    local = FindNlopt(run.method.local);
    if (local == nullptr)
      throw InputError("method.local", "unknown local solver '" + run.method.local + "'");
  }
  return RunNlopt(run.log, &info, local, run.method, run.x0, run.seed, run.planned_budget);
}

}  // namespace petune::tuning::internal
