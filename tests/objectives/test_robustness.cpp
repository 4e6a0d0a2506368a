// petune robustness's library side: every scenario's outcome is the
// scenario's own simulation, the distributions are the order statistics of
// those outcomes, and the study does not depend on the thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"
#include "petune/objectives/metrics.hpp"
#include "petune/objectives/robustness.hpp"

namespace petune::objectives {
namespace {


objectives::ScenarioOptions Spread() {
  objectives::ScenarioOptions o;
  o.count = 20;  // 21 with the nominal one: the median is one order statistic
  o.seed = 5;
  o.x0_spread = 0.2;
  o.S_frequency_spread = 0.03;
  return o;
}

const MetricDistribution& Find(const RobustnessSummary& s, const std::string& name) {
  for (const MetricDistribution& d : s.metrics)
    if (d.name == name) return d;
  throw std::runtime_error("no metric " + name);
}

TEST(RobustnessStudy, OutcomesAreTheScenariosOwnSimulations) {
  const Problem p = PaperExampleProblem();
  RobustnessOptions options;
  options.threads = 2;
  options.levels = {0.0, 0.5, 1.0};
  const RobustnessSummary s = StudyRobustness(p, Spread(), options);
  const std::vector<Problem> scenarios = objectives::MakeScenarios(p, Spread());
  ASSERT_EQ(s.scenarios.size(), scenarios.size());
  std::vector<double> messages;
  int converged = 0;
  for (std::size_t k = 0; k < scenarios.size(); ++k) {
    const SimulationResult r = Simulate(scenarios[k], RunOptions{false, false});
    EXPECT_EQ(s.scenarios[k].evaluation.metrics.at("messages"), r.messages) << k;
    EXPECT_EQ(s.scenarios[k].index, static_cast<int>(k));
    messages.push_back(r.messages);
    if (r.converged()) ++converged;
  }
  // The nominal scenario is the paper's run (Table 1: 173 messages).
  EXPECT_EQ(s.scenarios[0].evaluation.metrics.at("messages"), 173);
  std::sort(messages.begin(), messages.end());
  const MetricDistribution& m = Find(s, "messages");
  EXPECT_EQ(m.defined, 21);
  EXPECT_EQ(m.quantiles[0], messages.front());
  EXPECT_EQ(m.quantiles[1], messages[10]);
  EXPECT_EQ(m.quantiles[2], messages.back());
  EXPECT_DOUBLE_EQ(s.converged_share, converged / 21.0);
  EXPECT_EQ(s.status_counts.at("ok"), converged);
  EXPECT_EQ(s.certified, 21);  // S scaled a little: the theory still certifies every plant
}

TEST(RobustnessStudy, SameStudyOnOneThreadAndTwo) {
  const Problem p = PaperExampleProblem();
  RobustnessOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const RobustnessSummary a = StudyRobustness(p, Spread(), one);
  const RobustnessSummary b = StudyRobustness(p, Spread(), two);
  EXPECT_EQ(ScenariosCsv(a), ScenariosCsv(b));
  EXPECT_EQ(RobustnessToJson(a), RobustnessToJson(b));
}

// PETM-A losses and uniform delays: each scenario draws its own delay and
// loss seeds, and the study is still the same on any number of threads.
TEST(RobustnessStudy, LossesAndDelaysOnOneThreadAndTwo) {
  Problem p = PaperExampleProblem();
  p.simulation.loss_a = 0.1;
  p.simulation.delay_a = 0.02;
  p.simulation.delay_b = 0.01;
  p.simulation.delay_distribution = DelayDistribution::kUniform;
  objectives::ScenarioOptions o = Spread();
  o.count = 6;
  RobustnessOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const RobustnessSummary a = StudyRobustness(p, o, one);
  const RobustnessSummary b = StudyRobustness(p, o, two);
  EXPECT_EQ(ScenariosCsv(a), ScenariosCsv(b));
  EXPECT_EQ(RobustnessToJson(a), RobustnessToJson(b));
  // The scenarios' losses differ (their own seeds), and are those of their
  // own simulations.
  const std::vector<Problem> scenarios = objectives::MakeScenarios(p, o);
  std::set<double> lost;
  for (std::size_t k = 0; k < scenarios.size(); ++k) {
    const SimulationResult r = Simulate(scenarios[k], RunOptions{false, false});
    int n = 0;
    for (int x : r.channel(Channel::kA).lost) n += x;
    EXPECT_EQ(a.scenarios[k].evaluation.metrics.at("lost_a"), n) << k;
    lost.insert(n);
  }
  EXPECT_GT(lost.size(), 1u);
}

TEST(RobustnessStudy, WorstMarginNamesItsScenario) {
  const Problem p = PaperExampleProblem();
  objectives::ScenarioOptions o;
  o.count = 8;
  o.seed = 2;
  o.B_relative_spread = Eigen::MatrixXd::Constant(1, 1, 3.0);  // some B_i change sign
  const RobustnessSummary s = StudyRobustness(p, o);
  EXPECT_LT(s.certified, 9);
  double worst = 1e300;
  int at = -1;
  for (const ScenarioOutcome& x : s.scenarios)
    if (x.evaluation.metrics.at("margin_Ts") < worst) {
      worst = x.evaluation.metrics.at("margin_Ts");
      at = x.index;
    }
  EXPECT_EQ(s.worst_margin_Ts_scenario, at);
  EXPECT_EQ(s.worst_margin_Ts, worst);
  const nlohmann::json j = RobustnessToJson(s);
  EXPECT_EQ(j["certified"], s.certified);
  EXPECT_EQ(j["scenarios"], 9);
}

TEST(RobustnessStudy, InvalidOptionsAreInputErrors) {
  const Problem p = PaperExampleProblem();
  RobustnessOptions options;
  options.levels = {0.5, 1.5};
  EXPECT_THROW(StudyRobustness(p, Spread(), options), InputError);
  objectives::ScenarioOptions none;
  none.include_nominal = false;
  EXPECT_THROW(StudyRobustness(p, none), InputError);
}

}  // namespace
}  // namespace petune::objectives
