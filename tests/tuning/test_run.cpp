// Whole runs on the paper's example (small budgets): determinism across
// thread counts, stop-and-resume and kill-and-resume equal an uninterrupted
// run, and best.json reproduces the reported metrics.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/objectives/metrics.hpp"
#include "petune/search/internal/journal.hpp"
#include "petune/theory/theory.hpp"
#include "petune/tuning/tuner.hpp"
#include "same_run.hpp"

namespace petune::tuning {
namespace {

using nlohmann::json;
using testing::ExpectSameRun;

TuningSpec Spec(const std::string& method, int budget, int scenarios) {
  json j = json::parse(R"({
    "parameters": [
      {"name": "iota_psi", "lower": 0.1, "upper": 10, "scale": "log", "per_follower": true},
      {"name": "gamma_psi", "lower": 0.2, "upper": 3, "scale": "log"},
      {"name": "K_poles", "lower": -8, "upper": -0.5},
      {"name": "Ts_fraction", "lower": 0.05, "upper": 0.9}
    ],
    "objective": {"minimize": {"messages": 1, "iae": 0.1},
                  "constraints": ["convergence_time <= baseline"]},
    "seed": 11
  })");
  j["method"] = {{"name", method}, {"batch", 8}};
  j["budget"] = budget;
  j["scenarios"] = {{"count", scenarios}, {"x0_spread", 0.05}, {"v0_spread", 0.02}};
  return ParseTuningSpec(j, PaperExampleProblem());
}

std::string TempPath(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("petune_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

TEST(Run, DeterministicAcrossThreadCounts) {
  const TuningSpec spec = Spec("random", 24, 2);
  TuneOptions one, two;
  one.threads = 1;
  two.threads = 2;
  ExpectSameRun(Tune(PaperExampleProblem(), spec, one), Tune(PaperExampleProblem(), spec, two));
}

TEST(Run, NloptDeterministicAcrossThreadCounts) {
  const TuningSpec spec = Spec("crs2", 30, 0);
  TuneOptions one, two;
  one.threads = 1;
  two.threads = 2;
  ExpectSameRun(Tune(PaperExampleProblem(), spec, one), Tune(PaperExampleProblem(), spec, two));
}

TEST(Run, StopAndResumeEqualsUninterrupted) {
  for (const std::string method : {"cobyla", "random"}) {
    const TuningSpec spec = Spec(method, 40, 0);
    TuneOptions plain;
    plain.threads = 2;
    const TuneSummary full = Tune(PaperExampleProblem(), spec, plain);
    TuneOptions first = plain;
    first.journal_path = TempPath(method + ".sqlite");
    int polls = 0;
    first.stop = [&] { return ++polls > 2; };
    const TuneSummary part = Tune(PaperExampleProblem(), spec, first);
    EXPECT_EQ(part.status, TuneStatus::kStopped);
    EXPECT_LT(part.optimize.evaluations, 40);
    TuneOptions again = plain;
    again.journal_path = first.journal_path;
    again.resume = true;
    const TuneSummary resumed = Tune(PaperExampleProblem(), spec, again);
    EXPECT_EQ(resumed.optimize.replayed, part.optimize.evaluations) << method;
    ExpectSameRun(full, resumed);
    // Resuming a finished run redoes nothing.
    const TuneSummary done = Tune(PaperExampleProblem(), spec, again);
    EXPECT_EQ(done.optimize.replayed, 40);
    ExpectSameRun(full, done);
  }
}

TEST(Run, KillAndResumeEqualsUninterrupted) {
  const TuningSpec spec = Spec("sbplx", 400, 0);
  const std::string path = TempPath("killed.sqlite");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    TuneOptions o;
    o.threads = 1;
    o.journal_path = path;
    Tune(PaperExampleProblem(), spec, o);
    _exit(0);
  }
  // Kill mid-run: once the journal exists, a little later.
  for (int k = 0; k < 500 && !std::filesystem::exists(path); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  TuneOptions resume;
  resume.threads = 2;
  resume.journal_path = path;
  resume.resume = true;
  const TuneSummary resumed = Tune(PaperExampleProblem(), spec, resume);
  TuneOptions plain;
  plain.threads = 1;
  const TuneSummary full = Tune(PaperExampleProblem(), spec, plain);
  ExpectSameRun(full, resumed);
  EXPECT_GT(resumed.optimize.replayed, 0);  // killed mid-run, not before or after
  EXPECT_LT(resumed.optimize.replayed, full.optimize.evaluations);
}

TEST(Run, ResumeRejectsADifferentSpec) {
  const std::string path = TempPath("other.sqlite");
  TuneOptions o;
  o.threads = 1;
  o.journal_path = path;
  Tune(PaperExampleProblem(), Spec("random", 8, 0), o);
  o.resume = true;
  EXPECT_THROW(Tune(PaperExampleProblem(), Spec("random", 8, 1), o), InputError);
}

// The budget is not part of a run's identity: --resume --budget N extends a
// finished run and ends where an uninterrupted run with budget N ends.
TEST(Run, ResumeWithALargerBudgetExtendsTheRun) {
  const std::string path = TempPath("extend.sqlite");
  TuneOptions o;
  o.threads = 2;
  o.journal_path = path;
  const TuneSummary short_run = Tune(PaperExampleProblem(), Spec("random", 16, 0), o);
  ASSERT_EQ(short_run.optimize.evaluations, 16);
  o.resume = true;
  o.budget = 40;
  const TuneSummary extended = Tune(PaperExampleProblem(), Spec("random", 16, 0), o);
  EXPECT_EQ(extended.optimize.replayed, 16);
  TuneOptions fresh;
  fresh.threads = 1;
  const TuneSummary whole = Tune(PaperExampleProblem(), Spec("random", 40, 0), fresh);
  ASSERT_EQ(extended.optimize.history.size(), whole.optimize.history.size());
  for (std::size_t k = 0; k < whole.optimize.history.size(); ++k) {
    EXPECT_EQ(extended.optimize.history[k].x, whole.optimize.history[k].x) << k;
    EXPECT_EQ(extended.optimize.history[k].detail.fitness, whole.optimize.history[k].detail.fitness)
        << k;
  }
  EXPECT_EQ(extended.best_fitness, whole.best_fitness);
}

TEST(Run, JournalForRunChecksEveryMetaKey) {
  const std::string path = TempPath("meta.sqlite");
  const json meta = {{"spec", {{"budget", 3}}}, {"seed", 1}, {"format", "petune-journal-1"}};
  {
    const std::unique_ptr<Journal> created = Journal::ForRun(path, false, meta, nullptr);
    EvaluationRecord r;
    r.x = {0.5};
    r.detail.fitness = {2.0};
    created->Append(r);
  }
  std::vector<EvaluationRecord> replay;
  Journal::ForRun(path, true, meta, &replay);
  ASSERT_EQ(replay.size(), 1u);
  EXPECT_EQ(replay[0].x, Vector{0.5});
  // A journal of another kind of run (pareto's format) is refused, naming the key.
  json other = meta;
  other["format"] = "petune-pareto-journal-1";
  try {
    Journal::ForRun(path, true, other, &replay);
    ADD_FAILURE() << "a different format was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("format"), std::string::npos) << e.what();
  }
  // A key the journal lacks is a difference too.
  other = meta;
  other["initial"] = json::array();
  EXPECT_THROW(Journal::ForRun(path, true, other, &replay), InputError);
}

TEST(Run, BestJsonReproducesTheMetrics) {
  const TuningSpec spec = Spec("cobyla", 30, 0);
  TuneOptions o;
  o.threads = 2;
  const TuneSummary s = Tune(PaperExampleProblem(), spec, o);
  ASSERT_GE(s.optimize.best_index, 0);
  const Problem p = io::ParseProblem(json::parse(BestProblemJson(s).dump()));
  const SimulationResult r = Simulate(p, RunOptions{false, false});
  const objectives::Evaluation e = objectives::EvaluateResult(p, r);
  for (const char* m : {"messages", "convergence_time", "iae", "ise", "final_error"})
    EXPECT_EQ(e.metrics.at(m), s.best.metrics.at(m)) << m;
  const std::string csv = TempPath("history.csv");
  WriteHistoryCsv(csv, s, spec);
  EXPECT_GT(std::filesystem::file_size(csv), 100u);
  EXPECT_NE(ReportMarkdown(s, spec).find("certified"), std::string::npos);
}

// A budget given for the run (--budget) is the budget its outputs report,
// not the spec's.
TEST(Run, ReportsTheBudgetItRanWith) {
  const TuningSpec spec = Spec("cobyla", 30, 0);
  TuneOptions o;
  o.threads = 1;
  o.budget = 12;
  const TuneSummary s = Tune(PaperExampleProblem(), spec, o);
  EXPECT_EQ(s.optimize.evaluations, 12);
  EXPECT_EQ(TuneSummaryJson(s, spec)["budget"], 12);
  EXPECT_NE(ReportMarkdown(s, spec).find("budget 12,"), std::string::npos);
}

}  // namespace
}  // namespace petune::tuning

namespace petune::tuning {
namespace {

// examples/paper/tune.json must beat the paper's hand-tuned design: strictly
// fewer messages at no slower convergence, certified (139 vs 173 when written).
TEST(Run, PaperTuneSpecBeatsThePaperDesign) {
  const Problem paper = io::LoadProblemFile(PETUNE_SOURCE_DIR "/examples/paper/problem.json");
  const TuningSpec spec =
      ParseTuningSpec(io::ReadJsonFile(PETUNE_SOURCE_DIR "/examples/paper/tune.json"), paper);
  TuneOptions o;
  o.threads = 2;
  const TuneSummary s = Tune(paper, spec, o);
  EXPECT_EQ(s.baseline.metrics.at("messages"), 173);
  EXPECT_EQ(s.status, TuneStatus::kImproved);
  EXPECT_TRUE(s.best_feasible);
  EXPECT_LT(s.best.metrics.at("messages"), 173);
  EXPECT_LE(s.best.metrics.at("convergence_time"), s.baseline.metrics.at("convergence_time"));
  EXPECT_TRUE(theory::Certify(s.best_problem).certified);
  RecordProperty("messages", std::to_string(s.best.metrics.at("messages")));
}

// The first evaluation is the starting design itself, even when the space
// cannot express it (complex closed-loop poles: K_poles takes real parts).
TEST(Run, FirstEvaluationIsExactlyTheStartingDesign) {
  Problem problem = PaperExampleProblem();
  for (auto& f : problem.design.followers) f.K = Eigen::RowVector2d(-5.0, -1.0);  // complex poles
  json j = json::parse(R"({
    "parameters": [{"name": "K_poles", "lower": -8, "upper": -0.5, "per_follower": true}],
    "objective": {"minimize": "messages", "constraints": ["convergence_time <= baseline"]},
    "method": {"name": "random", "batch": 4}, "budget": 4, "seed": 3
  })");
  const TuningSpec spec = ParseTuningSpec(j, problem);
  TuneOptions o;
  o.threads = 1;
  const TuneSummary s = Tune(problem, spec, o);
  ASSERT_FALSE(s.optimize.history.empty());
  const auto& first = s.optimize.history[0].detail.evaluation.metrics;
  EXPECT_EQ(first.at("messages"), s.baseline.metrics.at("messages"));
  EXPECT_EQ(first.at("convergence_time"), s.baseline.metrics.at("convergence_time"));
  EXPECT_LE(s.optimize.history[0].detail.fitness[1], 0.0);  // its own baseline holds
}

}  // namespace
}  // namespace petune::tuning
