// End-to-end: the petune executable's outputs and exit codes against the
// library and against the paper.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "capture.hpp"
#include "petune/core/simulator.hpp"
#include "petune/io/problem_io.hpp"

namespace {

const std::string kExample = std::string(PETUNE_SOURCE_DIR) + "/examples/paper/problem.json";

// Runs `petune ARGS` (stderr to /dev/null unless asked) and captures stdout.
Output Petune(const std::string& args, bool with_stderr = false) {
  return Capture(std::string(PETUNE_EXE) + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null"));
}

TEST(Cli, SimulateJsonMatchesTheLibrary) {
  const Output o = Petune("simulate " + kExample + " --json");
  ASSERT_EQ(o.status, 0);
  const nlohmann::json j = nlohmann::json::parse(o.out);
  const petune::SimulationResult r = petune::Simulate(petune::io::LoadProblemFile(kExample));
  EXPECT_EQ(j["events"]["petm_a"], nlohmann::json(r.channel(petune::Channel::kA).counts));
  EXPECT_EQ(j["events"]["petm_b"], nlohmann::json(r.channel(petune::Channel::kB).counts));
  EXPECT_EQ(j["events"]["petm_c"], nlohmann::json({0, 0, 0, 0}));
  EXPECT_EQ(j["metrics"]["messages"], 173);
  EXPECT_EQ(j["metrics"]["events_total"], 106 + 93);
  EXPECT_DOUBLE_EQ(j["metrics"]["convergence_time"].get<double>(), r.convergence_time);
  EXPECT_TRUE(j["certified"].get<bool>());
}

TEST(Cli, SetAndTolChangeTheRun) {
  const nlohmann::json loose =
      nlohmann::json::parse(Petune("simulate " + kExample + " --json --tol 0.1").out);
  const nlohmann::json tight =
      nlohmann::json::parse(Petune("simulate " + kExample + " --json").out);
  EXPECT_LT(loose["metrics"]["convergence_time"].get<double>(),
            tight["metrics"]["convergence_time"].get<double>());
  const nlohmann::json zero = nlohmann::json::parse(
      Petune("simulate " + kExample + " --json --set sigma=0 --set rho=0").out);
  EXPECT_NEAR(zero["events"]["petm_b"][0].get<int>(), 971, 2);  // Table 3
  const nlohmann::json one = nlohmann::json::parse(
      Petune("simulate " + kExample + " --json --set sigma.1=0 --set rho.1=0").out);
  EXPECT_GT(one["events"]["petm_b"][0].get<int>(), 900);
  EXPECT_LT(one["events"]["petm_b"][1].get<int>(), 100);
}

TEST(Cli, BadInputExitsTwoWithOneLineNamingTheField) {
  Output o = Petune("simulate " + kExample + " --set iota_s=1", true);
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.out.find("iota_S"), std::string::npos) << o.out;
  EXPECT_EQ(std::count(o.out.begin(), o.out.end(), '\n'), 1) << o.out;
  o = Petune("simulate " + kExample + " --set T=-1", true);
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.out.find("design.T"), std::string::npos) << o.out;
  o = Petune("simulate /nonexistent.json", true);
  EXPECT_EQ(o.status, 2);
  o = Petune("simulate", true);
  EXPECT_EQ(o.status, 2);
}

// Issue 16: runs that would never end are refused before they start, with
// exit 2 and one line naming the parameter and the limit's setting.
TEST(Cli, SimulateRefusesEndlessRuns) {
  const std::pair<const char*, const char*> cases[] = {
      {"--set T=1e-300", "design.T: "},
      {"--set horizon=1e300", "simulation.horizon: "},
      {"--set max_step=1e-12 --set horizon=1", "simulation.max_step: "},
      {"--set T=0.04 --set Ts=0.04 --set max_step=1e-300", "simulation.max_step: "}};
  for (const auto& [sets, path] : cases) {
    const Output o = Petune("simulate " + kExample + " " + sets, true);
    EXPECT_EQ(o.status, 2) << sets << ": " << o.out;
    EXPECT_NE(o.out.find(path), std::string::npos) << o.out;
    EXPECT_NE(o.out.find("--set step_limit="), std::string::npos) << o.out;
    EXPECT_EQ(std::count(o.out.begin(), o.out.end(), '\n'), 1) << o.out;
  }
  // The limit is a setting, and the count is exact: 0.05 s / 1e-4 s = 500 steps.
  const std::string short_run = "simulate " + kExample + " --set max_step=1e-4 --set horizon=0.05";
  EXPECT_EQ(Petune(short_run + " --set step_limit=500").status, 0);
  EXPECT_EQ(Petune(short_run + " --set step_limit=499").status, 2);
}

// The divergence message reaches the user with the step to set.
TEST(Cli, DivergenceAtTooLargeAStepSaysWhatToSet) {
  const Output o = Petune("simulate " + kExample + " --set kappa=1e5 --json");
  ASSERT_EQ(o.status, 0) << o.out;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["status"], "diverged");
  EXPECT_NE(j["message"].get<std::string>().find("--set max_step="), std::string::npos)
      << j["message"];
}

// Bit `signal` of the mask `field` ("SigCgt": caught, "SigIgn": ignored) in
// /proc/PID/status.
bool SignalMask(pid_t pid, const std::string& field, int signal) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind(field + ":", 0) == 0) {
      const unsigned long long mask = std::stoull(line.substr(field.size() + 1), nullptr, 16);
      return (mask >> (signal - 1)) & 1ULL;
    }
  }
  return false;
}

// Starts `petune simulate` on a run of 1e8 steps (minutes) with `signal`'s
// disposition set to `disposition` (a shell starts background jobs with
// SIGINT ignored; nohup ignores SIGHUP), stderr into `err`; returns once the
// simulation's handlers are all in place.
pid_t StartLongSimulation(int signal, void (*disposition)(int), const std::string& err) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::signal(SIGINT, SIG_DFL);
    std::signal(signal, disposition);
    if (std::freopen(err.c_str(), "w", stderr) == nullptr) _exit(126);
    if (std::freopen("/dev/null", "w", stdout) == nullptr) _exit(126);
    execl(PETUNE_EXE, PETUNE_EXE, "simulate", kExample.c_str(), "--set", "horizon=1e6",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // The handlers go in one after the other (SIGINT, SIGTERM, SIGHUP): wait for
  // the last one, caught or left ignored.
  const auto handlers_in_place = [pid] {
    return SignalMask(pid, "SigCgt", SIGINT) && SignalMask(pid, "SigCgt", SIGTERM) &&
           (SignalMask(pid, "SigCgt", SIGHUP) || SignalMask(pid, "SigIgn", SIGHUP));
  };
  while (pid > 0 && !handlers_in_place()) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) != 0) return -1;  // ended before the simulation
    usleep(1000);
  }
  return pid;
}

std::string Slurp(const std::string& file) {
  std::ifstream in(file);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// SIGINT (Ctrl-C), SIGTERM and SIGHUP stop a long simulation from inside the
// integration loop: exit 1 with a message, not a kill.
TEST(Cli, SignalsStopALongSimulation) {
  const std::string err = (std::filesystem::temp_directory_path() /
                           ("petune_cli_signal_" + std::to_string(getpid()) + ".err"))
                              .string();
  for (const int signal : {SIGINT, SIGTERM, SIGHUP}) {
    const pid_t pid = StartLongSimulation(signal, SIG_DFL, err);
    ASSERT_GT(pid, 0) << Slurp(err);
    EXPECT_TRUE(SignalMask(pid, "SigCgt", signal)) << signal;
    ASSERT_EQ(kill(pid, signal), 0);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << signal;
    EXPECT_EQ(WEXITSTATUS(status), 1);
    EXPECT_NE(Slurp(err).find("interrupted at t = "), std::string::npos) << Slurp(err);
  }
  std::filesystem::remove(err);
}

// Under nohup, hanging up must not stop the run: an ignored SIGHUP stays
// ignored while the others are caught.
TEST(Cli, AnIgnoredSignalStaysIgnored) {
  const std::string err = (std::filesystem::temp_directory_path() /
                           ("petune_cli_nohup_" + std::to_string(getpid()) + ".err"))
                              .string();
  const pid_t pid = StartLongSimulation(SIGHUP, SIG_IGN, err);
  ASSERT_GT(pid, 0) << Slurp(err);
  EXPECT_TRUE(SignalMask(pid, "SigIgn", SIGHUP));
  EXPECT_FALSE(SignalMask(pid, "SigCgt", SIGHUP));
  EXPECT_TRUE(SignalMask(pid, "SigCgt", SIGTERM));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1);
  std::filesystem::remove(err);
}

TEST(Cli, CheckExitCodes) {
  EXPECT_EQ(Petune("check " + kExample).status, 0);
  EXPECT_EQ(Petune("check " + kExample + " --set T=0.06").status, 1);  // T_max = 0.0535
  EXPECT_EQ(Petune("check " + kExample + " --set K=[[5,5]]").status, 1);
  EXPECT_EQ(Petune("check " + kExample + " --set mu1=-3").status, 2);
  const nlohmann::json j = nlohmann::json::parse(Petune("check " + kExample + " --json").out);
  EXPECT_NEAR(j["T_max"].get<double>(), 0.0535, 5e-5);
  EXPECT_TRUE(j["certified"].get<bool>());
}

TEST(Cli, SimulateWarnsOnUncertifiedDesignButSucceeds) {
  const Output o = Petune("simulate " + kExample + " --set T=0.06", true);
  EXPECT_EQ(o.status, 0);
  EXPECT_NE(o.out.find("not certified"), std::string::npos);
}

TEST(Cli, OutDirectoryHasTrajectoriesEventsAndSummary) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("petune_test_out_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  ASSERT_EQ(Petune("simulate " + kExample + " --out " + dir.string()).status, 0);
  std::ifstream events(dir / "events.csv");
  std::string line;
  int rows = -1;  // header
  while (std::getline(events, line)) ++rows;
  EXPECT_EQ(rows, 106 + 93);
  std::ifstream traj(dir / "trajectories.csv");
  rows = -1;
  while (std::getline(traj, line)) ++rows;
  EXPECT_EQ(rows, 1501);  // t = 0, 0.01, ..., 15 at the default step
  // The problem written there reproduces the run exactly.
  const nlohmann::json again =
      nlohmann::json::parse(Petune("simulate " + (dir / "problem.json").string() + " --json").out);
  std::ifstream summary_file(dir / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(summary_file);
  EXPECT_EQ(again["metrics"], summary["metrics"]);
  std::filesystem::remove_all(dir);
}

// export from a simulate directory and from a `design` result: the JSON is
// the problem itself (one matrix row per line); --format c builds and its
// closed loop triggers as `simulate` does (tests/codegen/test_export_c.cpp
// compares instant by instant).
TEST(Cli, ExportSimulateDirectoryAndDesignResult) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("petune_test_export_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  const std::string sim = (dir / "sim").string();
  ASSERT_EQ(Petune("simulate " + kExample + " --set petm_c=true --out " + sim).status, 0);
  const std::string json_out = (dir / "sim_export.json").string();
  ASSERT_EQ(Petune("export " + sim + " -o " + json_out).status, 0);
  std::ifstream exported(json_out), original(dir / "sim" / "problem.json");
  const std::string text((std::istreambuf_iterator<char>(exported)), {});
  EXPECT_EQ(nlohmann::json::parse(text), nlohmann::json::parse(original));
  EXPECT_NE(text.find("[0.0, 1.0],\n"), std::string::npos) << text.substr(0, 300);
  EXPECT_EQ(Petune("export " + sim + " --format c").status, 2);  // needs -o DIR
  EXPECT_EQ(Petune("export " + sim + " --pick knee").status, 2);

  const std::string designed = (dir / "designed.json").string();
  ASSERT_EQ(Petune("design " + kExample + " --spec " + std::string(PETUNE_SOURCE_DIR) +
                   "/examples/paper/design.json --out " + designed)
                .status,
            0);
  const std::filesystem::path c = dir / "c";
  ASSERT_EQ(Petune("export " + designed + " --format c -o " + c.string()).status, 0);
  ExpectLoopTriggersAsSimulate(
      c, nlohmann::json::parse(Petune("simulate " + designed + " --json").out));
  std::filesystem::remove_all(dir);
}

TEST(Cli, ReproduceConfirmsEveryTrendOfThePaper) {
  const Output o = Petune("reproduce --json");
  ASSERT_EQ(o.status, 0);
  const nlohmann::json j = nlohmann::json::parse(o.out);
  ASSERT_GE(j["trends"].size(), 7u);
  for (const auto& t : j["trends"]) EXPECT_TRUE(t["holds"].get<bool>()) << t["statement"];
  // Table 5, first row: the paper's error 0.0008 and 286 PETM-B triggers per agent.
  const auto& row = j["tables"]["table5"]["rows"][0]["petune"];
  EXPECT_NEAR(row[1].get<double>(), 0.0008, 0.0001);
  EXPECT_NEAR(row[3].get<double>(), 286, 10);
}

TEST(Cli, HelpExplainsEverySubcommand) {
  const Output o = Petune("--help");
  EXPECT_EQ(o.status, 0);
  for (const char* sub : {"simulate", "check", "reproduce"}) {
    EXPECT_NE(o.out.find(sub), std::string::npos) << sub;
    EXPECT_EQ(Petune(std::string(sub) + " --help").status, 0) << sub;
  }
}

// pareto --reference scopes the run and --json prints its summary; the
// front.json, hypervolume.csv and report.md say the same; a bad reference is
// exit 2 naming the option.
TEST(Cli, ParetoReferenceJsonAndReport) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("petune_cli_pareto_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path spec = dir / "spec.json";
  std::ofstream(spec) << R"({"parameters": [
      {"name": "iota_psi", "lower": 0.1, "upper": 10, "scale": "log", "per_follower": true},
      {"name": "gamma_psi", "lower": 0.2, "upper": 3, "scale": "log"}],
    "objective": {"minimize": ["messages", "convergence_time"]},
    "pareto": {"population": 8}, "seed": 3, "budget": 32})";
  const Output o = Petune("pareto " + kExample + " --spec " + spec.string() + " --out " +
                          (dir / "run").string() + " --reference 250,6 --json");
  ASSERT_EQ(o.status, 0) << o.out;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["reference"], nlohmann::json({250.0, 6.0}));
  EXPECT_EQ(j["scope"], nlohmann::json({250.0, 6.0}));
  // Whole generations only: at most the budget.
  EXPECT_LE(j["evaluations"].get<int>(), 32);
  EXPECT_GT(j["evaluations"].get<int>(), 16);
  for (const auto& p : j["front"]) {
    EXPECT_LE(p["objectives"][0].get<double>(), 250);
    EXPECT_LE(p["objectives"][1].get<double>(), 6);
  }
  std::ifstream front_file(dir / "run" / "front.json");
  const nlohmann::json front = nlohmann::json::parse(front_file);
  EXPECT_EQ(front["hypervolume"], j["hypervolume"]);
  EXPECT_EQ(front["reference_rule"], "--reference");
  std::ifstream report(dir / "run" / "report.md");
  const std::string text((std::istreambuf_iterator<char>(report)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("hypervolume"), std::string::npos);
  EXPECT_NE(text.find("out of scope"), std::string::npos);
  const Output bad = Petune("pareto " + kExample + " --spec " + spec.string() + " --out " +
                                (dir / "bad").string() + " --reference 250",
                            true);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("--reference"), std::string::npos) << bad.out;
  std::filesystem::remove_all(dir);
}

}  // namespace
