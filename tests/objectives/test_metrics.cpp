#include <gtest/gtest.h>

#include <cmath>

#include "petune/core/errors.hpp"
#include "petune/core/metric_table.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/objectives/certificate.hpp"
#include "petune/objectives/metrics.hpp"
#include "petune/objectives/units.hpp"

namespace petune::objectives {
namespace {

TEST(Metrics, PaperExampleCountsAndMargins) {
  const Problem p = PaperExampleProblem();
  const SimulationResult r = Simulate(p, RunOptions{false, false});
  const Evaluation e = EvaluateResult(p, r);
  EXPECT_EQ(e.status, EvaluationStatus::kOk);
  EXPECT_EQ(e.metrics.at("messages"), 173);
  EXPECT_EQ(e.metrics.at("events_a"), 106);
  EXPECT_EQ(e.metrics.at("events_b"), 93);
  EXPECT_EQ(e.metrics.at("events_a.1"), 17);
  EXPECT_EQ(e.metrics.at("events_b.4"), 21);
  EXPECT_EQ(e.metrics.at("events_total"), 199);
  EXPECT_NEAR(e.metrics.at("convergence_time"), 4.58, 0.02);
  EXPECT_EQ(e.metrics.at("certified"), 1.0);
  EXPECT_GT(e.metrics.at("margin_T"), 0.8);
  EXPECT_GT(e.metrics.at("margin_Ts"), 0.8);
  for (const char* name :
       {"iae", "ise", "final_error", "control_effort", "min_inter_event_a", "min_inter_event_b"})
    EXPECT_TRUE(std::isfinite(e.metrics.at(name))) << name;
}

// The typed reads name the rows they claim (a wrong MetricId would read a
// neighbour, e.g. ise for iae), and an absent metric reads NaN.
TEST(Metrics, TypedReadsAreTheirRows) {
  const Problem p = PaperExampleProblem();
  Evaluation e = EvaluateResult(p, Simulate(p, RunOptions{false, false}));
  EXPECT_EQ(e.messages(), 173);  // Table 1's count, as above
  EXPECT_EQ(e.convergence_time(), e.metrics.at("convergence_time"));
  EXPECT_EQ(e.iae(), e.metrics.at("iae"));
  EXPECT_EQ(e.ise(), e.metrics.at("ise"));
  EXPECT_NE(e.iae(), e.ise());
  EXPECT_EQ(e.final_error(), e.metrics.at("final_error"));
  EXPECT_EQ(e.max_error(), e.metrics.at("max_error"));
  EXPECT_NE(e.final_error(), e.max_error());
  EXPECT_EQ(e.control_effort(), e.metrics.at("control_effort"));
  EXPECT_TRUE(e.certified());
  e.metrics.erase("iae");
  EXPECT_TRUE(std::isnan(e.iae()));
  e.metrics["certified"] = 0.0;
  EXPECT_FALSE(e.certified());
}

// --phi-reading and Python's phi_reading: every reading by its name, and a
// bad name answered with the list (docs/theory.md names the three).
TEST(Certificate, PhiReadingsByName) {
  for (const theory::PhiReading r : theory::kPhiReadings)
    EXPECT_EQ(ParsePhiReading(theory::ToString(r), "--phi-reading"), r);
  EXPECT_EQ(ParsePhiReading("printed", "x"), theory::PhiReading::kPrinted);
  try {
    ParsePhiReading("typeset", "--phi-reading");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "--phi-reading");
    EXPECT_NE(std::string(e.what()).find(
                  "expected \"paper\", \"printed\" or \"derived\", got \"typeset\""),
              std::string::npos)
        << e.what();
  }
}

TEST(Metrics, NotConvergedIsUndefinedAndPenalisedAsSuch) {
  Problem p = PaperExampleProblem();
  p.simulation.horizon = 1.0;  // far too short to converge
  const Evaluation e = EvaluateResult(p, Simulate(p, RunOptions{false, false}));
  EXPECT_EQ(e.status, EvaluationStatus::kNotConverged);
  EXPECT_FALSE(e.reason.empty());
  // The metric says what was measured: nothing; the search's penalty is
  // 2 x horizon by default, or the spec's not_converged_penalty.
  EXPECT_TRUE(std::isnan(e.metrics.at("convergence_time")));
  MetricsOptions o;
  EXPECT_EQ(ObjectiveValue(e, "convergence_time", p, o), 2.0);
  o.not_converged_penalty = 99;
  EXPECT_EQ(ObjectiveValue(e, "convergence_time", p, o), 99);
  // A defined metric is its own objective value.
  EXPECT_EQ(ObjectiveValue(e, "messages", p, o), e.metrics.at("messages"));
}

TEST(Metrics, NoTriggerIsUndefinedAndAtLeastTheHorizonForTheSearch) {
  Problem p = PaperExampleProblem();
  for (FollowerDesign& d : p.design.followers) {  // a PETM-B threshold that never falls
    d.iota_psi = 1e6;
    d.gamma_psi = 1e-3;
  }
  const Evaluation e = EvaluateResult(p, Simulate(p, RunOptions{false, false}));
  EXPECT_EQ(e.metrics.at("events_b"), 0);
  EXPECT_TRUE(std::isnan(e.metrics.at("min_inter_event_b")));
  EXPECT_TRUE(std::isnan(e.metrics.at("min_inter_event_c")));  // PETM-C is off
  EXPECT_EQ(e.metrics.at("events_c"), 0);                      // ... and has no trigger
  EXPECT_EQ(ObjectiveValue(e, "min_inter_event_b", p, {}), p.simulation.horizon);
}

TEST(Metrics, WorstCaseOverScenariosFollowsTheTable) {
  Evaluation converged, not_converged, no_trigger;
  converged.status = not_converged.status = no_trigger.status = EvaluationStatus::kOk;
  converged.metrics = {{"convergence_time", 3.0}, {"min_inter_event_b", 0.2}, {"margin_T", 0.5}};
  not_converged.metrics = {
      {"convergence_time", std::nan("")}, {"min_inter_event_b", 0.1}, {"margin_T", 0.9}};
  no_trigger.metrics = {
      {"convergence_time", 5.0}, {"min_inter_event_b", std::nan("")}, {"margin_T", 0.9}};
  const Evaluation a = AggregateEvaluations({converged, no_trigger}, Aggregate::kMax);
  EXPECT_EQ(a.metrics.at("convergence_time"), 5.0);   // lower is better: the largest
  EXPECT_EQ(a.metrics.at("min_inter_event_b"), 0.2);  // higher is better; no trigger is no worse
  EXPECT_EQ(a.metrics.at("margin_T"), 0.5);           // the certificate: the first scenario's
  const Evaluation b = AggregateEvaluations({converged, not_converged}, Aggregate::kMax);
  EXPECT_TRUE(std::isnan(b.metrics.at("convergence_time")));  // one not converged: not converged
  EXPECT_EQ(b.metrics.at("min_inter_event_b"), 0.1);
  const Evaluation m = AggregateEvaluations({converged, no_trigger}, Aggregate::kMean);
  EXPECT_EQ(m.metrics.at("convergence_time"), 4.0);
  EXPECT_TRUE(std::isnan(m.metrics.at("min_inter_event_b")));
}

// The worse of two certificates goes by each row's direction.
TEST(Metrics, WorseMarginsFollowTheTable) {
  for (const MetricDefinition& d : MetricTable()) {
    if (d.source != MetricSource::kTheory) continue;
    const std::string name(d.name);
    const double worse = d.better == MetricBetter::kLower ? 2.0 : 1.0;
    EXPECT_EQ(WorseMargins({{name, 1.0}}, {{name, 2.0}}).at(name), worse) << name;
    EXPECT_EQ(WorseMargins({{name, 2.0}}, {{name, 1.0}}).at(name), worse) << name;
  }
}

TEST(Metrics, NamesAreKnown) {
  EXPECT_TRUE(IsMetricName("messages", 4));
  EXPECT_TRUE(IsMetricName("events_b.4", 4));
  EXPECT_FALSE(IsMetricName("events_b.5", 4));
  EXPECT_FALSE(IsMetricName("message", 4));
  std::string error;
  EXPECT_TRUE(MetricsOptions{}.IsValid(&error));
}

// One definition per metric: simulate's JSON and the tuner's evaluation of
// the same run agree on every simulation metric of the table (an undefined
// one is null in the JSON and NaN in the evaluation), with PETM-C on and off.
TEST(MetricTable, SimulateJsonAndEvaluationAgree) {
  for (const bool petm_c : {false, true}) {
    Problem p = PaperExampleProblem();
    p.design.petm_c = petm_c;
    p.simulation.horizon = 3.0;  // not converged: convergence_time undefined
    const SimulationResult r = Simulate(p, RunOptions{false, false});
    const nlohmann::json json = io::ResultToJson(p, r);
    const Evaluation e = EvaluateResult(p, r);
    int simulation_metrics = 0;
    for (const MetricName& n : ExpandMetricNames(p.system.N(), true)) {
      if (n.definition->source != MetricSource::kSimulation) continue;
      const double v = e.metrics.at(n.name);
      if (n.follower > 0) {
        EXPECT_EQ(json["events"][std::string(Info(n.channel).file_key)][n.follower - 1], v);
        continue;
      }
      ++simulation_metrics;
      ASSERT_TRUE(json["metrics"].contains(n.name)) << n.name;
      if (std::isnan(v)) {
        EXPECT_TRUE(json["metrics"][n.name].is_null()) << n.name;
      } else {
        EXPECT_EQ(json["metrics"][n.name].get<double>(), v) << n.name;
      }
    }
    EXPECT_EQ(json["metrics"].size(), static_cast<std::size_t>(simulation_metrics));
    EXPECT_TRUE(std::isnan(e.metrics.at("convergence_time")));
    EXPECT_EQ(std::isnan(e.metrics.at("min_inter_event_c")), !petm_c);
  }
}

// The names a spec may use and the units of every output come from the table.
TEST(MetricTable, NamesAndUnitsFollowTheTable) {
  for (const MetricName& n : ExpandMetricNames(4, true)) {
    EXPECT_EQ(UnitOf(n.name), n.definition->unit) << n.name;
    EXPECT_EQ(IsMetricName(n.name, 4), n.definition->source != MetricSource::kScope) << n.name;
  }
  EXPECT_EQ(UnitOf("events_petm_b"), "");  // not a metric
}

TEST(Scenarios, ReproducibleFromSeedAndIndependentOfCount) {
  const Problem p = PaperExampleProblem();
  ScenarioOptions o;
  o.count = 3;
  o.seed = 7;
  o.x0_spread = 0.1;
  o.v0_spread = 0.05;
  const auto a = MakeScenarios(p, o);
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(a[0].system.followers[0].x0, p.system.followers[0].x0);  // nominal first
  EXPECT_NE(a[1].system.followers[0].x0, p.system.followers[0].x0);
  o.count = 5;
  const auto b = MakeScenarios(p, o);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(a[k].system.leader.v0, b[k].system.leader.v0);
    EXPECT_EQ(a[k].system.followers[3].x0, b[k].system.followers[3].x0);
  }
  o.seed = 8;
  EXPECT_NE(MakeScenarios(p, o)[1].system.leader.v0, a[1].system.leader.v0);
}

TEST(Scenarios, AggregateMaxAndMean) {
  Evaluation a, b;
  a.status = EvaluationStatus::kOk;
  b.status = EvaluationStatus::kNotConverged;
  b.reason = "slow";
  a.metrics = {{"messages", 10}, {"certified", 1}};
  b.metrics = {{"messages", 20}, {"certified", 1}};
  const Evaluation mx = AggregateEvaluations({a, b}, Aggregate::kMax);
  EXPECT_EQ(mx.metrics.at("messages"), 20);
  EXPECT_EQ(mx.status, EvaluationStatus::kNotConverged);
  EXPECT_NE(mx.reason.find("scenario 1"), std::string::npos);
  EXPECT_EQ(AggregateEvaluations({a, b}, Aggregate::kMean).metrics.at("messages"), 15);
}

}  // namespace
}  // namespace petune::objectives
