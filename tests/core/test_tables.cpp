// The channel table and the metric table: their invariants, and the values
// of the simulation metrics on a hand-made result (independent arithmetic).
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "petune/core/channels.hpp"
#include "petune/core/metric_table.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"

namespace petune {
namespace {

TEST(ChannelTable, OneRowPerChannelInCheckOrder) {
  std::set<std::string_view> names, keys, files;
  for (int k = 0; k < kChannelCount; ++k) {
    const ChannelInfo& info = Channels()[k];
    EXPECT_EQ(static_cast<int>(info.channel), k) << "rows are indexed by Channel";
    EXPECT_TRUE(names.insert(info.name).second);
    EXPECT_TRUE(keys.insert(info.key).second);
    EXPECT_TRUE(files.insert(info.file_key).second);
    EXPECT_FALSE(info.thresholds.empty());
    EXPECT_FALSE(info.floor_hint.empty());
  }
  // The paper's names, in the order of the enum (independent of the table).
  EXPECT_STREQ(ChannelName(Channel::kA), "PETM-A");
  EXPECT_STREQ(ChannelName(Channel::kB), "PETM-B");
  EXPECT_STREQ(ChannelName(Channel::kC), "PETM-C");
  EXPECT_EQ(Info(Channel::kA).name, "PETM-A");
  EXPECT_EQ(Info(Channel::kC).key, "c");
}

TEST(ChannelTable, PeriodsAndActivity) {
  Problem p = PaperExampleProblem();
  p.design.T = 0.02;
  p.design.followers[2].Ts = 0.03;
  EXPECT_EQ(ChannelPeriod(Channel::kA, p.design, 2), 0.02);  // PETM-A: the network's T
  EXPECT_EQ(ChannelPeriod(Channel::kB, p.design, 2), 0.03);  // PETM-B/C: follower i's Ts
  EXPECT_EQ(ChannelPeriod(Channel::kC, p.design, 2), 0.03);
  p.design.petm_c = false;
  EXPECT_TRUE(Info(Channel::kB).active(p.design));
  EXPECT_FALSE(Info(Channel::kC).active(p.design));
  p.design.petm_c = true;
  EXPECT_TRUE(Info(Channel::kC).active(p.design));
}

TEST(MetricTable, RowsAreConsistent) {
  std::set<std::string> names;
  for (const MetricName& n : ExpandMetricNames(4, true)) {
    const MetricDefinition& d = *n.definition;
    EXPECT_TRUE(names.insert(n.name).second) << "duplicate " << n.name;
    EXPECT_EQ(n.name.find('{'), std::string::npos) << n.name;
    EXPECT_FALSE(d.unit.empty()) << n.name;
    EXPECT_FALSE(d.description.empty()) << n.name;
    EXPECT_EQ(d.compute != nullptr, d.source == MetricSource::kSimulation) << n.name;
    EXPECT_TRUE(d.per_channel || !d.per_follower) << n.name;
    // Every concrete name parses back to its row, channel and follower.
    const MetricName back = ParseMetricName(n.name, 4);
    EXPECT_EQ(back.definition, n.definition) << n.name;
    EXPECT_EQ(back.channel, n.channel) << n.name;
    EXPECT_EQ(back.follower, n.follower) << n.name;
  }
  EXPECT_TRUE(names.count("events_c.4"));
  EXPECT_TRUE(names.count("min_inter_event_b"));
  EXPECT_EQ(ParseMetricName("events_b.5", 4).definition, nullptr);  // no follower 5
  EXPECT_EQ(ParseMetricName("events_b.0", 4).definition, nullptr);
  EXPECT_EQ(ParseMetricName("events_b.x", 4).definition, nullptr);
  EXPECT_EQ(ParseMetricName("min_inter_event_b.1", 4).definition, nullptr);  // not per follower
  EXPECT_EQ(ParseMetricName("message").definition, nullptr);
  EXPECT_EQ(MetricLabel(ParseMetricName("events_b.2")), "PETM-B triggers, follower 2");
}

// MetricRow indexes the table by id; the certificate and scope rows carry
// what writes them, and only the simulation rows a scope limit.
TEST(MetricTable, IdsAndPerSourceFields) {
  const auto rows = MetricTable();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const MetricDefinition& d = rows[k];
    EXPECT_EQ(static_cast<std::size_t>(d.id), k) << d.name;
    EXPECT_EQ(&MetricRow(d.id), &d) << d.name;
    EXPECT_EQ(d.certificate_value != nullptr, d.source == MetricSource::kTheory) << d.name;
    EXPECT_EQ(d.at_scope_exit != nullptr, d.source == MetricSource::kScope) << d.name;
    if (d.scope_limit != MetricScopeLimit::kNone) {
      EXPECT_EQ(d.source, MetricSource::kSimulation) << d.name;
    }
  }
  EXPECT_EQ(MetricKey(MetricId::kPhi8Max), "phi8_max");
  EXPECT_EQ(MetricKey(MetricId::kScopeExitConvergence), "scope_exit_convergence");
}

// The simulation metrics of a result whose numbers are known.
TEST(MetricTable, SimulationMetricsOfAHandMadeResult) {
  Problem p = PaperExampleProblem();
  p.design.petm_c = false;
  SimulationResult r;
  r.status = SimulationStatus::kCompleted;
  r.events[0].counts = {10, 20, 30, 40};
  r.events[0].min_inter_event = 0.01;
  r.events[1].counts = {1, 2, 3, 4};
  r.events[2].counts = {7, 7, 7, 7};  // PETM-C is off: these do not count
  r.events[2].min_inter_event = 0.5;
  r.messages = 123;
  r.convergence_time = 4.5;
  r.iae = 2.0;
  const auto value = [&](const std::string& name) {
    const MetricName n = ParseMetricName(name, 4);
    return n.definition->compute(p, r, n.channel, n.follower);
  };
  EXPECT_EQ(value("events_a"), 100);
  EXPECT_EQ(value("events_a.3"), 30);
  EXPECT_EQ(value("events_b"), 10);
  EXPECT_EQ(value("events_c"), 0);
  EXPECT_EQ(value("events_c.1"), 0);
  EXPECT_EQ(value("events_total"), 110);
  EXPECT_EQ(value("messages"), 123);
  EXPECT_EQ(value("convergence_time"), 4.5);
  EXPECT_EQ(value("iae"), 2.0);
  EXPECT_EQ(value("min_inter_event_a"), 0.01);
  EXPECT_TRUE(std::isnan(value("min_inter_event_b")));  // no interval recorded
  EXPECT_TRUE(std::isnan(value("min_inter_event_c")));  // channel off
  p.design.petm_c = true;
  EXPECT_EQ(value("events_c"), 28);
  EXPECT_EQ(value("events_total"), 138);
  EXPECT_EQ(value("min_inter_event_c"), 0.5);
  r.convergence_time = std::nan("");
  EXPECT_TRUE(std::isnan(value("convergence_time")));
}

}  // namespace
}  // namespace petune
