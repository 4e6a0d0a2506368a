// Generic harness (ensmallen-style): every method, through the same
// TuningProblem interface, must find the known optimum of small analytic
// problems.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "petune/core/errors.hpp"
#include "petune/core/internal/unavailable.hpp"
#include "petune/search/local_solves.hpp"
#include "petune/search/method_spec.hpp"
#include "petune/search/optimizer.hpp"

namespace petune::tuning {
namespace {

// f = Σ (x_k − c_k)², residuals r = x − c; optimum c.
class ShiftedSphere final : public TuningProblem {
 public:
  Vector fitness(const Vector& x) const override {
    double f = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) f += (x[k] - c_[k]) * (x[k] - c_[k]);
    return {f};
  }
  std::pair<Vector, Vector> get_bounds() const override { return {{-2, -2}, {2, 2}}; }
  bool has_residuals() const override { return true; }
  std::size_t residual_count() const override { return 2; }
  EvaluationDetail Evaluate(const Vector& x) const override {
    EvaluationDetail d = TuningProblem::Evaluate(x);
    d.residuals = {x[0] - c_[0], x[1] - c_[1]};
    d.fitness[0] *= 0.5;  // ½‖r‖²
    return d;
  }
  const Vector c_ = {0.5, -0.3};
};

// min x0 + x1 subject to x0² + x1² ≤ 1: optimum −(1, 1)/√2, f = −√2.
class DiskLinear final : public TuningProblem {
 public:
  Vector fitness(const Vector& x) const override {
    return {x[0] + x[1], x[0] * x[0] + x[1] * x[1] - 1.0};
  }
  std::pair<Vector, Vector> get_bounds() const override { return {{-2, -2}, {2, 2}}; }
  std::size_t get_nic() const override { return 1; }
};

struct Case {
  std::string method;
  std::int64_t budget;
  double tolerance;  // on the distance to the optimum
  bool constrained;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.method << (c.constrained ? "_constrained" : "");
}

class Harness : public ::testing::TestWithParam<Case> {};

const std::vector<Case> kCases = {
    Case{"cobyla", 500, 1e-3, false},      Case{"bobyqa", 500, 1e-3, false},
    Case{"neldermead", 1000, 1e-3, false}, Case{"sbplx", 1000, 1e-3, false},
    Case{"direct_l", 2000, 1e-2, false},   Case{"crs2", 3000, 1e-2, false},
    Case{"isres", 6000, 5e-2, false},      Case{"mlsl", 3000, 1e-2, false},
    Case{"random", 4000, 0.1, false},      Case{"ceres", 200, 1e-3, false},
    Case{"cobyla", 1000, 1e-3, true},      Case{"bobyqa", 3000, 1e-2, true},
    Case{"sbplx", 5000, 1e-2, true},       Case{"direct_l", 6000, 5e-2, true},
    Case{"crs2", 8000, 5e-2, true},        Case{"isres", 10000, 5e-2, true},
    Case{"mlsl", 8000, 5e-2, true},        Case{"cmaes", 2000, 1e-3, false},
    Case{"xnes", 3000, 1e-3, false},       Case{"sade", 3000, 1e-2, false},
    Case{"pso", 3000, 1e-2, false},        Case{"cmaes", 4000, 5e-2, true},
    Case{"sade", 6000, 5e-2, true},        Case{"memetic", 2000, 1e-3, false},
    Case{"memetic", 5000, 1e-2, true}};

// Every registered method has a case below (adding a method: its entry in
// search/src/methods/registry.cpp and a case here).
// A summary with nothing evaluated has no best (issue 31, item 20: it read
// "best #-1 f = 0"); with one, the best's index and fitness.
TEST(Summary, BriefReportWithoutEvaluationsNamesNoBest) {
  OptimizeSummary s;
  s.method = "sbplx";
  EXPECT_NE(s.BriefReport().find("no best design yet"), std::string::npos) << s.BriefReport();
  EXPECT_EQ(s.BriefReport().find("#-1"), std::string::npos) << s.BriefReport();
  s.best_index = 3;
  s.best_fitness = {2.5};
  s.best_feasible = true;
  EXPECT_NE(s.BriefReport().find("best #3 f = 2.5 (feasible)"), std::string::npos)
      << s.BriefReport();
}

// Methods that petune::tuning::Tune runs itself (the Pareto engine), tested
// in tests/tuning/test_tune_front.cpp.
const std::set<std::string> kRunByTune = {"front"};

TEST(Harness, EveryRegisteredMethodHasACase) {
  std::set<std::string> covered = kRunByTune;
  for (const Case& c : kCases) covered.insert(c.method);
  for (const std::string& name : MethodNames()) EXPECT_TRUE(covered.count(name)) << name;
}

// Optimize refuses them with an error naming the method (not a crash, not a
// silent run of something else).
TEST(Harness, MethodsRunByTuneAreRefusedByOptimize) {
  ShiftedSphere sphere;
  ThreadPool pool(1);
  OptimizeOptions o;
  o.budget = 10;
  o.pool = &pool;
  for (const std::string& name : kRunByTune) {
    MethodSpec m;
    m.name = name;
    try {
      (void)Optimize(sphere, m, {1.5, 1.2}, o);
      ADD_FAILURE() << name << " ran";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("runs in petune tune"), std::string::npos) << e.what();
    }
  }
}

// The local solvers are the registry's local methods: accepted as mlsl's
// local solver exactly when LocalMethodNames() lists them, and each runs as
// one (a global algorithm flagged local would fail or be refused here).
TEST(Registry, LocalSolversAreTheRegistrysLocalMethods) {
  const std::vector<std::string>& locals = LocalMethodNames();
  ASSERT_FALSE(locals.empty());
  for (const std::string& name : MethodNames()) {
    const bool local = std::find(locals.begin(), locals.end(), name) != locals.end();
    const nlohmann::json j = {{"name", "mlsl"}, {"local", name}};
    if (local) {
      EXPECT_EQ(ParseMethodSpec(j).local, name);
    } else {
      EXPECT_THROW((void)ParseMethodSpec(j), InputError) << name;
    }
  }
  ShiftedSphere sphere;
  ThreadPool pool(1);
  OptimizeOptions o;
  o.budget = 60;
  o.pool = &pool;
  for (const std::string& name : locals) {
    MethodSpec m;
    m.name = "mlsl";
    m.local = name;
    m.local_budget = 20;
    const OptimizeSummary s = Optimize(sphere, m, {1.5, 1.2}, o);
    EXPECT_EQ(s.evaluations, 60) << name << ": " << s.BriefReport();
    m.name = name;  // and on its own
    EXPECT_GT(Optimize(sphere, m, {1.5, 1.2}, o).evaluations, 0) << name;
  }
}

TEST_P(Harness, FindsKnownOptimum) {
  const Case& c = GetParam();
  ShiftedSphere sphere;
  DiskLinear disk;
  const TuningProblem& problem = c.constrained ? static_cast<const TuningProblem&>(disk) : sphere;
  const Vector optimum =
      c.constrained ? Vector{-std::sqrt(0.5), -std::sqrt(0.5)} : Vector{0.5, -0.3};
  ThreadPool pool(2);
  OptimizeOptions o;
  o.budget = c.budget;
  o.seed = 3;
  o.pool = &pool;
  o.constraint_tolerance = 1e-4;
  MethodSpec m;
  m.name = c.method;
  m.local = c.method == "mlsl" ? "bobyqa" : "cobyla";
  m.initial_step = 0.25;
  m.xtol_rel = 1e-10;
  OptimizeSummary s;
  try {
    s = Optimize(problem, m, {1.5, 1.2}, o);
  } catch (const UnavailableError& e) {
    // A build without the method's backend (PETUNE_WITH_CERES / _PAGMO=OFF)
    // registers it with the unavailable answer: nothing to test here.
    GTEST_SKIP() << e.what();
  }
  ASSERT_GE(s.best_index, 0) << s.BriefReport();
  EXPECT_LE(s.evaluations, c.budget);
  const double d = std::hypot(s.best_x[0] - optimum[0], s.best_x[1] - optimum[1]);
  EXPECT_LT(d, c.tolerance) << s.BriefReport() << " at (" << s.best_x[0] << ", " << s.best_x[1]
                            << ")";
  if (c.constrained) {
    EXPECT_LE(s.best_fitness[1], 1e-4);
  }
  EXPECT_NE(s.status, OptimizeStatus::kNotRun);
}

// AUGLAG ends when a subsidiary solve ends on its own limit (local_budget);
// the run then goes on from the best point rather than stopping there.
TEST(AugLag, DoesNotStopAtTheFirstSubsidiaryLimit) {
  DiskLinear disk;
  ThreadPool pool(1);
  OptimizeOptions o;
  o.budget = 400;
  o.pool = &pool;
  o.constraint_tolerance = 1e-4;
  MethodSpec m;
  m.name = "sbplx";
  m.local_budget = 20;
  m.initial_step = 0.25;
  const OptimizeSummary s = Optimize(disk, m, {1.5, 1.2}, o);
  EXPECT_GT(s.evaluations, 21) << s.BriefReport();
  EXPECT_LT(std::hypot(s.best_x[0] + std::sqrt(0.5), s.best_x[1] + std::sqrt(0.5)), 0.1)
      << s.BriefReport();
}

INSTANTIATE_TEST_SUITE_P(AllMethods, Harness, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& param_info) {
                           return param_info.param.method +
                                  (param_info.param.constrained ? "_constrained" : "");
                         });

TEST(Harness, BudgetIsHonouredAndStopIsClean) {
  ShiftedSphere sphere;
  ThreadPool pool(1);
  OptimizeOptions o;
  o.budget = 37;
  o.pool = &pool;
  MethodSpec m;
  m.name = "direct_l";
  EXPECT_EQ(Optimize(sphere, m, {1, 1}, o).evaluations, 37);
  int calls = 0;
  o.budget = 1000;
  o.stop = [&] { return ++calls > 10; };
  const OptimizeSummary s = Optimize(sphere, m, {1, 1}, o);
  EXPECT_EQ(s.status, OptimizeStatus::kStopped);
  EXPECT_EQ(s.evaluations, 10);
}

// A problem that throws: NLopt is force-stopped and the exception rethrown.
class Throwing final : public TuningProblem {
 public:
  Vector fitness(const Vector&) const override { throw std::runtime_error("boom"); }
  std::pair<Vector, Vector> get_bounds() const override { return {{0}, {1}}; }
};

TEST(Harness, ExceptionsCrossNloptSafely) {
  Throwing t;
  ThreadPool pool(1);
  OptimizeOptions o;
  o.pool = &pool;
  MethodSpec m;
  m.name = "bobyqa";
  EXPECT_THROW(Optimize(t, m, {0.5}, o), std::runtime_error);
}

// memetic: chains in lock-step rounds, so the history is the same point
// for point on 1 and 2 threads, a replayed journal gives it again, every
// point lies in the box, and a stop or a throwing problem ends it cleanly
// (no chain left waiting).
class Grouped final : public TuningProblem {
 public:
  // A staircase along the diagonal of the first three coordinates plus a
  // bowl: the groups say which coordinates move together.
  Vector fitness(const Vector& x) const override {
    double f = std::floor(4 * (x[0] + x[1] + x[2]));
    for (double v : x) f += 0.01 * v * v;
    return {f, x[3] - 1.5};  // x3 <= 1.5
  }
  std::pair<Vector, Vector> get_bounds() const override {
    return {{-2, -2, -2, -2, -2}, {2, 2, 2, 2, 2}};
  }
  std::size_t get_nic() const override { return 1; }
  std::vector<std::vector<std::size_t>> coordinate_groups() const override {
    return {{0, 1, 2}, {3, 4}};
  }
};

OptimizeSummary RunMemetic(const TuningProblem& problem, int threads, std::int64_t budget,
                           std::vector<EvaluationRecord> replay = {},
                           std::function<bool()> stop = {}) {
  ThreadPool pool(threads);
  OptimizeOptions o;
  o.budget = budget;
  o.seed = 7;
  o.pool = &pool;
  o.replay = std::move(replay);
  o.stop = std::move(stop);
  MethodSpec m;
  m.name = "memetic";
  m.chains = 3;
  m.segment = 40;
  m.penalty = 100;
  m.initial_step = 0.2;
  return Optimize(problem, m, {1.5, 1.5, 1.5, 1.9, 0.5}, o);
}

TEST(Memetic, SameHistoryOnAnyThreadCountAndFromItsJournal) {
  Grouped problem;
  const OptimizeSummary one = RunMemetic(problem, 1, 600);
  const OptimizeSummary two = RunMemetic(problem, 2, 600);
  ASSERT_EQ(one.evaluations, 600);
  ASSERT_EQ(two.evaluations, 600);
  for (std::size_t k = 0; k < one.history.size(); ++k) {
    ASSERT_EQ(one.history[k].x, two.history[k].x) << "evaluation " << k;
    ASSERT_EQ(one.history[k].detail.fitness, two.history[k].detail.fitness);
  }
  // The first 250 replayed, the rest computed: the same run.
  std::vector<EvaluationRecord> journal(one.history.begin(), one.history.begin() + 250);
  const OptimizeSummary resumed = RunMemetic(problem, 2, 600, journal);
  EXPECT_EQ(resumed.replayed, 250);
  for (std::size_t k = 0; k < one.history.size(); ++k)
    ASSERT_EQ(one.history[k].x, resumed.history[k].x) << "evaluation " << k;
  const auto [lb, ub] = problem.get_bounds();
  for (const EvaluationRecord& r : one.history)
    for (std::size_t k = 0; k < lb.size(); ++k) {
      ASSERT_GE(r.x[k], lb[k]);
      ASSERT_LE(r.x[k], ub[k]);
    }
  // Feasible and down the staircase from f(start) = 18: the best has
  // x0 + x1 + x2 near its lower end (-6) and x3 <= 1.5.
  ASSERT_TRUE(one.best_feasible);
  EXPECT_LE(one.best_fitness[1], 0.0);
  EXPECT_LT(one.best_fitness[0], -20.0) << one.BriefReport();
}

TEST(Memetic, StopsCleanlyAndRethrows) {
  Grouped problem;
  int calls = 0;
  const OptimizeSummary s = RunMemetic(problem, 2, 10000, {}, [&] { return ++calls > 5; });
  EXPECT_EQ(s.status, OptimizeStatus::kStopped);
  EXPECT_LE(s.evaluations, 5 * 3);
  Throwing t;
  ThreadPool pool(2);
  OptimizeOptions o;
  o.pool = &pool;
  MethodSpec m;
  m.name = "memetic";
  m.chains = 4;
  EXPECT_THROW(Optimize(t, m, {0.5}, o), std::runtime_error);
}

// RunLocalSolves: ε-constraint subproblems of a bi-objective problem with
// known answers, side by side, the same on 1 and 2 threads.
// f = (x0² + x1², (x0 − 1)² + x1²): min f0 s.t. f1 <= 0.25 is at (0.5, 0),
// f0 = 0.25; min f1 s.t. f0 <= 0.04 is at (0.2, 0), f1 = 0.64.
class TwoBowls final : public TuningProblem {
 public:
  Vector fitness(const Vector& x) const override {
    return {x[0] * x[0] + x[1] * x[1], (x[0] - 1) * (x[0] - 1) + x[1] * x[1]};
  }
  std::pair<Vector, Vector> get_bounds() const override { return {{-2, -2}, {2, 2}}; }
  std::size_t get_nobj() const override { return 2; }
};

OptimizeSummary RunBowlSolves(int threads, std::vector<double>* best) {
  TwoBowls problem;
  ThreadPool pool(threads);
  OptimizeOptions o;
  o.budget = 2000;
  o.pool = &pool;
  BatchEvaluator evaluator(problem, pool);
  EvaluationLog log(evaluator, o);
  std::vector<LocalSolve> solves;
  const std::vector<std::pair<std::size_t, double>> cases = {{0, 0.25}, {1, 0.04}};
  for (const auto& [objective, bound] : cases)
    for (const Vector& start : {Vector{1.5, 1.0}, Vector{-1.0, -1.2}}) {
      LocalSolve s;
      s.start = start;
      s.budget = 300;
      s.constraints = 1;
      s.view = [objective = objective, bound = bound](const EvaluationRecord& r) {
        const Vector& f = r.detail.fitness;
        return Vector{f[objective], f[1 - objective] - bound};
      };
      solves.push_back(std::move(s));
    }
  LocalSolveOptions lo;
  lo.method = "cobyla";
  lo.initial_step = 0.2;
  lo.parallel = 3;
  RunLocalSolves(log, solves, lo);
  // The best of each case over every evaluation of the run.
  best->assign(2, 1e300);
  for (const EvaluationRecord& r : log.records())
    for (std::size_t c = 0; c < cases.size(); ++c) {
      const auto [objective, bound] = cases[c];
      if (r.detail.fitness[1 - objective] <= bound + 1e-6)
        (*best)[c] = std::min((*best)[c], r.detail.fitness[objective]);
    }
  OptimizeSummary s;
  s.history.assign(log.records().begin(), log.records().end());
  s.evaluations = log.size();
  return s;
}

TEST(LocalSolves, FindTheSubproblemsOptimaTheSameOnAnyThreadCount) {
  std::vector<double> best1, best2;
  const OptimizeSummary one = RunBowlSolves(1, &best1);
  const OptimizeSummary two = RunBowlSolves(2, &best2);
  ASSERT_GT(one.evaluations, 40);
  EXPECT_LE(one.evaluations, 4 * 300);
  ASSERT_EQ(one.evaluations, two.evaluations);
  for (std::size_t k = 0; k < one.history.size(); ++k)
    ASSERT_EQ(one.history[k].x, two.history[k].x) << "evaluation " << k;
  EXPECT_NEAR(best1[0], 0.25, 2e-3);
  EXPECT_NEAR(best1[1], 0.64, 2e-3);
  EXPECT_EQ(best1, best2);
}

}  // namespace
}  // namespace petune::tuning
