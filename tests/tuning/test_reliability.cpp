// Reliability of tuning runs (issue 16): feasibility needs a working design,
// a failing starting design cannot define a "baseline" limit, the thread pool
// fails cleanly when the system refuses threads.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <string>

#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/search/evaluator.hpp"
#include "petune/tuning/pareto.hpp"
#include "petune/tuning/tuner.hpp"
#include "sanitizer_build.hpp"  // PETUNE_TEST_UNDER_SANITIZER

namespace petune::tuning {
namespace {

using nlohmann::json;

Problem PaperWith(const std::string& assignment) {
  json doc = io::ProblemToJson(PaperExampleProblem());
  io::ApplyOverride(doc, assignment);
  return io::ParseProblem(doc);
}

json SpecJson(const std::string& constraint) {
  return json::parse(R"({
    "parameters": [{"name": "iota_psi", "lower": 0.1, "upper": 10, "scale": "log"}],
    "objective": {"minimize": "messages", "constraints": [")" +
                     constraint + R"("]},
    "method": {"name": "random", "batch": 8},
    "budget": 16, "seed": 3
  })");
}

// An unstable K makes every design of this space uncertified: the failure
// metrics are placeholders (1e9), so "convergence_time <= baseline" would be
// "<= 1e9" and hold for every one of them.
TEST(Feasibility, FailingBaselineMakesABaselineConstraintAnError) {
  const Problem unstable = PaperWith("K=[[5,5]]");
  const TuningSpec spec = ParseTuningSpec(SpecJson("convergence_time <= baseline"), unstable);
  TuneOptions o;
  o.threads = 1;
  try {
    Tune(unstable, spec, o);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("objective.constraints[0]"), std::string::npos) << what;
    EXPECT_NE(what.find("starting design fails"), std::string::npos) << what;
    EXPECT_NE(what.find("uncertified"), std::string::npos) << what;
  }
  ParetoOptions po;
  po.threads = 1;
  json pj = SpecJson("convergence_time <= baseline");
  pj["objective"]["minimize"] = {"messages", "convergence_time"};
  EXPECT_THROW(RunPareto(unstable, ParseTuningSpec(pj, unstable), po), InputError);
}

// With a numeric limit the run goes ahead, but no failed evaluation is
// feasible, whatever its (placeholder) constraint values.
TEST(Feasibility, FailedEvaluationsAreNeverFeasible) {
  const Problem unstable = PaperWith("K=[[5,5]]");
  const TuningSpec spec = ParseTuningSpec(SpecJson("convergence_time <= 1e12"), unstable);
  TuneOptions o;
  o.threads = 1;
  const TuneSummary s = Tune(unstable, spec, o);
  ASSERT_EQ(s.optimize.evaluations, 16);
  for (const EvaluationRecord& r : s.optimize.history) {
    ASSERT_NE(r.detail.evaluation.status, objectives::EvaluationStatus::kOk);
    ASSERT_LE(r.detail.fitness[1], 0.0);  // the constraint value "holds"
  }
  EXPECT_FALSE(s.best_feasible);
  EXPECT_EQ(s.status, TuneStatus::kInfeasible);
}

// The same space on the working paper design: feasible designs exist, and
// the best is one of them (the rule is not simply "never feasible").
TEST(Feasibility, WorkingDesignsAreFeasible) {
  const Problem paper = PaperExampleProblem();
  const TuningSpec spec = ParseTuningSpec(SpecJson("convergence_time <= baseline"), paper);
  TuneOptions o;
  o.threads = 1;
  const TuneSummary s = Tune(paper, spec, o);
  EXPECT_TRUE(s.best_feasible);
  EXPECT_EQ(s.best.status, objectives::EvaluationStatus::kOk);
}

// AUGLAG's subsidiary budget follows the spec's own budget: a run extended
// with --resume --budget N replays its journal and then equals an
// uninterrupted run of the same spec with --budget N (it did not: the
// subsidiary budget followed --budget, and the replay failed at evaluation
// 21).
// Follower 1 with an extra stable state no input reaches: the plant is
// stabilisable (the paper's assumption) but no pole placement exists, so
// every K_poles design of follower 1 fails to build. Those evaluations are
// penalised as invalid; the run goes on and keeps the working start.
TEST(Feasibility, PolePlacementFailureFailsTheEvaluationNotTheRun) {
  Problem p = PaperExampleProblem();
  FollowerModel& f = p.system.followers[0];
  const auto grow = [](Eigen::MatrixXd& M, Eigen::Index rows, Eigen::Index cols) {
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(rows, cols);
    out.topLeftCorner(M.rows(), M.cols()) = M;
    M = out;
  };
  grow(f.A, 3, 3);
  f.A(2, 2) = -1.0;  // x3' = -x3, untouched by u_1
  grow(f.B, 3, f.B.cols());
  grow(f.C, f.C.rows(), 3);
  grow(f.E, 3, f.E.cols());
  grow(f.Cm, f.Cm.rows(), 3);
  f.x0.conservativeResize(3);
  f.x0(2) = 0.5;
  FollowerDesign& d = p.design.followers[0];
  grow(d.K, d.K.rows(), 3);
  grow(d.L, 3, d.L.cols());
  const TuningSpec spec = ParseTuningSpec(json::parse(R"({
    "parameters": [{"name": "K_poles", "lower": -8, "upper": -0.5, "per_follower": true}],
    "objective": {"minimize": "messages", "constraints": ["convergence_time <= 15"]},
    "method": {"name": "random", "batch": 4}, "budget": 8, "seed": 5
  })"),
                                          p);
  TuneOptions o;
  o.threads = 1;
  const TuneSummary s = Tune(p, spec, o);
  ASSERT_EQ(s.optimize.history.size(), 8u);
  EXPECT_EQ(s.baseline.status, objectives::EvaluationStatus::kOk);
  int invalid = 0;
  for (std::size_t k = 1; k < s.optimize.history.size(); ++k) {
    const objectives::Evaluation& e = s.optimize.history[k].detail.evaluation;
    EXPECT_EQ(e.status, objectives::EvaluationStatus::kInvalid) << k;
    EXPECT_NE(e.reason.find("uncontrollable"), std::string::npos) << e.reason;
    invalid += e.status == objectives::EvaluationStatus::kInvalid;
  }
  EXPECT_EQ(invalid, 7);
  EXPECT_EQ(s.optimize.best_index, 0);  // the start, the only working design
  EXPECT_EQ(s.best.status, objectives::EvaluationStatus::kOk);
}

TEST(Extend, AuglagRunExtendedWithBudgetEqualsUninterrupted) {
  json j = SpecJson("convergence_time <= baseline");
  j["parameters"].push_back(
      {{"name", "gamma_psi"}, {"lower", 0.2}, {"upper", 3}, {"scale", "log"}});
  j["method"] = {{"name", "sbplx"}, {"initial_step", 0.2}};
  j["budget"] = 60;
  const Problem paper = PaperExampleProblem();
  const TuningSpec spec = ParseTuningSpec(j, paper);
  const std::string path = ::testing::TempDir() + "petune_extend_auglag.sqlite";
  TuneOptions o;
  o.threads = 1;
  o.journal_path = path;
  const TuneSummary first = Tune(paper, spec, o);
  ASSERT_EQ(first.optimize.evaluations, 60);  // the whole budget (it was one short)
  o.resume = true;
  o.budget = 200;
  const TuneSummary extended = Tune(paper, spec, o);
  EXPECT_EQ(extended.optimize.replayed, 60);
  EXPECT_EQ(extended.optimize.evaluations, 200);
  TuneOptions whole_options;
  whole_options.threads = 1;
  whole_options.budget = 200;
  const TuneSummary whole = Tune(paper, spec, whole_options);
  ASSERT_EQ(extended.optimize.history.size(), whole.optimize.history.size());
  for (std::size_t k = 0; k < whole.optimize.history.size(); ++k)
    ASSERT_EQ(extended.optimize.history[k].x, whole.optimize.history[k].x) << k;
  EXPECT_EQ(extended.best_fitness, whole.best_fitness);
}

// The cancel flag reaches inside the simulations (the stop predicate is not
// set here): a run whose flag is already up simulates the baseline, then
// every evaluation's simulation stops at its first look at the flag, the
// batch is dropped (nothing journalled) and the run ends as stopped.
TEST(Cancel, FlagStopsTheSimulationsInFlight) {
  const Problem paper = PaperExampleProblem();
  const TuningSpec spec = ParseTuningSpec(SpecJson("convergence_time <= baseline"), paper);
  std::atomic<bool> cancel{true};
  TuneOptions o;
  o.threads = 2;
  o.cancel = &cancel;
  // Up before the start's simulation ends: it stops too (issue 31, item 3:
  // it used to run to its end, minutes for a long horizon), Cancelled is
  // thrown and no journal is made.
  const std::string journal =
      (std::filesystem::temp_directory_path() / ("petune_cancel_" + std::to_string(::getpid())))
          .string();
  o.journal_path = journal;
  EXPECT_THROW(Tune(paper, spec, o), petune::Cancelled);
  EXPECT_FALSE(std::filesystem::exists(journal));
  o.journal_path.clear();
  // Down again: the same options run the whole budget.
  cancel = false;
  EXPECT_EQ(Tune(paper, spec, o).optimize.evaluations, 16);
}

// evaluation_time_limit: a simulation past the wall-clock limit stops and
// its evaluation fails, naming the limit; the run goes on.
TEST(Cancel, EvaluationTimeLimitFailsTheEvaluation) {
  const Problem paper = PaperExampleProblem();
  // (A numeric limit: the baseline is an evaluation too, so with this limit
  // a "baseline" constraint would be refused, saying why.)
  json j = SpecJson("convergence_time <= 100");
  j["evaluation_time_limit"] = 1e-9;
  const TuningSpec spec = ParseTuningSpec(j, paper);
  TuneOptions o;
  o.threads = 1;
  const TuneSummary s = Tune(paper, spec, o);
  ASSERT_EQ(s.optimize.evaluations, 16);
  for (const EvaluationRecord& r : s.optimize.history) {
    EXPECT_EQ(r.detail.evaluation.status, objectives::EvaluationStatus::kInvalid);
    EXPECT_NE(r.detail.evaluation.reason.find("evaluation time limit"), std::string::npos)
        << r.detail.evaluation.reason;
  }
  EXPECT_FALSE(s.best_feasible);
  j["evaluation_time_limit"] = -1;
  EXPECT_THROW(ParseTuningSpec(j, paper), InputError);
}

// A limit too long for the clock (1e10 s and more: its nanoseconds overflow)
// is no limit, not a deadline in the past that fails every evaluation.
TEST(Cancel, AHugeEvaluationTimeLimitIsNoLimit) {
  const Problem paper = PaperExampleProblem();
  for (const double limit : {1e10, 1e300}) {
    json j = SpecJson("convergence_time <= 100");
    j["evaluation_time_limit"] = limit;
    const TuningSpec spec = ParseTuningSpec(j, paper);
    TuneOptions o;
    o.threads = 1;
    o.budget = 3;
    const TuneSummary s = Tune(paper, spec, o);
    ASSERT_EQ(s.optimize.evaluations, 3) << limit;
    EXPECT_EQ(s.optimize.history[0].detail.evaluation.status, objectives::EvaluationStatus::kOk)
        << limit << ": " << s.optimize.history[0].detail.evaluation.reason;
    EXPECT_TRUE(s.best_feasible) << limit;
  }
}

// 100 000 scenarios of 1500 RK4 steps each exceed the default step_limit
// (1e8) per evaluation: refused before the baseline, naming scenarios.count.
TEST(WorkLimit, TooManyScenariosPerEvaluationIsRefused) {
  const Problem paper = PaperExampleProblem();
  json j = SpecJson("convergence_time <= baseline");
  j["scenarios"] = {{"count", 100000}};
  const TuningSpec spec = ParseTuningSpec(j, paper);
  TuneOptions o;
  o.threads = 1;
  try {
    Tune(paper, spec, o);
    FAIL() << "expected a WorkLimitError";
  } catch (const WorkLimitError& e) {
    EXPECT_NE(std::string(e.what()).find("scenarios.count"), std::string::npos) << e.what();
  }
}

TEST(ThreadPoolLimits, TooManyThreadsIsAnInputError) {
  EXPECT_THROW(ThreadPool(ThreadPool::kMaxThreads + 1), InputError);
}

#if !defined(PETUNE_TEST_UNDER_SANITIZER)
// Under an address-space limit the system refuses new thread stacks: the pool
// must throw (and leave no joinable thread behind, which would terminate the
// process) instead of hanging or aborting. Run in a child process so the
// limit does not leak into the other tests.
TEST(ThreadPoolLimits, RefusedThreadIsAnErrorNotAHang) {
  EXPECT_EXIT(
      {
        rlimit limit{};
        getrlimit(RLIMIT_AS, &limit);
        // About 64 MiB above what the process maps now: room for a few
        // 8 MiB stacks, not for 200.
        long pages = 0;
        if (FILE* f = std::fopen("/proc/self/statm", "r")) {
          if (std::fscanf(f, "%ld", &pages) != 1) pages = 0;
          std::fclose(f);
        }
        limit.rlim_cur =
            static_cast<rlim_t>(pages) * static_cast<rlim_t>(getpagesize()) + (64u << 20);
        setrlimit(RLIMIT_AS, &limit);
        try {
          ThreadPool pool(200);
        } catch (const Error& e) {
          std::string what = e.what();
          _exit(what.find("cannot start thread") != std::string::npos ? 0 : 3);
        } catch (...) {
          _exit(4);
        }
        _exit(5);
      },
      ::testing::ExitedWithCode(0), "");
}
#endif

}  // namespace
}  // namespace petune::tuning
