// petune pareto's asynchronous mode (pareto.evaluation "steady-state",
// docs/pareto.md): the same run on any thread count, a resume equal to the
// uninterrupted run, stages and front as the generational mode reports
// them, and its settings validated.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/tuning/pareto.hpp"

namespace petune::tuning {
namespace {

using nlohmann::json;

// A per-follower parameter, so the run has a tied stage (two islands), a
// search stage and a refinement.
json SteadySpecJson(int budget) {
  json j = json::parse(R"({
    "parameters": [
      {"name": "iota_psi", "lower": 0.1, "upper": 10, "scale": "log", "per_follower": true},
      {"name": "gamma_psi", "lower": 0.2, "upper": 3, "scale": "log"},
      {"name": "K_poles", "lower": -8, "upper": -0.5},
      {"name": "Ts_fraction", "lower": 0.05, "upper": 0.9}
    ],
    "objective": {"minimize": ["messages", "convergence_time"]},
    "pareto": {"algorithm": "nsga2", "population": 8, "evaluation": "steady-state", "lag": 6,
               "tied_fraction": 0.4, "islands": 2, "migration_interval": 2,
               "refine_fraction": 0.2, "refine_points": 2},
    "seed": 3
  })");
  j["budget"] = budget;
  return j;
}

TuningSpec SteadySpec(int budget) {
  return ParseTuningSpec(SteadySpecJson(budget), PaperExampleProblem());
}

void ExpectSameHistory(const ParetoSummary& a, const ParetoSummary& b) {
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t k = 0; k < a.history.size(); ++k) {
    EXPECT_EQ(a.history[k].x, b.history[k].x) << k;
    EXPECT_EQ(a.history[k].detail.fitness, b.history[k].detail.fitness) << k;
  }
  ASSERT_EQ(a.front.size(), b.front.size());
  for (std::size_t k = 0; k < a.front.size(); ++k) EXPECT_EQ(a.front[k].id, b.front[k].id);
}

TEST(ParetoSteady, SameRunOnAnyThreadCount) {
  const TuningSpec spec = SteadySpec(120);
  ParetoOptions one, three;
  one.threads = 1;
  three.threads = 3;
  const ParetoSummary a = RunPareto(PaperExampleProblem(), spec, one);
  const ParetoSummary b = RunPareto(PaperExampleProblem(), spec, three);
  EXPECT_EQ(a.evaluations, 120);
  EXPECT_EQ(a.evaluation, "steady-state");
  EXPECT_EQ(a.lag, 6);
  ExpectSameHistory(a, b);
  // The stages as the generational mode reports them, covering the budget.
  ASSERT_EQ(a.stages.size(), 3u);
  EXPECT_EQ(a.stages[0].name, "tied");
  EXPECT_EQ(a.stages[0].end, 48);
  EXPECT_EQ(a.stages[1].name, "search");
  EXPECT_EQ(a.stages[2].name, "refine");
  EXPECT_EQ(a.stages[2].end, 120);
  // The tied stage's points share each per-follower value across followers.
  const std::size_t followers = static_cast<std::size_t>(PaperExampleProblem().system.N());
  for (std::int64_t k = 1; k < a.stages[0].end; ++k) {  // 0: the starting design
    const Vector& x = a.history[static_cast<std::size_t>(k)].x;
    for (std::size_t i = 1; i < followers; ++i) EXPECT_EQ(x[i], x[0]) << k;
  }
  // Not the generational run (the mode is applied).
  TuningSpec generational = spec;
  generational.pareto["evaluation"] = "generational";
  const ParetoSummary g = RunPareto(PaperExampleProblem(), generational, one);
  bool differs = false;
  for (std::size_t k = 0; k < g.history.size() && k < a.history.size(); ++k)
    differs = differs || g.history[k].x != a.history[k].x;
  EXPECT_TRUE(differs);
}

TEST(ParetoSteady, ResumeEqualsTheUninterruptedRun) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("petune_steady_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const TuningSpec spec = SteadySpec(120);
  ParetoOptions full;
  full.threads = 2;
  const ParetoSummary reference = RunPareto(PaperExampleProblem(), spec, full);
  // Stopped inside the search stage (the stop is polled as results arrive).
  ParetoOptions first;
  first.threads = 2;
  first.journal_path = (dir / "run.sqlite").string();
  int polls = 0;
  first.stop = [&] { return ++polls > 30; };
  const ParetoSummary stopped = RunPareto(PaperExampleProblem(), spec, first);
  EXPECT_EQ(stopped.status, ParetoStatus::kStopped);
  // Past the two islands' first populations (batches): inside the stream.
  EXPECT_GT(stopped.evaluations, 2 * 8 + 1);
  EXPECT_LT(stopped.evaluations, 120);
  ParetoOptions again;
  again.threads = 1;
  again.journal_path = first.journal_path;
  again.resume = true;
  const ParetoSummary resumed = RunPareto(PaperExampleProblem(), spec, again);
  EXPECT_EQ(resumed.replayed, stopped.evaluations);
  ExpectSameHistory(reference, resumed);
  EXPECT_EQ(resumed.hypervolume.back().hypervolume, reference.hypervolume.back().hypervolume);
  std::filesystem::remove_all(dir);
}

TEST(ParetoSteady, SettingsAreValidated) {
  auto error = [](const json& pareto) {
    json section = SteadySpecJson(100)["pareto"];
    for (const auto& [k, v] : pareto.items()) section[k] = v;
    try {
      ParseParetoSettings(section, 2);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error({{"evaluation", "async"}}).find("unknown 'async' (generational, steady-state)"),
            std::string::npos);
  EXPECT_NE(error({{"algorithm", "moead"}}).find("steady-state is an nsga2 mode"),
            std::string::npos);
  EXPECT_NE(error({{"lag", -1}}).find("lag"), std::string::npos);
  EXPECT_EQ(error({{"lag", 0}}), "");
}

}  // namespace
}  // namespace petune::tuning
