// ResultToJson: the `--json` object of `petune simulate`, on a hand-made result.
#include <gtest/gtest.h>

#include <limits>

#include "petune/core/paper_example.hpp"
#include "petune/io/problem_io.hpp"

namespace petune::io {
namespace {

using nlohmann::json;

SimulationResult HandMadeResult() {
  SimulationResult result;
  result.status = SimulationStatus::kCompleted;
  result.end_time = 15.0;
  result.events[0].counts = {10, 20, 30, 40};
  result.events[0].min_inter_event = 0.01;
  result.events[1].counts = {1, 2, 3, 4};
  result.events[2].counts = {7, 7, 7, 7};  // ignored while PETM-C is off
  result.messages = 123;
  result.convergence_time = std::numeric_limits<double>::quiet_NaN();
  result.final_error = 0.5;
  result.max_error = 1.25;
  result.iae = 2.0;
  result.ise = 3.0;
  result.control_effort = 4.0;
  result.warnings.push_back({Channel::kB, 2, 13.0, 1e-16, 1e-15});
  return result;
}

TEST(ResultToJson, CountsMetricsAndNulls) {
  const Problem problem = PaperExampleProblem();
  const json out = ResultToJson(problem, HandMadeResult());
  EXPECT_EQ(out["status"], SimulationStatusName(SimulationStatus::kCompleted));
  EXPECT_FALSE(out.contains("message"));
  EXPECT_EQ(out["events"]["petm_a"], json({10, 20, 30, 40}));
  EXPECT_EQ(out["events"]["petm_b"], json({1, 2, 3, 4}));
  EXPECT_EQ(out["events"]["petm_c"], json({0, 0, 0, 0}));
  const json& metrics = out["metrics"];
  EXPECT_EQ(metrics["events_a"], 100);
  EXPECT_EQ(metrics["events_b"], 10);
  EXPECT_EQ(metrics["events_c"], 0);
  EXPECT_EQ(metrics["events_total"], 110);
  EXPECT_EQ(metrics["messages"], 123);
  EXPECT_TRUE(metrics["convergence_time"].is_null());
  EXPECT_EQ(metrics["final_error"], 0.5);
  EXPECT_EQ(metrics["max_error"], 1.25);
  EXPECT_EQ(metrics["iae"], 2.0);
  EXPECT_EQ(metrics["ise"], 3.0);
  EXPECT_EQ(metrics["control_effort"], 4.0);
  EXPECT_EQ(metrics["min_inter_event_a"], 0.01);
  EXPECT_TRUE(metrics["min_inter_event_b"].is_null());
  EXPECT_TRUE(metrics["min_inter_event_c"].is_null());
  ASSERT_EQ(out["warnings"].size(), 1u);
  EXPECT_TRUE(out["warnings"][0].is_string());
  EXPECT_EQ(out["horizon"], 15.0);
  EXPECT_EQ(out["tolerance"], problem.simulation.convergence_tol);
  EXPECT_FALSE(out.contains("event_times"));
  EXPECT_NO_THROW((void)out.dump());
}

TEST(ResultToJson, PetmCCountedWhenOn) {
  Problem problem = PaperExampleProblem();
  problem.design.petm_c = true;
  SimulationResult result = HandMadeResult();
  result.status = SimulationStatus::kDiverged;
  result.message = "state diverged";
  result.convergence_time = 3.5;
  result.events[2].min_inter_event = 0.02;
  const json out = ResultToJson(problem, result);
  EXPECT_EQ(out["message"], "state diverged");
  EXPECT_EQ(out["events"]["petm_c"], json({7, 7, 7, 7}));
  EXPECT_EQ(out["metrics"]["events_c"], 28);
  EXPECT_EQ(out["metrics"]["events_total"], 138);
  EXPECT_EQ(out["metrics"]["convergence_time"], 3.5);
  EXPECT_EQ(out["metrics"]["min_inter_event_c"], 0.02);
}

// Counts shorter than N (e.g. a channel not recorded) read as zeros.
TEST(ResultToJson, MissingCountsAreZero) {
  SimulationResult result = HandMadeResult();
  result.events[1].counts.clear();
  const json out = ResultToJson(PaperExampleProblem(), result);
  EXPECT_EQ(out["events"]["petm_b"], json({0, 0, 0, 0}));
}

}  // namespace
}  // namespace petune::io
