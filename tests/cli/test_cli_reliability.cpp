// The run directory of tune and pareto as a careless or hostile user meets
// it (issue 16): one writer per directory, nothing of a previous run lost to
// a spec error found late, a damaged journal is bad input (exit 2, one line
// in words), strict numbers on the command line and in the spec.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "capture.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kProblem = std::string(PETUNE_SOURCE_DIR) + "/examples/paper/problem.json";
const std::string kTuneSpec = std::string(PETUNE_SOURCE_DIR) + "/examples/paper/tune.json";

Output Petune(const std::string& args) {
  return Capture(std::string(PETUNE_EXE) + " " + args + " 2>&1");
}

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// `petune tune PROBLEM --spec SPEC --out OUT --threads 1` in a child
// process (its pid; the caller signals and reaps it).
pid_t StartTune(const std::string& spec, const fs::path& out) {
  const pid_t child = fork();
  if (child == 0) {
    execl(PETUNE_EXE, PETUNE_EXE, "tune", kProblem.c_str(), "--spec", spec.c_str(), "--out",
          out.c_str(), "--threads", "1", static_cast<char*>(nullptr));
    _exit(127);
  }
  return child;
}

// Output that cannot be written is a failure (exit 1, saying so), not
// success: stdout on a full device (/dev/full) or closed (issue 31, item 8).
TEST(Stdout, WriteErrorsFailTheCommand) {
  for (const std::string& args : std::vector<std::string>{
           "check " + kProblem, "simulate " + kProblem + " --json", "reproduce"}) {
    const Output full = Capture(std::string(PETUNE_EXE) + " " + args + " 2>&1 >/dev/full");
    EXPECT_EQ(full.status, 1) << args << ": " << full.out;
    EXPECT_NE(full.out.find("cannot write the standard output"), std::string::npos) << full.out;
    const Output closed = Capture(std::string(PETUNE_EXE) + " " + args + " 2>&1 >&-");
    EXPECT_EQ(closed.status, 1) << args << ": " << closed.out;
  }
  // Written: exit 0 as before.
  EXPECT_EQ(Capture(std::string(PETUNE_EXE) + " check " + kProblem + " >/dev/null").status, 0);
}

class RunDirectory : public ScratchDirectory {
 protected:
  RunDirectory() : ScratchDirectory("petune_cli_rel") {}
  std::string Spec(const std::function<void(json&)>& edit) {
    std::ifstream in(kTuneSpec);
    json j = json::parse(in);
    edit(j);
    const fs::path p = dir_ / ("spec" + std::to_string(++specs_) + ".json");
    std::ofstream(p) << j.dump();
    return p.string();
  }
  int specs_ = 0;
};

// A second run into a directory in use is refused at once (exit 2, naming
// the holder); the first run's outputs are its own.
TEST_F(RunDirectory, SecondWriterIsRefused) {
  const fs::path out = dir_ / "run";
  const std::string spec = Spec([](json& j) { j["budget"] = 100000; });
  const pid_t child = StartTune(spec, out);
  ASSERT_GT(child, 0);
  // Wait until the first run holds the lock (its journal exists).
  for (int k = 0; k < 200 && !fs::exists(out / "run.sqlite"); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(fs::exists(out / "run.sqlite"));
  const Output second = Petune("tune " + kProblem + " --spec " + kTuneSpec + " --out " +
                               out.string() + " --budget 5");
  const Output resume =
      Petune("tune " + kProblem + " --spec " + spec + " --out " + out.string() + " --resume");
  kill(child, SIGINT);
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_EQ(second.status, 2) << second.out;
  EXPECT_NE(second.out.find("in use by another petune run (pid " + std::to_string(child)),
            std::string::npos)
      << second.out;
  EXPECT_EQ(resume.status, 2) << resume.out;
  EXPECT_EQ(resume.out.find("UNIQUE"), std::string::npos) << resume.out;
  // The interrupted first run wrote its outputs for its own budget.
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);  // interrupted
  const json summary = json::parse(Read(out / "summary.json"));
  EXPECT_EQ(summary["budget"], 100000);
}

// A spec error is found before anything of the previous run is touched.
TEST_F(RunDirectory, LateSpecErrorKeepsThePreviousRun) {
  const fs::path out = dir_ / "run";
  const Output first =
      Petune("tune " + kProblem + " --spec " + Spec([](json& j) { j["budget"] = 12; }) + " --out " +
             out.string() + " --threads 1");
  ASSERT_EQ(first.status, 0) << first.out;
  const std::string journal = Read(out / "run.sqlite");
  const std::string best = Read(out / "best.json");
  // Errors found at different stages: the spec's pareto section, a
  // constraint written in hexadecimal, a baseline constraint with a failing
  // starting design (found after the baseline simulation).
  const Output bad_pareto = Petune("tune " + kProblem + " --spec " + Spec([](json& j) {
                                     j["pareto"] = {{"epsilon_method", "bogus"}};
                                   }) +
                                   " --out " + out.string());
  const Output bad_limit =
      Petune("tune " + kProblem + " --spec " +
             Spec([](json& j) { j["objective"]["constraints"] = {"convergence_time <= 0x5"}; }) +
             " --out " + out.string());
  const Output bad_baseline = Petune("tune " + kProblem + " --set 'K=[[5,5]]' --spec " + kTuneSpec +
                                     " --out " + out.string());
  EXPECT_EQ(bad_pareto.status, 2) << bad_pareto.out;
  EXPECT_NE(bad_pareto.out.find("pareto.epsilon_method"), std::string::npos) << bad_pareto.out;
  EXPECT_EQ(bad_limit.status, 2) << bad_limit.out;
  EXPECT_NE(bad_limit.out.find("0x5"), std::string::npos) << bad_limit.out;
  EXPECT_EQ(bad_baseline.status, 2) << bad_baseline.out;
  EXPECT_NE(bad_baseline.out.find("starting design fails"), std::string::npos) << bad_baseline.out;
  EXPECT_EQ(Read(out / "run.sqlite"), journal);
  EXPECT_EQ(Read(out / "best.json"), best);
}

// A new run into a used directory replaces the previous run's outputs: a
// new run killed before its end leaves its journal and no stale best.json.
TEST_F(RunDirectory, NewRunClearsThePreviousOutputsBeforeItsJournal) {
  const fs::path out = dir_ / "run";
  ASSERT_EQ(Petune("tune " + kProblem + " --spec " + kTuneSpec + " --out " + out.string() +
                   " --budget 6 --threads 1")
                .status,
            0);
  ASSERT_TRUE(fs::exists(out / "best.json"));
  const std::string spec = Spec([](json& j) { j["budget"] = 100000; });
  const pid_t child = StartTune(spec, out);
  ASSERT_GT(child, 0);
  // The new journal replaces the old one: renamed into place, so another
  // inode (the budget is not part of a journal's identity, so its text
  // would not tell).
  auto inode = [&] {
    struct stat st {};
    return ::stat((out / "run.sqlite").c_str(), &st) == 0 ? st.st_ino : ino_t{0};
  };
  const ino_t before = inode();
  bool replaced = false;
  for (int k = 0; k < 400 && !replaced; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    replaced = inode() != before && inode() != 0;
  }
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  ASSERT_TRUE(replaced);
  EXPECT_FALSE(fs::exists(out / "best.json"));
  EXPECT_FALSE(fs::exists(out / "history.csv"));
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  // And the killed run resumes.
  const Output resumed = Petune("tune " + kProblem + " --spec " + spec + " --out " + out.string() +
                                " --resume --budget 20 --threads 1");
  EXPECT_EQ(resumed.status, 0) << resumed.out;
}

// A damaged journal: exit 2, one line in words, neither SQLite's nor the
// JSON library's raw text alone.
TEST_F(RunDirectory, DamagedJournalIsBadInput) {
  const fs::path out = dir_ / "run";
  ASSERT_EQ(Petune("tune " + kProblem + " --spec " + kTuneSpec + " --out " + out.string() +
                   " --budget 6 --threads 1")
                .status,
            0);
  const std::string good = Read(out / "run.sqlite");
  // Not a database at all.
  std::ofstream(out / "run.sqlite", std::ios::trunc) << "this is not a database";
  fs::remove(out / "run.sqlite-wal");
  fs::remove(out / "run.sqlite-shm");
  Output r =
      Petune("tune " + kProblem + " --spec " + kTuneSpec + " --out " + out.string() + " --resume");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("damaged or not a petune journal"), std::string::npos) << r.out;
  // An empty file (what a kill during the creation left before the fix).
  std::ofstream(out / "run.sqlite", std::ios::trunc).flush();
  r = Petune("tune " + kProblem + " --spec " + kTuneSpec + " --out " + out.string() + " --resume");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_EQ(r.out.find("json.exception"), std::string::npos) << r.out;
}

TEST_F(RunDirectory, OutThatCannotBeWrittenFailsBeforeTheBaseline) {
  const Output r = Petune("tune " + kProblem + " --spec " + kTuneSpec + " --out /proc/self");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--out"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("petune tune:"), std::string::npos) << r.out;  // no evaluation ran
}

TEST_F(RunDirectory, StrictNumbers) {
  const std::string out = (dir_ / "run").string();
  for (const std::string seed : {"9223372036854775808", "18446744073709551616", "-1", "1e3"}) {
    const Output r = Petune("tune " + kProblem + " --spec " + kTuneSpec + " --out " + out +
                            " --budget 2 --seed " + seed);
    EXPECT_EQ(r.status, 2) << seed << ": " << r.out;
    EXPECT_NE(r.out.find("--seed"), std::string::npos) << r.out;
  }
  const Output max = Petune("tune " + kProblem + " --spec " + kTuneSpec + " --out " + out +
                            " --budget 2 --threads 1 --json --seed 9223372036854775807");
  ASSERT_EQ(max.status, 0) << max.out;
  EXPECT_NE(max.out.find("\"seed\": 9223372036854775807"), std::string::npos);
  const Output description = Petune("tune " + kProblem + " --spec " +
                                    Spec([](json& j) { j["description"] = 5; }) + " --out " + out);
  EXPECT_EQ(description.status, 2);
  EXPECT_NE(description.out.find("description"), std::string::npos) << description.out;
  const Output population = Petune("tune " + kProblem + " --spec " + Spec([](json& j) {
                                     j["pareto"] = {{"population", 4294967336LL}};
                                   }) +
                                   " --out " + out);
  EXPECT_EQ(population.status, 2);
  EXPECT_NE(population.out.find("pareto.population"), std::string::npos) << population.out;
}

// Several srun tasks without MPI (`srun --mpi=none`): each would run the
// whole search alone; every one is refused before anything is read or
// written, with or without PETUNE_WITH_MPI (Slurm's variables set by hand:
// tests/slurm runs the real srun).
TEST_F(RunDirectory, SrunTasksWithoutMpiAreRefused) {
  const fs::path out = dir_ / "run";
  for (const char* command : {"tune", "pareto"}) {
    const Output r = Capture("env SLURM_STEP_NUM_TASKS=3 SLURM_PROCID=1 " +
                             std::string(PETUNE_EXE) + " " + command + " " + kProblem + " --spec " +
                             kTuneSpec + " --out " + out.string() + " --budget 2 2>&1");
    EXPECT_EQ(r.status, 2) << command << ": " << r.out;
    EXPECT_NE(r.out.find("petune: srun: task 1 of 3 of a Slurm step, but "), std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find(std::string("each task would run the whole ") + command + " alone"),
              std::string::npos)
        << r.out;
    EXPECT_FALSE(fs::exists(out)) << command;
  }
  // One task of a step is a threaded run.
  const Output one = Capture("env SLURM_STEP_NUM_TASKS=1 SLURM_PROCID=0 " +
                             std::string(PETUNE_EXE) + " tune " + kProblem + " --spec " +
                             kTuneSpec + " --out " + out.string() + " --budget 2 --threads 1 2>&1");
  EXPECT_EQ(one.status, 0) << one.out;
}

}  // namespace
