// `petune robustness` end to end: a tuning spec as the scenario file, the
// files it writes against its own table, a tune directory as the source,
// bad scenario settings as exit 2 with the field named.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "capture.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kPaper = std::string(PETUNE_SOURCE_DIR) + "/examples/paper/problem.json";

Output Petune(const std::string& args) {
  return Capture(std::string(PETUNE_EXE) + " " + args + " 2>&1");
}

class RobustnessCli : public ScratchDirectory {
 protected:
  RobustnessCli() : ScratchDirectory("petune_robustness_cli") {}
  std::string Write(const std::string& name, const json& j) {
    const fs::path file = dir_ / name;
    std::ofstream(file) << j.dump(2);
    return file.string();
  }
};

TEST_F(RobustnessCli, WritesTheStudyAndItsScenarios) {
  // A tuning spec will do: only its scenarios section is read.
  const std::string spec = Write(
      "spec.json",
      {{"parameters", json::array()},
       {"objective", {{"minimize", "messages"}}},
       {"scenarios", {{"count", 30}, {"seed", 4}, {"A_relative_spread", {{0, 0}, {0, 0.05}}}}}});
  const fs::path out = dir_ / "study";
  const Output r = Petune("robustness " + kPaper + " --scenarios " + spec + " --out " +
                          out.string() + " --threads 2");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("31 scenarios"), std::string::npos) << r.out;
  for (const char* f : {"robustness.json", "scenarios.csv", "design.json", "units.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream in(out / "robustness.json");
  const json j = json::parse(in);
  EXPECT_EQ(j["format"], "petune-robustness-1");
  EXPECT_EQ(j["scenarios"], 31);
  // The CSV has one row per scenario, and its messages column gives the
  // JSON's minimum and maximum.
  std::ifstream csv(out / "scenarios.csv");
  std::string header, line;
  std::getline(csv, header);
  std::size_t column = 0;
  {
    std::stringstream h(header);
    std::string cell;
    for (std::size_t k = 0; std::getline(h, cell, ','); ++k)
      if (cell == "messages") column = k;
  }
  ASSERT_GT(column, 0u);
  double lo = 1e300, hi = -1e300;
  int rows = 0, ok = 0;
  while (std::getline(csv, line)) {
    std::stringstream l(line);
    std::string cell;
    for (std::size_t k = 0; std::getline(l, cell, ','); ++k) {
      if (k == 1 && cell == "ok") ++ok;
      if (k == column) {
        lo = std::min(lo, std::stod(cell));
        hi = std::max(hi, std::stod(cell));
      }
    }
    ++rows;
  }
  EXPECT_EQ(rows, 31);
  EXPECT_EQ(j["metrics"]["messages"]["quantiles"]["0"], lo);
  EXPECT_EQ(j["metrics"]["messages"]["quantiles"]["1"], hi);
  EXPECT_DOUBLE_EQ(j["converged_share"].get<double>(), ok / 31.0);
  // The nominal scenario is the paper's design: 173 messages (Table 1).
  std::ifstream again(out / "scenarios.csv");
  std::getline(again, line);
  std::getline(again, line);
  EXPECT_EQ(line.rfind("0,ok,", 0), 0u) << line;
  std::stringstream first(line);
  std::string cell;
  for (std::size_t k = 0; k <= column; ++k) std::getline(first, cell, ',');
  EXPECT_EQ(std::stod(cell), 173.0) << line;
}

TEST_F(RobustnessCli, BadScenarioSettingsNameTheField) {
  const std::string bad = Write("bad.json", {{"count", 3}, {"quantile", 0.9}});
  Output r = Petune("robustness " + kPaper + " --scenarios " + bad);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("scenarios.quantile"), std::string::npos) << r.out;
  const std::string shape = Write("shape.json", {{"count", 3}, {"B_absolute_spread", {{1, 2}}}});
  r = Petune("robustness " + kPaper + " --scenarios " + shape);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("scenarios.B_absolute_spread"), std::string::npos) << r.out;
  r = Petune("robustness " + kPaper + " --scenarios " + shape + " --count 0");
  EXPECT_EQ(r.status, 2) << r.out;
}

// simulate reports lost messages and the noise when they are on, and not
// otherwise (the paper's summary is unchanged).
TEST_F(RobustnessCli, SimulateReportsSentAndDelivered) {
  Output r = Petune("simulate " + kPaper);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.find("lost "), std::string::npos);
  r = Petune("simulate " + kPaper + " --set loss_b=0.3 --set loss_seed=2");
  ASSERT_EQ(r.status, 0) << r.out;
  const std::size_t at = r.out.find("lost ");
  ASSERT_NE(at, std::string::npos) << r.out;
  int lost = 0, a = 0, b = 0, c = 0, delivered = 0, messages = 0;
  ASSERT_EQ(
      std::sscanf(r.out.c_str() + at, "lost %d (PETM-A %d, PETM-B %d, PETM-C %d; delivered %d)",
                  &lost, &a, &b, &c, &delivered),
      5)
      << r.out.substr(at, 80);
  ASSERT_EQ(std::sscanf(r.out.c_str() + r.out.find("messages "), "messages %d", &messages), 1);
  EXPECT_GT(lost, 0);
  EXPECT_EQ(a, 0);
  EXPECT_EQ(lost, a + b + c);
  EXPECT_EQ(r.out.find("delays "), std::string::npos);
  EXPECT_EQ(delivered, messages - lost);
  // The JSON has the same count as a metric.
  r = Capture(std::string(PETUNE_EXE) + " simulate " + kPaper +
              " --set loss_b=0.3 --set loss_seed=2 --json 2>/dev/null");
  const json j = json::parse(r.out);
  EXPECT_EQ(j["metrics"]["lost_b"], b) << j.dump().substr(0, 400);
  // PETM-A's lost deliveries, and the delays when they are on.
  r = Petune("simulate " + kPaper + " --set loss_a=0.2 --set delay_a=0.01 --set delay_b=0.02");
  ASSERT_EQ(r.status, 0) << r.out;
  ASSERT_NE(r.out.find("lost "), std::string::npos) << r.out;
  ASSERT_EQ(std::sscanf(r.out.c_str() + r.out.find("lost "),
                        "lost %d (PETM-A %d, PETM-B %d, PETM-C %d; delivered %d)", &lost, &a, &b,
                        &c, &delivered),
            5);
  EXPECT_GT(a, 0);
  EXPECT_EQ(b + c, 0);
  const std::size_t delays = r.out.find("delays ");
  ASSERT_NE(delays, std::string::npos) << r.out;
  EXPECT_NE(r.out.find("PETM-A 0.01 s, PETM-B 0.02 s, PETM-C 0 s (constant)", delays),
            std::string::npos)
      << r.out.substr(delays, 160);
  r = Capture(std::string(PETUNE_EXE) + " simulate " + kPaper +
              " --set loss_a=0.2 --set delay_a=0.01 --set delay_b=0.02 --json 2>/dev/null");
  EXPECT_EQ(json::parse(r.out)["metrics"]["lost_a"], a);
}

}  // namespace
