// Reliability, round two (issue 31), end to end: what a careless or hostile
// user (or machine) does to a run directory and its inputs. Each test names
// its item of the issue; each failed before its fix.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "capture.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kProblem = std::string(PETUNE_SOURCE_DIR) + "/examples/paper/problem.json";
const std::string kTuneSpec = std::string(PETUNE_SOURCE_DIR) + "/examples/paper/tune.json";
const std::string kParetoSpec = std::string(PETUNE_SOURCE_DIR) + "/examples/paper/pareto.json";

Output Petune(const std::string& args) {
  return Capture(std::string(PETUNE_EXE) + " " + args + " 2>&1");
}

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// `petune ARGS...` in a child process with stdout and stderr to `log`.
pid_t Start(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t child = fork();
  if (child == 0) {
    if (FILE* f = std::freopen(log.c_str(), "w", stdout)) dup2(fileno(f), 2);
    std::vector<char*> argv = {const_cast<char*>(PETUNE_EXE)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(PETUNE_EXE, argv.data());
    _exit(127);
  }
  return child;
}

// Waits up to `limit` for the child; its wait status, or -1 (then killed).
int WaitFor(pid_t child, std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  int status = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (waitpid(child, &status, WNOHANG) == child) return status;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(child, SIGKILL);
  waitpid(child, &status, 0);
  return -1;
}

class Hostile : public ScratchDirectory {
 protected:
  Hostile() : ScratchDirectory("petune_cli_hostile") {}
  std::string Tune(const fs::path& out, const std::string& extra = "") {
    return "tune " + kProblem + " --spec " + kTuneSpec + " --out " + out.string() +
           " --threads 1 " + extra;
  }
};

// Item 1: a spec value nested 130 000 levels deep under a known key crashed
// tune and pareto (stack overflow while the spec was copied).
TEST_F(Hostile, DeeplyNestedSpecIsRefusedNotACrash) {
  const std::size_t levels = 130000;
  json spec = json::parse(Read(kTuneSpec));
  std::string text = spec.dump();
  const std::string key = "\"budget\":";
  const std::size_t at = text.find(key);
  ASSERT_NE(at, std::string::npos);
  const std::size_t value_end = text.find_first_of(",}", at);
  text.replace(at + key.size(), value_end - at - key.size(),
               std::string(levels, '[') + std::string(levels, ']'));
  const fs::path deep = dir_ / "deep.json";
  std::ofstream(deep) << text;
  for (const std::string& command : {std::string("tune"), std::string("pareto")}) {
    const Output r = Petune(command + " " + kProblem + " --spec " + deep.string() + " --out " +
                            (dir_ / command).string());
    EXPECT_EQ(r.status, 2) << command << ": " << r.out.substr(0, 400);
    EXPECT_NE(r.out.find("budget[0][0]"), std::string::npos) << r.out.substr(0, 400);
    EXPECT_NE(r.out.find("nested deeper than 256"), std::string::npos) << r.out.substr(0, 400);
  }
}

// Item 3: Ctrl-C (and SIGTERM) during the starting design's simulation was
// ignored until it ended (7-20 s with horizon 2e5): now it stops at once,
// exit 1, nothing written.
TEST_F(Hostile, SignalDuringTheFirstSimulationStopsAtOnce) {
  for (const int signal : {SIGINT, SIGTERM}) {
    const fs::path out = dir_ / ("run" + std::to_string(signal));
    const fs::path log = dir_ / "log.txt";
    const pid_t child = Start({"tune", kProblem, "--spec", kTuneSpec, "--out", out.string(),
                               "--set", "horizon=2e5", "--threads", "1"},
                              log);
    ASSERT_GT(child, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(1200));
    const auto sent = std::chrono::steady_clock::now();
    kill(child, signal);
    const int status = WaitFor(child, std::chrono::seconds(5));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
    ASSERT_NE(status, -1) << "still running 5 s after the signal";
    EXPECT_LT(seconds, 5.0);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 1);
    const std::string said = Read(log);
    EXPECT_NE(said.find("interrupted"), std::string::npos) << said;
    EXPECT_NE(said.find("nothing was written"), std::string::npos) << said;
    EXPECT_FALSE(fs::exists(out / "run.sqlite"));
    EXPECT_FALSE(fs::exists(out / "best.json"));
  }
}

// Item 4: a symbolic link planted at the lock's name had its target
// truncated and overwritten with petune's pid; a link at run.sqlite was
// written through on --resume.
TEST_F(Hostile, LinksInTheRunDirectoryAreNotFollowed) {
  const fs::path victim = dir_ / "victim.txt";
  std::ofstream(victim) << "precious\n";
  const fs::path out = dir_ / "run";
  fs::create_directories(out);
  fs::create_symlink(victim, out / ".petune-lock");
  const Output r = Petune(Tune(out, "--budget 3"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(Read(victim), "precious\n");
  EXPECT_FALSE(fs::is_symlink(out / ".petune-lock"));  // replaced, not followed
  // A journal that is a link: refused, the target untouched.
  fs::rename(out / "run.sqlite", dir_ / "elsewhere.sqlite");
  for (const char* suffix : {"-wal", "-shm"})
    fs::remove(out / (std::string("run.sqlite") + suffix));
  fs::create_symlink(dir_ / "elsewhere.sqlite", out / "run.sqlite");
  const std::string journal = Read(dir_ / "elsewhere.sqlite");
  const Output resume = Petune(Tune(out, "--budget 6 --resume"));
  EXPECT_EQ(resume.status, 2) << resume.out;
  EXPECT_NE(resume.out.find("symbolic link"), std::string::npos) << resume.out;
  const Output fresh = Petune(Tune(out, "--budget 3"));
  EXPECT_EQ(fresh.status, 2) << fresh.out;
  EXPECT_NE(fresh.out.find("symbolic link"), std::string::npos) << fresh.out;
  EXPECT_EQ(Read(dir_ / "elsewhere.sqlite"), journal);
  EXPECT_TRUE(fs::exists(out / "best.json"));  // refused before the outputs were touched
}

// Item 5: a tune into a directory that held a pareto run left the front
// files, and `export` exported the stale front's design.
TEST_F(Hostile, TuneIntoAParetoDirectoryExportsTheTunedDesign) {
  const fs::path out = dir_ / "run";
  ASSERT_EQ(Petune("pareto " + kProblem + " --spec " + kParetoSpec + " --out " + out.string() +
                   " --budget 40 --threads 1")
                .status,
            0);
  ASSERT_TRUE(fs::exists(out / "front.json"));
  const Output tune = Petune(Tune(out, "--budget 8"));
  ASSERT_EQ(tune.status, 0) << tune.out;
  for (const char* stale : {"front.json", "front.csv", "hypervolume.csv"})
    EXPECT_FALSE(fs::exists(out / stale)) << stale;
  const Output exported = Petune("export " + out.string() + " -o " + (dir_ / "x.json").string());
  ASSERT_EQ(exported.status, 0) << exported.out;
  EXPECT_EQ(json::parse(Read(dir_ / "x.json")), json::parse(Read(out / "best.json")));
  const json provenance = json::parse(Read(dir_ / "x.json.provenance.json"));
  EXPECT_EQ(provenance["source"].get<std::string>().rfind("tune ", 0), 0u) << provenance;
}

// Items 10 and 18: a run stopped while it wrote its outputs (here the third
// file cannot be renamed into place; a kill or a file-size limit alike) left
// the new best.json beside the old summary, and `export` exited 0. Now the
// set is recorded as incomplete until its last file is written, and readers
// refuse it; the resume that completes it makes it readable again.
TEST_F(Hostile, OutputsStoppedHalfWayAreNotReadAsASet) {
  const fs::path out = dir_ / "run";
  ASSERT_EQ(Petune(Tune(out, "--budget 8")).status, 0);
  ASSERT_EQ(Petune("export " + out.string()).status, 0);
  fs::remove(out / "history.csv");
  fs::create_directories(out / "history.csv" / "blocked");
  const Output stopped = Petune(Tune(out, "--budget 12 --resume"));
  EXPECT_EQ(stopped.status, 1) << stopped.out;
  for (const std::string& reader : {"export " + out.string(), "plot " + out.string()}) {
    const Output r = Petune(reader);
    EXPECT_EQ(r.status, 2) << reader << ": " << r.out;
    EXPECT_NE(r.out.find("incomplete"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("--resume"), std::string::npos) << r.out;
  }
  fs::remove_all(out / "history.csv");
  ASSERT_EQ(Petune(Tune(out, "--budget 12 --resume")).status, 0);
  EXPECT_EQ(Petune("export " + out.string()).status, 0);
  // A file replaced behind the record's back is not the set either.
  std::ofstream(out / "summary.json", std::ios::app) << " ";
  const Output mixed = Petune("export " + out.string());
  EXPECT_EQ(mixed.status, 2) << mixed.out;
  EXPECT_NE(mixed.out.find("summary.json is not the file"), std::string::npos) << mixed.out;
}

// Item 18: under a file-size limit petune died of SIGXFSZ without a word;
// now the write fails and says why (exit 1), and the journal is not called
// damaged (item 11).
TEST_F(Hostile, FileSizeLimitIsReportedNotAKill) {
  const fs::path out = dir_ / "run";
  ASSERT_EQ(Petune(Tune(out, "--budget 8")).status, 0);
  const Output r = Capture("ulimit -f 20; " + std::string(PETUNE_EXE) + " " +
                           Tune(out, "--budget 300 --resume") + " 2>&1");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("File too large"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("damaged or not a petune journal"), std::string::npos) << r.out;
  // Nothing journalled was lost: a resume without the limit goes on.
  const Output again = Petune(Tune(out, "--budget 12 --resume --json"));
  ASSERT_EQ(again.status, 0) << again.out;
}

// Item 11: disk full on --resume was "damaged or not a petune journal"
// (exit 2) though the journal is intact. Needs a small tmpfs (root).
TEST_F(Hostile, DiskFullOnResumeIsNotADamagedJournal) {
  const fs::path disk = dir_ / "disk";
  fs::create_directories(disk);
  if (mount("tmpfs", disk.c_str(), "tmpfs", 0, "size=1m") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const fs::path out = disk / "run";
  const Output first = Petune(Tune(out, "--budget 8"));
  EXPECT_EQ(first.status, 0) << first.out;
  (void)Capture("dd if=/dev/zero of=" + (disk / "fill").string() + " bs=4k 2>/dev/null");
  const Output full = Petune(Tune(out, "--budget 16 --resume"));
  fs::remove(disk / "fill");
  const Output freed = Petune(Tune(out, "--budget 16 --resume"));
  umount(disk.c_str());
  EXPECT_EQ(full.status, 1) << full.out;
  EXPECT_NE(full.out.find("No space left on device"), std::string::npos) << full.out;
  EXPECT_NE(full.out.find("not damaged"), std::string::npos) << full.out;
  EXPECT_EQ(freed.status, 0) << freed.out;
}

// Item 14: deleting DIR/.petune-lock mid-run let a second run in, and it
// replaced the first run's journal.
TEST_F(Hostile, DeletingTheLockFileDoesNotLetASecondRunIn) {
  const fs::path out = dir_ / "run";
  const pid_t child = Start({"tune", kProblem, "--spec", kTuneSpec, "--out", out.string(),
                             "--budget", "100000", "--threads", "1"},
                            dir_ / "log.txt");
  ASSERT_GT(child, 0);
  for (int k = 0; k < 200 && !fs::exists(out / "run.sqlite"); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(fs::exists(out / "run.sqlite"));
  fs::remove(out / ".petune-lock");
  const Output second = Petune(Tune(out, "--budget 5"));
  kill(child, SIGINT);
  EXPECT_NE(WaitFor(child, std::chrono::seconds(20)), -1);
  EXPECT_EQ(second.status, 2) << second.out;
  EXPECT_NE(second.out.find("in use by another petune run"), std::string::npos) << second.out;
  const json summary = json::parse(Read(out / "summary.json"));
  EXPECT_EQ(summary["budget"], 100000);  // the first run's outputs, its own journal
}

// Item 15: a run.sqlite that is a directory: exit 1 "cannot create it
// (Success)" after the previous outputs were deleted.
TEST_F(Hostile, JournalThatIsADirectoryIsRefusedFirst) {
  const fs::path out = dir_ / "run";
  ASSERT_EQ(Petune(Tune(out, "--budget 4")).status, 0);
  fs::remove(out / "run.sqlite");
  fs::create_directories(out / "run.sqlite" / "x");
  const Output r = Petune(Tune(out, "--budget 4"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("run.sqlite is a directory"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("Success"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out / "best.json"));
}

// Item 20: temporaries a killed run left (FILE.tmp-PID, run.sqlite.new-PID)
// stayed for ever; a new run removes them, and nothing else.
TEST_F(Hostile, ANewRunRemovesAKilledRunsTemporaries) {
  const fs::path out = dir_ / "run";
  fs::create_directories(out);
  for (const char* name : {"best.json.tmp-12345", "summary.json.tmp-a1B2c3", "run.sqlite.new-4242",
                           "run.sqlite.new-x9Y8z7-journal"})
    std::ofstream(out / name) << "left over";
  std::ofstream(out / "notes.tmp-mine") << "the user's";
  ASSERT_EQ(Petune(Tune(out, "--budget 3")).status, 0);
  for (const fs::directory_entry& e : fs::directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name.find(".tmp-") == std::string::npos || name == "notes.tmp-mine") << name;
    EXPECT_EQ(name.find(".new-"), std::string::npos) << name;
  }
  EXPECT_TRUE(fs::exists(out / "notes.tmp-mine"));
}

// Item 13: `tune --set T=1e-300` (horizon=1e300, max_step=1e-12) was
// refused blaming scenarios.count, with "-9223372036854775808 RK4 steps".
// Now the field at fault is named, as `simulate` names it.
TEST_F(Hostile, AnEndlessRunBlamesItsOwnField) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"T=1e-300", "design.T: "},
      {"horizon=1e300", "simulation.horizon: "},
      {"max_step=1e-12", "simulation.max_step: "}};
  for (const auto& [set, field] : cases) {
    for (const std::string& command : {std::string("tune"), std::string("pareto")}) {
      const std::string spec = command == "tune" ? kTuneSpec : kParetoSpec;
      const Output r = Petune(command + " " + kProblem + " --spec " + spec + " --out " +
                              (dir_ / "run").string() + " --set " + set);
      EXPECT_EQ(r.status, 2) << r.out;
      EXPECT_EQ(r.out.rfind("petune: " + field, 0), 0u) << set << ": " << r.out;
      EXPECT_EQ(r.out.find("scenarios.count"), std::string::npos) << r.out;
      EXPECT_EQ(r.out.find("-9223372036854775808"), std::string::npos) << r.out;
    }
  }
}

// Item 19: values accepted or replaced silently (--budget above the spec's
// 1e8 cap or past 2^63 saturated, --reference '' taken as none,
// generate --columns 0, a --k beyond the ring), and the other way, 5e-324
// refused as "not a number".
TEST_F(Hostile, NumbersOutOfRangeAreRefusedNotReplaced) {
  const std::string out = (dir_ / "run").string();
  const std::string tune = "tune " + kProblem + " --spec " + kTuneSpec + " --out " + out;
  const std::vector<std::pair<std::string, std::string>> refused = {
      {tune + " --budget 100000001", "--budget: must be an integer in [1, 100000000]"},
      {tune + " --budget 9223372036854775808", "--budget: must be an integer"},
      {tune + " --budget 1e3", "--budget: must be an integer"},
      {"pareto " + kProblem + " --spec " + kParetoSpec + " --out " + out + " --reference ''",
       "--reference: expected finite numbers"},
      {"generate grid -N 4 --columns 0", "--columns: must be an integer in [1, "},
      {"generate grid -N 4 --columns 5", "--columns: must be at most N = 4"},
      {"generate small-world -N 4 --k 4", "--k: must be at most N - 1 = 3"},
      {"generate small-world -N 4 --k 99999999999", "--k: must be an integer"}};
  for (const auto& [args, message] : refused) {
    const Output r = Petune(args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.out;
    EXPECT_NE(r.out.find(message), std::string::npos) << args << ": " << r.out;
    EXPECT_FALSE(fs::exists(dir_ / "run" / "run.sqlite")) << args;
  }
  // A subnormal is a number.
  const Output tiny = Petune("pareto " + kProblem + " --spec " + kParetoSpec + " --out " + out +
                             " --budget 4 --threads 1 --reference 5e-324,1e-310");
  EXPECT_EQ(tiny.status, 1) << tiny.out;  // read; nothing lies inside so small a box
  EXPECT_NE(tiny.out.find("reference point (--reference): 4.94066e-324 1e-310"), std::string::npos)
      << tiny.out;
  json spec = json::parse(Read(kTuneSpec));
  spec["objective"]["constraints"] = {"convergence_time <= 5e-324"};
  spec["budget"] = 2;
  std::ofstream(dir_ / "tiny.json") << spec.dump();
  const Output limit = Petune("tune " + kProblem + " --spec " + (dir_ / "tiny.json").string() +
                              " --out " + out + " --threads 1");
  EXPECT_EQ(limit.out.find("right side must be a number"), std::string::npos) << limit.out;
  EXPECT_EQ(limit.status, 1) << limit.out;  // read, and nothing meets it
}

// Item 20: raw control characters of a path echoed on stdout; a 60 MB
// unknown key echoed into one line of stderr; "best #-1 f = 0" when
// nothing was evaluated.
TEST_F(Hostile, MessagesStayPrintableAndBounded) {
  const fs::path out = dir_ / "a\x1b[31mb";
  const Output r =
      Capture(std::string(PETUNE_EXE) + " " + Tune(out, "--budget 2") + " 2>/dev/null");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.find('\x1b'), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("a\\x1b[31mb/best.json"), std::string::npos) << r.out;
  // A 4 MB unknown key: one line of at most a few kB, naming its size.
  json problem = json::parse(Read(kProblem));
  problem["system"][std::string(4 << 20, 'k')] = 1;
  std::ofstream(dir_ / "big.json") << problem.dump();
  const Output big = Petune("check " + (dir_ / "big.json").string());
  EXPECT_EQ(big.status, 2);
  EXPECT_LT(big.out.size(), 8192u);
  EXPECT_EQ(std::count(big.out.begin(), big.out.end(), '\n'), 1) << big.out.substr(0, 300);
  EXPECT_NE(big.out.find(" bytes]"), std::string::npos) << big.out.substr(0, 300);
  EXPECT_NE(big.out.find("unknown key"), std::string::npos) << big.out.substr(0, 300);
  // Interrupted before its first evaluation was journalled: no "#-1".
  const fs::path slow = dir_ / "slow";
  const pid_t child = Start({"tune", kProblem, "--spec", kTuneSpec, "--out", slow.string(),
                             "--threads", "1", "--set", "horizon=300"},
                            dir_ / "log.txt");
  for (int k = 0; k < 400 && !fs::exists(slow / "run.sqlite"); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  kill(child, SIGINT);
  ASSERT_NE(WaitFor(child, std::chrono::seconds(20)), -1);
  const std::string said = Read(dir_ / "log.txt");
  EXPECT_EQ(said.find("#-1"), std::string::npos) << said;
  if (said.find("after 0 evaluations") != std::string::npos) {  // the case itself
    EXPECT_NE(said.find("no best design yet"), std::string::npos) << said;
    EXPECT_EQ(said.find("messages nan"), std::string::npos) << said;
  }
}

// A journal written before simulation.memory_limit existed (its problem has
// no such key) resumes: the stored problem is read in this version's form,
// where the missing value is the default.
TEST_F(Hostile, AJournalFromBeforeANewParameterResumes) {
  const fs::path out = dir_ / "run";
  ASSERT_EQ(Petune(Tune(out, "--budget 6")).status, 0);
  const std::string edit =
      "python3 -c \"import sqlite3, json, sys; db = sqlite3.connect(sys.argv[1]); "
      "v = json.loads(db.execute(\\\"select value from meta where "
      "key='problem'\\\").fetchone()[0]); "
      "del v['simulation']['memory_limit']; "
      "db.execute('update meta set value=? where key=\\'problem\\'', (json.dumps(v),)); "
      "db.commit()\" " +
      (out / "run.sqlite").string();
  ASSERT_EQ(Capture(edit + " 2>&1").status, 0) << edit;
  const Output resumed = Petune(Tune(out, "--budget 10 --resume --json"));
  EXPECT_EQ(resumed.status, 0) << resumed.out;
  EXPECT_EQ(resumed.out.find("differs"), std::string::npos) << resumed.out;
  // A real difference is still one.
  const Output other = Petune(Tune(out, "--budget 12 --resume --set memory_limit=1e9"));
  EXPECT_EQ(other.status, 2) << other.out;
  EXPECT_NE(other.out.find("the journal's problem differs"), std::string::npos) << other.out;
}

// Item 17: `generate ring -N 100000` wrote a 101 MB file that every command
// refused (the read cap was 64 MiB). What petune writes, it reads back.
TEST_F(Hostile, LargeNetworksReadBackWhatTheyWrite) {
  const fs::path ring = dir_ / "ring.json";
  const Output generated = Petune("generate ring -N 70000 -o " + ring.string());
  ASSERT_EQ(generated.status, 0) << generated.out;
  ASSERT_GT(fs::file_size(ring), std::uintmax_t{64} << 20);  // above the old cap
  const Output check = Petune("check " + ring.string());
  EXPECT_NE(check.status, 2) << check.out.substr(0, 400);  // read (the verdict is its own)
  EXPECT_EQ(check.out.find("larger than"), std::string::npos) << check.out.substr(0, 400);
  EXPECT_NE(check.out.find("Verdict"), std::string::npos) << check.out.substr(0, 400);
}

// Item 12: out of memory while reading a large file aborted (SIGABRT under
// ulimit -v, from inside the JSON library). Now, at any limit, the file is
// read or refused in words (exit 1, what ran out), never a crash.
TEST_F(Hostile, OutOfMemoryWhileReadingIsAnErrorNotACrash) {
  const fs::path ring = dir_ / "ring.json";
  ASSERT_EQ(Petune("generate ring -N 20000 -o " + ring.string()).status, 0);
  int refused = 0;
  for (const int kilobytes : {200000, 260000, 320000, 400000, 600000}) {
    const Output r = Capture("ulimit -v " + std::to_string(kilobytes) + "; " +
                             std::string(PETUNE_EXE) + " check " + ring.string() + " 2>&1");
    ASSERT_NE(r.status, -1) << kilobytes << " kB: killed by a signal: " << r.out.substr(0, 300);
    EXPECT_NE(r.status, 134) << kilobytes << " kB: " << r.out.substr(0, 300);
    EXPECT_EQ(r.out.find("terminate called"), std::string::npos) << r.out.substr(0, 300);
    if (r.status == 1 && r.out.find("Verdict") == std::string::npos) {
      ++refused;
      EXPECT_TRUE(r.out.find("ulimit -v") != std::string::npos ||
                  r.out.find("out of memory") != std::string::npos)
          << kilobytes << " kB: " << r.out.substr(0, 300);
    }
  }
  EXPECT_GT(refused, 0) << "no limit was tight enough to test the refusal";
}

// Item 22: SIGINT while `simulate --out` wrote its outputs killed petune
// (exit 130, no message). Now the outputs are finished first, identical to
// an uninterrupted run's, and petune says so (exit 1).
TEST_F(Hostile, SignalWhileWritingFinishesTheOutputsFirst) {
  const fs::path whole = dir_ / "whole";
  ASSERT_EQ(Capture(std::string(PETUNE_EXE) + " simulate " + kProblem +
                    " --set horizon=1000 --out " + whole.string() + " >/dev/null 2>&1")
                .status,
            0);
  const fs::path out = dir_ / "out";
  const pid_t child =
      Start({"simulate", kProblem, "--set", "horizon=1000", "--out", out.string()}, dir_ / "log");
  bool writing = false;
  for (int k = 0; k < 5000 && !writing; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(out, ec))
      writing = writing || e.path().filename().string().find(".tmp-") != std::string::npos;
  }
  ASSERT_TRUE(writing) << "the outputs were never seen being written";
  kill(child, SIGINT);
  const int status = WaitFor(child, std::chrono::seconds(30));
  ASSERT_TRUE(WIFEXITED(status)) << "killed by the signal";
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string said = Read(dir_ / "log");
  EXPECT_NE(said.find("interrupted while the outputs were written; they were completed first"),
            std::string::npos)
      << said.substr(said.size() > 400 ? said.size() - 400 : 0);
  for (const char* file : {"trajectories.csv", "events.csv", "summary.json", "problem.json"})
    EXPECT_EQ(Read(out / file), Read(whole / file)) << file;
  for (const fs::directory_entry& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

}  // namespace
