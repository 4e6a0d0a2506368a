// petune tune's `front` method (docs/tuning.md): the Pareto engine on
// (objective, constrained metric), then the target stage at the constraint.
// Checked against what the run's own evaluations say, recomputed here from
// their metrics: the answer is the best feasible evaluation under tune's
// rule, the stages tile the run, and the run is the same on any thread
// count and after a stop and resume.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/tuning/tuner.hpp"
#include "same_run.hpp"

namespace petune::tuning {
namespace {

using nlohmann::json;
using testing::ExpectSameRun;

json FrontSpecJson() {
  return json::parse(R"({
    "parameters": [
      {"name": "iota_psi", "lower": 0.1, "upper": 10, "scale": "log", "per_follower": true},
      {"name": "gamma_psi", "lower": 0.2, "upper": 3, "scale": "log", "per_follower": true},
      {"name": "Ts_fraction", "lower": 0.05, "upper": 0.9, "per_follower": true}
    ],
    "objective": {"minimize": "messages", "constraints": ["convergence_time <= baseline"]},
    "method": {"name": "front",
               "pareto": {"population": 8, "islands": 1, "tied_fraction": 0.3,
                          "refine_fraction": 0.2, "refine_points": 3, "refine_rounds": 1,
                          "target_fraction": 0.3, "target_points": 2, "target_rounds": 1}},
    "budget": 160,
    "seed": 3
  })");
}

std::string FrontTempPath(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("petune_front_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

double RecordMetric(const EvaluationRecord& r, const std::string& name) {
  const auto it = r.detail.evaluation.metrics.find(name);
  return it == r.detail.evaluation.metrics.end() ? std::nan("") : it->second;
}

TEST(TuneFront, AnswerIsTheBestFeasibleEvaluationAndTheStagesTileTheRun) {
  const TuningSpec spec = ParseTuningSpec(FrontSpecJson(), PaperExampleProblem());
  TuneOptions o;
  o.threads = 2;
  const TuneSummary s = Tune(PaperExampleProblem(), spec, o);
  ASSERT_EQ(s.optimize.evaluations, 160) << s.BriefReport();
  ASSERT_EQ(s.optimize.history.size(), 160u);
  const double limit = s.baseline.metrics.at("convergence_time");
  ASSERT_EQ(s.limits.size(), 1u);
  EXPECT_DOUBLE_EQ(s.limits[0], limit);
  // The best by the definition, from the metrics alone: ok status,
  // convergence within the limit, fewest messages, the first of equals.
  std::int64_t expected = -1;
  for (const EvaluationRecord& r : s.optimize.history) {
    // Tune's fitness, not the Pareto run's: messages, then the normalised
    // constraint (convergence − limit) / limit.
    ASSERT_EQ(r.detail.fitness.size(), 2u) << r.index;
    if (r.detail.evaluation.status != objectives::EvaluationStatus::kOk) continue;
    EXPECT_EQ(r.detail.fitness[0], RecordMetric(r, "messages")) << r.index;
    EXPECT_NEAR(r.detail.fitness[1], (RecordMetric(r, "convergence_time") - limit) / limit, 1e-15)
        << r.index;
    if (RecordMetric(r, "convergence_time") > limit * (1 + 1e-12)) continue;
    if (expected < 0 ||
        RecordMetric(r, "messages") <
            RecordMetric(s.optimize.history[static_cast<std::size_t>(expected)], "messages"))
      expected = r.index;
  }
  ASSERT_GE(expected, 0);
  EXPECT_EQ(s.optimize.best_index, expected);
  EXPECT_TRUE(s.best_feasible);
  EXPECT_EQ(s.best_fitness[0],
            RecordMetric(s.optimize.history[static_cast<std::size_t>(expected)], "messages"));
  // Every stage ran, in order, and together they are the run.
  ASSERT_FALSE(s.stages.empty());
  std::int64_t next = 0;
  std::vector<std::string> names;
  for (const ParetoStage& st : s.stages) {
    EXPECT_EQ(st.first, next) << st.name;
    EXPECT_GT(st.end, st.first) << st.name;
    next = st.end;
    names.push_back(st.name);
  }
  EXPECT_EQ(next, s.optimize.evaluations);
  EXPECT_EQ(names, (std::vector<std::string>{"tied", "search", "refine", "target"}));
  // Where a user looks: summary.json and report.md say where each stage ended.
  const json j = TuneSummaryJson(s, spec);
  ASSERT_EQ(j.at("stages").size(), s.stages.size());
  EXPECT_EQ(j["stages"].back().at("end").get<std::int64_t>(), 160);
  const std::string report = ReportMarkdown(s, spec);
  EXPECT_NE(report.find("Stages (evaluations): tied 0–" + std::to_string(s.stages[0].end) + ";"),
            std::string::npos)
      << report.substr(0, 600);
}

TEST(TuneFront, SameOnAnyThreadCountAndAfterAResume) {
  const TuningSpec spec = ParseTuningSpec(FrontSpecJson(), PaperExampleProblem());
  TuneOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const TuneSummary full = Tune(PaperExampleProblem(), spec, two);
  ExpectSameRun(full, Tune(PaperExampleProblem(), spec, one));
  // Stopped in its target stage (the last), then resumed on one thread: the
  // run goes on where it stopped and ends as the uninterrupted one.
  const std::string path = FrontTempPath("front.sqlite");
  std::filesystem::remove(path);
  TuneOptions first = two;
  first.journal_path = path;
  int batches = 0;
  first.stop = [&] { return ++batches > 30; };
  const TuneSummary part = Tune(PaperExampleProblem(), spec, first);
  EXPECT_EQ(part.status, TuneStatus::kStopped);
  ASSERT_FALSE(part.stages.empty());
  EXPECT_EQ(part.stages.back().name, "target");
  EXPECT_LT(part.optimize.evaluations, 160);
  TuneOptions again = one;
  again.journal_path = path;
  again.resume = true;
  const TuneSummary resumed = Tune(PaperExampleProblem(), spec, again);
  EXPECT_EQ(resumed.optimize.replayed, part.optimize.evaluations);
  ExpectSameRun(full, resumed);
}

// tune's parallel asynchronous mode: the front's NSGA-II stages streamed
// (pareto.evaluation "steady-state"), the same run on 1 and 3 threads, and
// not the generational run.
TEST(TuneFront, AsynchronousIsTheSameOnAnyThreadCount) {
  json j = FrontSpecJson();
  j["method"]["pareto"]["evaluation"] = "steady-state";
  j["method"]["pareto"]["lag"] = 5;
  const TuningSpec spec = ParseTuningSpec(j, PaperExampleProblem());
  TuneOptions one, three;
  one.threads = 1;
  three.threads = 3;
  const TuneSummary a = Tune(PaperExampleProblem(), spec, three);
  ExpectSameRun(a, Tune(PaperExampleProblem(), spec, one));
  const TuneSummary g =
      Tune(PaperExampleProblem(), ParseTuningSpec(FrontSpecJson(), PaperExampleProblem()), one);
  bool differs = false;
  for (std::size_t k = 0; k < a.optimize.history.size() && k < g.optimize.history.size(); ++k)
    differs = differs || a.optimize.history[k].x != g.optimize.history[k].x;
  EXPECT_TRUE(differs);
}

// A bound on a design quantity first (issue 27, item 5) is no objective to
// trade against: the front takes the first metric constraint and keeps the
// bound a constraint of every design.
TEST(TuneFront, ABoundOnADesignQuantityStaysAConstraint) {
  json j = FrontSpecJson();
  j["objective"]["constraints"] = {"Ts <= 0.02", "convergence_time <= baseline"};
  j["budget"] = 60;
  const TuneSummary s =
      Tune(PaperExampleProblem(), ParseTuningSpec(j, PaperExampleProblem()), TuneOptions{});
  ASSERT_GE(s.optimize.best_index, 0);
  EXPECT_TRUE(s.optimize.best_feasible);
  const EvaluationRecord& best =
      s.optimize.history[static_cast<std::size_t>(s.optimize.best_index)];
  EXPECT_LE(RecordMetric(best, "max(Ts)"), 0.02 + 1e-12);
}

TEST(TuneFront, NeedsAConstraintToTradeAgainst) {
  json j = FrontSpecJson();
  j["objective"].erase("constraints");
  const TuningSpec spec = ParseTuningSpec(j, PaperExampleProblem());
  try {
    (void)Tune(PaperExampleProblem(), spec, TuneOptions{});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("front needs a constraint 'metric <= limit'"),
              std::string::npos)
        << e.what();
  }
  // Its Pareto settings are checked like a pareto spec's, and belong to it alone.
  j = FrontSpecJson();
  j["method"]["pareto"]["target_fraction"] = 0.9;
  EXPECT_THROW(
      (void)Tune(PaperExampleProblem(), ParseTuningSpec(j, PaperExampleProblem()), TuneOptions{}),
      InputError);
  j = FrontSpecJson();
  j["method"] = {{"name", "sbplx"}, {"pareto", {{"population", 8}}}};
  EXPECT_THROW((void)ParseTuningSpec(j, PaperExampleProblem()), InputError);
}

}  // namespace
}  // namespace petune::tuning
