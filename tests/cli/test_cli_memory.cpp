// The memory limit end to end (issue 31, item 2): large delays used to have
// no bound (`simulate --set delay_a=1e4` took 43 s and 0.7 GB, 1e6 was
// killed by the kernel at 24 GB). A delay longer than the horizon now needs
// no more than the horizon sends; what still would not fit in
// simulation.memory_limit is refused before the run (exit 2), naming the
// parameter to blame.
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "capture.hpp"

namespace {

const std::string kProblem = std::string(PETUNE_SOURCE_DIR) + "/examples/paper/problem.json";
const std::string kTuneSpec = std::string(PETUNE_SOURCE_DIR) + "/examples/paper/tune.json";

Output Petune(const std::string& args) {
  return Capture(std::string(PETUNE_EXE) + " " + args + " 2>&1");
}

// The run and its wall-clock time in s.
std::pair<Output, double> Timed(const std::string& args) {
  const auto start = std::chrono::steady_clock::now();
  Output o = Petune(args);
  return {o, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()};
}

// simulate's report without its "delays" line (which echoes the setting).
std::string WithoutDelayLine(const std::string& report) {
  std::string out;
  std::size_t at = 0;
  while (at < report.size()) {
    std::size_t end = report.find('\n', at);
    if (end == std::string::npos) end = report.size();
    const std::string line = report.substr(at, end - at);
    if (line.rfind("delays", 0) != 0) out += line + "\n";
    at = end + 1;
  }
  return out;
}

class CliMemory : public ScratchDirectory {
 protected:
  CliMemory() : ScratchDirectory("petune_cli_memory") {}
};

// The command: a delay no message survives within the horizon is
// the run with any such delay (here 20 s), done at once.
TEST_F(CliMemory, DelayBeyondTheHorizonRunsAtOnce) {
  const auto [reference, reference_time] = Timed("simulate " + kProblem + " --set delay_a=20");
  ASSERT_EQ(reference.status, 0) << reference.out;
  for (const char* delay : {"1e4", "1e6"}) {
    const auto [o, seconds] = Timed("simulate " + kProblem + " --set delay_a=" + delay);
    EXPECT_EQ(o.status, 0) << delay << ": " << o.out;
    EXPECT_EQ(WithoutDelayLine(o.out), WithoutDelayLine(reference.out)) << delay;
    EXPECT_LT(seconds, 10.0) << delay;  // 43 s and 0.7 GB (1e4), killed (1e6) before
  }
}

// A delay that does not fit is refused in well under a second, naming it,
// the bytes and the way out; the same in tune (before the baseline).
TEST_F(CliMemory, DelayThatDoesNotFitIsRefusedNamingIt) {
  const std::string big = " --set delay_a=1e5 --set horizon=1e6";
  const auto [o, seconds] = Timed("simulate " + kProblem + big);
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_LT(seconds, 1.0) << o.out;
  EXPECT_NE(o.out.find("simulation.delay_a: the run needs about"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("PETM-A messages in flight"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("--set memory_limit=N"), std::string::npos) << o.out;
  // The limit is a setting: a run that fits by default is refused below its
  // estimate.
  EXPECT_EQ(Petune("simulate " + kProblem + " --set delay_a=5").status, 0);
  const Output low = Petune("simulate " + kProblem + " --set delay_a=5 --set memory_limit=1e5");
  EXPECT_EQ(low.status, 2) << low.out;
  EXPECT_NE(low.out.find("simulation.delay_a"), std::string::npos) << low.out;

  const Output tune = Petune("tune " + kProblem + " --spec " + kTuneSpec + " --out " +
                             (dir_ / "tune").string() + " --threads 1" + big);
  EXPECT_EQ(tune.status, 2) << tune.out;
  EXPECT_NE(tune.out.find("simulation.delay_a"), std::string::npos) << tune.out;
}

// simulate --out records trajectories: a horizon whose samples would not
// fit is refused naming the horizon (without --out it runs nothing large).
TEST_F(CliMemory, TrajectoriesThatDoNotFitAreRefusedNamingTheHorizon) {
  const auto [o, seconds] =
      Timed("simulate " + kProblem + " --set horizon=1e6 --out " + (dir_ / "sim").string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_LT(seconds, 1.0) << o.out;
  EXPECT_NE(o.out.find("simulation.horizon"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("trajectories take"), std::string::npos) << o.out;
}

TEST_F(CliMemory, MemoryLimitBelowOneIsRefused) {
  const Output o = Petune("simulate " + kProblem + " --set memory_limit=0");
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("simulation.memory_limit: must be >= 1"), std::string::npos) << o.out;
}

}  // namespace
