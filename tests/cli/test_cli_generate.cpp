// `petune generate` end to end: the file it writes is read by check and
// simulate (certified where the theory allows), the same seed gives the same
// file, and bad options are one-line errors naming the option (exit 2).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>
#include <string>

#include "capture.hpp"

namespace {

namespace fs = std::filesystem;

Output Petune(const std::string& args) {
  return Capture(std::string(PETUNE_EXE) + " " + args + " 2>&1");
}

std::string Read(const fs::path& file) {
  std::ostringstream s;
  s << std::ifstream(file).rdbuf();
  return s.str();
}

class CliGenerate : public ScratchDirectory {
 protected:
  CliGenerate() : ScratchDirectory("petune_cli_generate") {}
};

TEST_F(CliGenerate, WritesAProblemThatCheckCertifiesAndSimulateRuns) {
  const std::string file = (dir_ / "tree.json").string();
  const Output g = Petune("generate tree -N 12 --seed 4 -o " + file);
  ASSERT_EQ(g.status, 0) << g.out;
  EXPECT_NE(g.out.find("tree, 12 second-order followers"), std::string::npos) << g.out;
  const Output c = Petune("check " + file);
  EXPECT_EQ(c.status, 0) << c.out;
  EXPECT_NE(c.out.find("Verdict: certified"), std::string::npos) << c.out;
  const Output s = Petune("simulate " + file + " --set horizon=2");
  EXPECT_EQ(s.status, 0) << s.out;
  EXPECT_NE(s.out.find("status: completed"), std::string::npos) << s.out;
  const std::string third = (dir_ / "grid3.json").string();
  ASSERT_EQ(Petune("generate grid -N 9 --plant third-order -o " + third).status, 0);
  EXPECT_EQ(Petune("check " + third).status, 0);
}

// check says which path computed T_max and with what tolerance (issue 32):
// the structured path above 16 followers, the dense one below.
TEST_F(CliGenerate, CheckSaysWhichPathAndToleranceComputedTMax) {
  const std::string file = (dir_ / "tree40.json").string();
  ASSERT_EQ(Petune("generate tree -N 40 --T 0.002 -o " + file).status, 0);
  const Output c = Petune("check " + file);
  EXPECT_NE(c.out.find("  T_max: structured path: sparse P ("), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("by Lanczos (tolerance 1e-12)"), std::string::npos) << c.out;
  const Output j = Capture(std::string(PETUNE_EXE) + " check --json " + file);
  const nlohmann::json report = nlohmann::json::parse(j.out);
  EXPECT_EQ(report["T_max_path"], "structured");
  EXPECT_LT(report["T_max_lyapunov_residual"].get<double>(), 1e-8);
  EXPECT_GT(report["T_max"].get<double>(), 0.0);
  const std::string small = (dir_ / "tree8.json").string();
  ASSERT_EQ(Petune("generate tree -N 8 -o " + small).status, 0);
  const Output d = Capture(std::string(PETUNE_EXE) + " check --json " + small);
  EXPECT_EQ(nlohmann::json::parse(d.out)["T_max_path"], "dense");
}

TEST_F(CliGenerate, SameSeedSameFileOnStdout) {
  const Output a = Capture(std::string(PETUNE_EXE) + " generate small-world -N 20 --seed 8");
  const Output b = Capture(std::string(PETUNE_EXE) + " generate small-world -N 20 --seed 8");
  const Output c = Capture(std::string(PETUNE_EXE) + " generate small-world -N 20 --seed 9");
  ASSERT_EQ(a.status, 0);
  EXPECT_EQ(a.out, b.out);
  EXPECT_NE(a.out, c.out);
  const std::string file = (dir_ / "sw.json").string();
  ASSERT_EQ(Petune("generate small-world -N 20 --seed 8 -o " + file).status, 0);
  EXPECT_EQ(Read(file), a.out);
}

TEST_F(CliGenerate, BadOptionsAreOneLineErrorsNamingTheOption) {
  const Output family = Petune("generate tre -N 3");
  EXPECT_EQ(family.status, 2);
  EXPECT_NE(family.out.find("FAMILY"), std::string::npos) << family.out;
  const Output poles = Petune("generate tree -N 4 --K-poles=-1,-2,-3");
  EXPECT_EQ(poles.status, 2);
  EXPECT_EQ(poles.out,
            "petune: --K-poles: needs 2 real poles for this plant (one per state), got 3\n");
  const Output rewire = Petune("generate small-world -N 5 --rewire 2");
  EXPECT_EQ(rewire.status, 2);
  EXPECT_EQ(rewire.out, "petune: --rewire: must lie in [0, 1]\n");
  EXPECT_EQ(Petune("generate chain -N 0").status, 2);
  EXPECT_EQ(Petune("generate chain -N 3 --T 0").out,
            "petune: --T: must be a positive number of seconds\n");
}

// On a network too wide for a column per follower, the summary's rows are
// the spread over the followers (min, median, max and who, total), computed
// here from the JSON's per-follower counts; no line is wider than a terminal.
TEST_F(CliGenerate, WideNetworksSummariseTheTriggerRows) {
  const std::string file = (dir_ / "tree40.json").string();
  ASSERT_EQ(Petune("generate tree -N 40 --seed 2 -o " + file).status, 0);
  const Output human = Capture(std::string(PETUNE_EXE) + " simulate " + file + " --set horizon=3");
  const Output json =
      Capture(std::string(PETUNE_EXE) + " simulate " + file + " --set horizon=3 --json");
  ASSERT_EQ(human.status, 0) << human.out;
  ASSERT_EQ(json.status, 0) << json.out;
  std::istringstream lines(human.out);
  for (std::string line; std::getline(lines, line);) EXPECT_LE(line.size(), 100u) << line;
  std::vector<int> a = nlohmann::json::parse(json.out)["events"]["petm_a"].get<std::vector<int>>();
  ASSERT_EQ(a.size(), 40u);
  const int total = std::accumulate(a.begin(), a.end(), 0);
  const auto busiest = std::max_element(a.begin(), a.end());
  const int who = static_cast<int>(busiest - a.begin()) + 1;
  const int max = *busiest;
  std::sort(a.begin(), a.end());
  std::ostringstream row;
  row << a.front() << ' ' << a[20] << ' ' << max << " #" << who << ' ' << total;
  const std::size_t at = human.out.find("\nPETM-A broadcasts") + 1;
  ASSERT_NE(at, 0u) << human.out;
  std::istringstream fields(human.out.substr(at, human.out.find('\n', at) - at));
  std::string label, channel, word;
  fields >> label >> channel;  // "PETM-A broadcasts"
  std::string got;
  while (fields >> word) got += (got.empty() ? "" : " ") + word;
  EXPECT_EQ(got, row.str()) << human.out;
}

}  // namespace
