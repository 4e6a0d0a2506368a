// What a new user hits (issue 27), end to end: output that reads right on
// the cases the issue names. Each test names its item of the issue.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "capture.hpp"

namespace {

using nlohmann::json;

const std::string kProblem = std::string(PETUNE_SOURCE_DIR) + "/examples/paper/problem.json";

// The words of the first line of `text` that starts with `label`.
std::vector<std::string> RowWords(const std::string& text, const std::string& label) {
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind(label, 0) != 0) continue;
    std::istringstream words(line.substr(label.size()));
    std::vector<std::string> out;
    for (std::string w; words >> w;) out.push_back(w);
    return out;
  }
  return {};
}

// Item 6: with counts of seven digits (horizon 20 000 s) the table's columns
// ran together ("PETM-A broadcasts 823093142857814285781307931"). Every
// count must stand alone and equal the JSON's.
TEST(NewUser, SimulateTableKeepsLargeCountsApart) {
  const std::string args = " simulate " + kProblem + " --set horizon=20000";
  const Output table = Capture(std::string(PETUNE_EXE) + args + " 2>/dev/null");
  const Output as_json = Capture(std::string(PETUNE_EXE) + args + " --json 2>/dev/null");
  ASSERT_EQ(table.status, 0) << table.out;
  ASSERT_EQ(as_json.status, 0);
  const json events = json::parse(as_json.out)["events"];
  const std::vector<std::pair<std::string, std::string>> rows = {{"PETM-A broadcasts", "petm_a"},
                                                                 {"PETM-B (sensor)", "petm_b"}};
  for (const auto& [label, key] : rows) {
    const std::vector<std::string> words = RowWords(table.out, label);
    ASSERT_EQ(words.size(), events[key].size() + 1) << label << " in:\n" << table.out;
    long long total = 0;
    for (std::size_t i = 0; i < events[key].size(); ++i) {
      EXPECT_EQ(words[i], std::to_string(events[key][i].get<long long>())) << label;
      total += events[key][i].get<long long>();
    }
    EXPECT_EQ(words.back(), std::to_string(total)) << label;
  }
  // At least one count needs the wider columns (the case itself).
  EXPECT_GE(events["petm_a"][1].get<long long>(), 1000000);
}

// Item 6: "wrote {...}" left out units.json (and outputs.json): the line
// names exactly the files the command leaves in its directory.
TEST(NewUser, WroteLineNamesEveryFileWritten) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("petune_new_user_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const std::string spec = std::string(PETUNE_SOURCE_DIR) + "/examples/paper/";
  const std::vector<std::pair<std::string, std::string>> commands = {
      {"simulate", "simulate " + kProblem + " --out " + (dir / "simulate").string()},
      {"tune", "tune " + kProblem + " --spec " + spec + "tune.json --budget 3 --threads 1 --out " +
                   (dir / "tune").string()},
      {"pareto", "pareto " + kProblem + " --spec " + spec +
                     "pareto.json --budget 8 --threads 1 --out " + (dir / "pareto").string()}};
  for (const auto& [name, args] : commands) {
    const Output r = Capture(std::string(PETUNE_EXE) + " " + args + " 2>/dev/null");
    ASSERT_NE(r.status, 2) << r.out;
    const std::size_t at = r.out.find("wrote ");
    ASSERT_NE(at, std::string::npos) << r.out;
    std::string line = r.out.substr(at + 6, r.out.find('\n', at) - at - 6);
    // "D/{a, b}" or "D/a, b, c": the names after the directory.
    const std::string prefix = (dir / name).string() + "/";
    ASSERT_EQ(line.rfind(prefix, 0), 0u) << line;
    line = line.substr(prefix.size());
    std::set<std::string> named;
    for (char& c : line)
      if (c == '{' || c == '}' || c == ',') c = ' ';
    std::istringstream words(line);
    for (std::string w; words >> w;) named.insert(w);
    std::set<std::string> present;
    for (const fs::directory_entry& e : fs::directory_iterator(dir / name)) {
      const std::string file = e.path().filename().string();
      if (file[0] == '.' || file == "run.sqlite-wal" || file == "run.sqlite-shm") continue;
      present.insert(file);
    }
    EXPECT_EQ(named, present) << name << ": " << r.out;
  }
  fs::remove_all(dir);
}

// Item 6: numbers in messages as people write them ("state exceeded
// 100000000.000000 … at t = 1.000000 s" before), and the reference rule of
// a spec's reference said in words ("reference point (spec
// (pareto.reference))" before).
TEST(NewUser, MessagesWriteNumbersAndRulesPlainly) {
  const Output diverged = Capture(std::string(PETUNE_EXE) + " simulate " + kProblem +
                                  " --set max_step=0.5 --set T=1 --set Ts=1 2>&1");
  EXPECT_NE(diverged.out.find("state exceeded 1e+08 (or became non-finite) at t = 1 s"),
            std::string::npos)
      << diverged.out;
  EXPECT_EQ(diverged.out.find(".000000"), std::string::npos) << diverged.out;
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("petune_new_user_ref_" + std::to_string(getpid())))
          .string();
  const Output pareto = Capture(std::string(PETUNE_EXE) + " pareto " + kProblem + " --spec " +
                                PETUNE_SOURCE_DIR + "/examples/paper/pareto.json --budget 8 " +
                                "--threads 1 --out " + dir + " 2>/dev/null");
  std::filesystem::remove_all(dir);
  EXPECT_NE(pareto.out.find("reference point (pareto.reference in the spec): 400 10"),
            std::string::npos)
      << pareto.out;
}

// Item 4: `check` certified designs that `simulate` then reported diverged
// (an RK4 step too large for the fastest mode). `check` now warns with the
// step simulate would need, and that step makes the simulation complete.
TEST(NewUser, CheckWarnsOfAStepSimulateWouldDivergeAt) {
  const std::string stiff = kProblem + " --set kappa=300";
  const Output check = Capture(std::string(PETUNE_EXE) + " check " + stiff + " 2>&1");
  const Output check_json = Capture(std::string(PETUNE_EXE) + " check " + stiff + " --json");
  const Output simulate =
      Capture(std::string(PETUNE_EXE) + " simulate " + stiff + " --json 2>/dev/null");
  ASSERT_EQ(json::parse(simulate.out)["status"], "diverged") << simulate.out;
  EXPECT_NE(check.out.find("Numerics\n  warning: the RK4 step 0.01 s is too large"),
            std::string::npos)
      << check.out;
  const json warning = json::parse(check_json.out)["step_warning"];
  ASSERT_TRUE(warning.is_string()) << check_json.out;
  // The suggestion it makes is one simulate completes with.
  const std::string text = warning.get<std::string>();
  const std::size_t at = text.find("--set max_step=");
  ASSERT_NE(at, std::string::npos) << text;
  const std::string step = text.substr(at + 15, text.find(')', at) - at - 15);
  const Output fixed = Capture(std::string(PETUNE_EXE) + " simulate " + stiff +
                               " --set max_step=" + step + " --json 2>/dev/null");
  EXPECT_NE(json::parse(fixed.out)["status"], "diverged") << step;
  // The paper's own design: no warning.
  const Output paper = Capture(std::string(PETUNE_EXE) + " check " + kProblem + " --json");
  EXPECT_TRUE(json::parse(paper.out)["step_warning"].is_null());
}

// Item 6: `design` on a file without gains printed "Ts_max - -> 0.23 s".
TEST(NewUser, DesignWithoutStartingGainsSaysSo) {
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("petune_new_user_gains_" + std::to_string(getpid())))
                              .string();
  std::filesystem::create_directories(dir);
  const Output generated = Capture(std::string(PETUNE_EXE) + " generate chain -N 2 --plant " +
                                   "third-order 2>/dev/null");
  ASSERT_EQ(generated.status, 0);
  json problem = json::parse(generated.out);
  for (json& follower : problem["design"]["followers"]) {
    follower.erase("K");
    follower.erase("L");
  }
  const std::string file = dir + "/nogains.json";
  std::ofstream(file) << problem.dump();
  const Output design = Capture(std::string(PETUNE_EXE) + " design " + file + " 2>&1");
  std::filesystem::remove_all(dir);
  ASSERT_EQ(design.status, 0) << design.out;
  EXPECT_EQ(design.out.find("Ts_max - "), std::string::npos) << design.out;
  EXPECT_NE(design.out.find("follower 1: Ts_max "), std::string::npos) << design.out;
  EXPECT_NE(design.out.find("s (no starting gains to compare), Ts = "), std::string::npos)
      << design.out;
}

// Item 6: the robustness summary read "2.439 % converged, 41 certified":
// now "K of N converged (…%), C of N certified (…)", K counted here from
// scenarios.csv's own status column.
TEST(NewUser, RobustnessSummaryCountsOfHowMany) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("petune_new_user_rob_" + std::to_string(getpid())))
          .string();
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/sc.json") << R"({"scenarios": {"count": 10, "seed": 1, "x0_spread": 0.5}})";
  // A 5 s horizon: some scenarios converge in it, some do not.
  const Output r =
      Capture(std::string(PETUNE_EXE) + " robustness " + kProblem + " --scenarios " + dir +
              "/sc.json --threads 1 --set horizon=5 --out " + dir + "/out 2>/dev/null");
  std::ifstream csv(dir + "/out/scenarios.csv");
  std::string line;
  std::getline(csv, line);
  int rows = 0, ok = 0;
  while (std::getline(csv, line)) {
    ++rows;
    const std::size_t first = line.find(',');
    ok += line.compare(first + 1, 3, "ok,") == 0 ? 1 : 0;
  }
  std::filesystem::remove_all(dir);
  ASSERT_EQ(rows, 11) << r.out;  // 10 and the nominal one
  ASSERT_GT(ok, 0);
  ASSERT_LT(ok, rows) << "every scenario converged: a weak test";
  const std::string expected = "11 scenarios: " + std::to_string(ok) + " of 11 converged (";
  EXPECT_NE(r.out.find(expected), std::string::npos) << expected << " not in:\n" << r.out;
  EXPECT_NE(r.out.find(" of 11 certified (the paper's bounds hold for the scenario's own plant)"),
            std::string::npos)
      << r.out;
}

// A fresh temporary directory for one test (removed by the caller).
std::string TempDir(const std::string& tag) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("petune_new_user_" + tag + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

// The paper's tune spec with one constraint and method.
std::string WriteTuneSpec(const std::string& file, const std::string& constraint,
                          const std::string& method) {
  json spec =
      json::parse(std::ifstream(std::string(PETUNE_SOURCE_DIR) + "/examples/paper/tune.json"));
  spec["objective"]["constraints"] = json::array({constraint});
  spec["method"] = {{"name", method}};
  std::ofstream(file) << spec.dump();
  return file;
}

// Item 2: sbplx ending infeasible said only "tune infeasible"; cmaes solves
// the same problem. The run now says what its evaluations were (counted
// here from history.csv) and what to try, in stdout, report.md and
// summary.json, and what it suggests does find a feasible design.
TEST(NewUser, InfeasibleTuneSaysWhatHappenedAndWhatToTry) {
  const std::string dir = TempDir("hint");
  // The paper's design converges in 4.58 s; 3.5 s within a 6 s horizon is
  // out of sbplx's reach from there in 300 evaluations.
  const std::string args =
      " tune " + kProblem + " --set horizon=6 --budget 300 --threads 2 --spec ";
  const std::string sbplx = WriteTuneSpec(dir + "/sbplx.json", "convergence_time <= 3.5", "sbplx");
  const Output r =
      Capture(std::string(PETUNE_EXE) + args + sbplx + " --out " + dir + "/sbplx 2>/dev/null");
  ASSERT_EQ(r.status, 1) << r.out;
  std::map<std::string, int> statuses;
  {
    std::ifstream csv(dir + "/sbplx/history.csv");
    std::string line;
    std::getline(csv, line);
    while (std::getline(csv, line)) {
      const std::size_t a = line.find(',');
      ++statuses[line.substr(a + 1, line.find(',', a + 1) - a - 1)];
    }
  }
  ASSERT_GT(statuses["ok"], 0);
  const std::size_t at = r.out.find("hint: none of the 300 evaluations met every constraint: ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const std::string hint = r.out.substr(at + 6, r.out.find('\n', at) - at - 6);
  EXPECT_NE(hint.find(std::to_string(statuses["ok"]) + " converged but missed a constraint"),
            std::string::npos)
      << hint;
  EXPECT_NE(hint.find("against the limit 3.5 s (the starting design: 4.58"), std::string::npos)
      << hint;
  EXPECT_NE(hint.find("\"method\": \"cmaes\""), std::string::npos) << hint;
  EXPECT_NE(hint.find("--resume --budget 600"), std::string::npos) << hint;
  const json summary = json::parse(std::ifstream(dir + "/sbplx/summary.json"));
  EXPECT_EQ(summary["hint"], hint);
  std::stringstream report;
  report << std::ifstream(dir + "/sbplx/report.md").rdbuf();
  EXPECT_NE(report.str().find("**No feasible design.** None of the 300 evaluations"),
            std::string::npos);
  // The suggestion holds: cmaes, same problem and budget, is feasible and
  // has no hint.
  const std::string cmaes = WriteTuneSpec(dir + "/cmaes.json", "convergence_time <= 3.5", "cmaes");
  const Output c =
      Capture(std::string(PETUNE_EXE) + args + cmaes + " --out " + dir + "/cmaes 2>/dev/null");
  EXPECT_EQ(c.status, 0) << c.out;
  EXPECT_EQ(c.out.find("hint:"), std::string::npos) << c.out;
  EXPECT_TRUE(json::parse(std::ifstream(dir + "/cmaes/summary.json"))["hint"].is_null());
  std::filesystem::remove_all(dir);
}

// The sum of one channel's triggers in `simulate --json`.
long long ChannelTotal(const json& simulated, const std::string& key) {
  long long total = 0;
  for (const json& n : simulated["events"][key]) total += n.get<long long>();
  return total;
}

// Item 4: on a ring, thresholds that decay faster than the network's
// estimation can follow (γ = 1 against μ min Re λ(H) ≈ 0.36) cost thousands
// of broadcasts, and `check` certified it without a word. It now warns in
// its text and --json, `simulate` too, and the γ it suggests brings PETM-A
// down by more than an order of magnitude, without a warning.
TEST(NewUser, CheckWarnsOfThresholdsDecayingFasterThanTheObserver) {
  const std::string dir = TempDir("decay");
  const std::string ring = dir + "/ring.json";
  ASSERT_EQ(
      Capture(std::string(PETUNE_EXE) + " generate ring -N 6 -o " + ring + " 2>/dev/null").status,
      0);
  const Output check = Capture(std::string(PETUNE_EXE) + " check " + ring + " 2>&1");
  EXPECT_EQ(check.status, 0) << check.out;  // certified all the same
  EXPECT_NE(check.out.find("\nWarnings\n  warning: PETM-A: gamma_S = 1 1/s (every follower)"),
            std::string::npos)
      << check.out;
  const json warnings =
      json::parse(Capture(std::string(PETUNE_EXE) + " check " + ring + " --json").out)["warnings"];
  ASSERT_EQ(warnings.size(), 2u) << warnings;  // gamma_S and gamma_v
  const std::string text = warnings[0].get<std::string>();
  const std::size_t at = text.find("--set gamma_S=");
  ASSERT_NE(at, std::string::npos) << text;
  const std::string gamma = text.substr(at + 14, text.find(')', at) - at - 14);
  const json fast = json::parse(
      Capture(std::string(PETUNE_EXE) + " simulate " + ring + " --json 2>/dev/null").out);
  EXPECT_EQ(fast["warnings"].size(), 2u) << fast["warnings"];
  const std::string slow_args = " --set gamma_S=" + gamma + " --set gamma_v=" + gamma;
  const json slow = json::parse(
      Capture(std::string(PETUNE_EXE) + " simulate " + ring + slow_args + " --json 2>/dev/null")
          .out);
  EXPECT_LT(10 * ChannelTotal(slow, "petm_a"), ChannelTotal(fast, "petm_a"))
      << ChannelTotal(slow, "petm_a") << " against " << ChannelTotal(fast, "petm_a");
  EXPECT_TRUE(slow["warnings"].empty()) << slow["warnings"];
  const json fixed =
      json::parse(Capture(std::string(PETUNE_EXE) + " check " + ring + slow_args + " --json").out);
  EXPECT_TRUE(fixed["warnings"].empty()) << fixed["warnings"];
  std::filesystem::remove_all(dir);
}

// The lines of `text` that start with `prefix`, without it.
std::vector<std::string> LinesAfter(const std::string& text, const std::string& prefix) {
  std::vector<std::string> out;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind(prefix, 0) == 0) out.push_back(line.substr(prefix.size()));
  return out;
}

// Item 3: the paper's tune spec at 600 evaluations gives follower 4 (no
// receivers) a γ_S of 2.5 and thresholds below round-off late in the run:
// `simulate best.json` warned, tune's report.md, summary.json and `petune
// plot` said nothing, nor that minimising messages let follower 4
// broadcast for free. Each now says what simulate says, and the free
// broadcasts with the numbers of the run's own metrics.
TEST(NewUser, TunedDesignsWarnWhereTheUserLooks) {
  const std::string dir = TempDir("warn");
  const Output tune = Capture(std::string(PETUNE_EXE) + " tune " + kProblem + " --spec " +
                              PETUNE_SOURCE_DIR + "/examples/paper/tune.json --budget 600 " +
                              "--threads 2 --out " + dir + "/tune 2>&1");
  ASSERT_EQ(tune.status, 0) << tune.out;
  const Output simulate =
      Capture(std::string(PETUNE_EXE) + " simulate " + dir + "/tune/best.json 2>&1 >/dev/null");
  const std::vector<std::string> simulated = LinesAfter(simulate.out, "petune: warning: ");
  ASSERT_FALSE(simulated.empty()) << "the case itself: simulate warns";
  bool round_off = false;
  for (const std::string& w : simulated)
    round_off = round_off || (w.find("below the round-off level") != std::string::npos &&
                              w.find("iota_S_bar / iota_v_bar") != std::string::npos);
  EXPECT_TRUE(round_off) << simulate.out;
  const json summary = json::parse(std::ifstream(dir + "/tune/summary.json"));
  std::vector<std::string> listed = summary["warnings"].get<std::vector<std::string>>();
  // simulate's warnings first, then the objective's.
  ASSERT_EQ(listed.size(), simulated.size() + 1) << summary["warnings"];
  EXPECT_EQ(std::vector<std::string>(listed.begin(), listed.end() - 1), simulated);
  const json& start = summary["baseline_metrics"];
  const json& best = summary["best_metrics"];
  ASSERT_GT(best["events_a.4"].get<double>(), start["events_a.4"].get<double>());
  const auto count = [](const json& v) { return std::to_string(v.get<long long>()); };
  EXPECT_EQ(listed.back(),
            "follower 4 has no receivers: its PETM-A broadcasts cost no message, "
            "so minimising messages let them rise (" +
                count(start["events_a.4"]) + " -> " + count(best["events_a.4"]) +
                " broadcasts; events_total " + count(start["events_total"]) + " -> " +
                count(best["events_total"]) +
                "); to count them, minimise events_total or add the constraint "
                "\"events_a.4 <= " +
                count(start["events_a.4"]) + "\"");
  EXPECT_EQ(LinesAfter(tune.out, "petune: warning: best design: "), listed);
  std::stringstream report;
  report << std::ifstream(dir + "/tune/report.md").rdbuf();
  const std::size_t section = report.str().find("## Warnings about the best design");
  ASSERT_NE(section, std::string::npos);
  const std::string warnings =
      report.str().substr(section, report.str().find("\n## ", section + 1) - section);
  EXPECT_EQ(LinesAfter(warnings, "- "), listed);
  // report.html lists the objective's note too (the round-off ones come from
  // its own simulation of best.json).
  std::stringstream page;
  page << std::ifstream(dir + "/tune/report.html").rdbuf();
  EXPECT_NE(page.str().find("the tuned design: follower 4 has no receivers: its PETM-A broadcasts "
                            "cost no message"),
            std::string::npos);
  // plot simulates best.json for its figures: the same warnings, labelled.
  const Output plot = Capture(std::string(PETUNE_EXE) + " plot " + dir + "/tune 2>&1 >/dev/null");
  EXPECT_EQ(LinesAfter(plot.out, "petune: warning: best: "), simulated) << plot.out;
  std::filesystem::remove_all(dir);
}

// Item 5: `T >= 0.005` got "unknown metric 'T'"; a period and a gain's norm
// are what embedded users bound. The paper's start (T = 0.01 s) violates
// T >= 0.015; the tuned design meets both bounds, as read here from
// best.json itself, and history.csv keeps the values it was held to.
TEST(NewUser, ConstraintsOnDesignQuantities) {
  const std::string dir = TempDir("quantities");
  json spec =
      json::parse(std::ifstream(std::string(PETUNE_SOURCE_DIR) + "/examples/paper/tune.json"));
  spec["objective"]["constraints"] = {"convergence_time <= baseline", "T >= 0.015", "K_norm <= 8"};
  std::ofstream(dir + "/spec.json") << spec.dump();
  const Output r = Capture(std::string(PETUNE_EXE) + " tune " + kProblem + " --spec " + dir +
                           "/spec.json --budget 400 --threads 2 --out " + dir + "/out 2>&1");
  ASSERT_EQ(r.status, 0) << r.out;
  const json best = json::parse(std::ifstream(dir + "/out/best.json"));
  EXPECT_GE(best["design"]["T"].get<double>(), 0.015);
  for (const json& f : best["design"]["followers"]) {
    const json& K = f["K"][0];  // 1 x 2: ‖K‖₂ is the row's length
    EXPECT_LE(std::hypot(K[0].get<double>(), K[1].get<double>()), 8.0) << f;
  }
  std::ifstream csv(dir + "/out/history.csv");
  std::string header, start;
  std::getline(csv, header);
  std::getline(csv, start);
  std::vector<std::string> names, values;
  for (std::istringstream h(header); std::getline(h, header, ',');) names.push_back(header);
  for (std::istringstream v(start); std::getline(v, start, ',');) values.push_back(start);
  const auto column = [&](const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? std::string("absent") : values[it - names.begin()];
  };
  EXPECT_EQ(std::stod(column("T")), 0.01);                                   // the start's
  EXPECT_NEAR(std::stod(column("max(K_norm)")), 5 * std::sqrt(2.0), 1e-12);  // K = [-5 -5]
  EXPECT_GT(std::stod(column("g1")), 0.0);  // the start violates T >= 0.015
  // A design parameter that is not a design quantity says where to bound it.
  spec["objective"]["constraints"] = {"mu1 <= 3"};
  std::ofstream(dir + "/mu.json") << spec.dump();
  const Output mu = Capture(std::string(PETUNE_EXE) + " tune " + kProblem + " --spec " + dir +
                            "/mu.json --out " + dir + "/mu 2>&1");
  EXPECT_EQ(mu.status, 2);
  EXPECT_NE(mu.out.find("'mu1' is a design parameter, not a metric: bound it by the lower and "
                        "upper of its entry in parameters"),
            std::string::npos)
      << mu.out;
  std::filesystem::remove_all(dir);
}

// The numbers of the first "set NAME [a:b]" line of a gnuplot script.
std::pair<double, double> ScriptRange(const std::string& script, const std::string& name) {
  const std::size_t at = script.find("set " + name + " [");
  if (at == std::string::npos) return {NAN, NAN};
  const std::size_t open = script.find('[', at), colon = script.find(':', open);
  return {std::stod(script.substr(open + 1, colon - open - 1)),
          std::stod(script.substr(colon + 1))};
}

// Item 6: the front's axes included a far starting design (x 0–13 000 for a
// front at 368–1293), squashing the front; the hypervolume had no mark where
// the tied stage ends. A start of ~11 600 messages (thresholds near zero)
// against a front below 2000 (the spec's reference): the frame now holds
// the front, the start is marked on its edge with its value, and each
// stage of front.json begins at a marked line.
TEST(NewUser, FrontFigureKeepsTheFrontReadableAndMarksTheStages) {
  const std::string dir = TempDir("front");
  json spec =
      json::parse(std::ifstream(std::string(PETUNE_SOURCE_DIR) + "/examples/paper/pareto.json"));
  spec["pareto"]["reference"] = {2000, 10};
  std::ofstream(dir + "/spec.json") << spec.dump();
  const std::string start =
      " --set iota_S=0.002 --set iota_v=0.002 --set iota_psi=0.002 "
      "--set T=0.005 --set Ts=0.005";
  const Output r = Capture(std::string(PETUNE_EXE) + " pareto " + kProblem + start + " --spec " +
                           dir + "/spec.json --budget 400 --threads 2 --out " + dir + "/p 2>&1");
  ASSERT_EQ(r.status, 0) << r.out;
  const Output plot = Capture(std::string(PETUNE_EXE) + " plot " + dir + "/p --pick none 2>&1");
  ASSERT_EQ(plot.status, 0) << plot.out;
  const json front = json::parse(std::ifstream(dir + "/p/front.json"));
  double low = INFINITY, high = -INFINITY;
  for (const json& p : front["points"]) {
    low = std::min(low, p["objectives"]["messages"].get<double>());
    high = std::max(high, p["objectives"]["messages"].get<double>());
  }
  const double start_x = front["baseline"]["objectives"][0].get<double>();
  ASSERT_GT(start_x, 3 * high) << "the case itself: a far start";
  std::stringstream gp;
  gp << std::ifstream(dir + "/p/figures/front.gp").rdbuf();
  const auto [x0, x1] = ScriptRange(gp.str(), "xrange");
  EXPECT_LE(x0, low);
  EXPECT_GE(x1, high);
  EXPECT_LT(x1, start_x);                // the start is not in the frame…
  EXPECT_GE(3 * (high - low), x1 - x0);  // …so the front fills a third of it at least
  char value[32];
  std::snprintf(value, sizeof value, "%.6g", start_x);
  EXPECT_NE(gp.str().find("start beyond the frame: messages " + std::string(value)),
            std::string::npos)
      << gp.str();
  std::stringstream hv;
  hv << std::ifstream(dir + "/p/figures/hypervolume.gp").rdbuf();
  ASSERT_GE(front["stages"].size(), 2u);
  for (const json& st : front["stages"]) {
    const std::string first = std::to_string(st["first"].get<long long>());
    std::ostringstream line, label;
    line << " from " << first << ", graph 0 to " << first << ", graph 1";
    label << "'" << st["name"].get<std::string>() << "' at " << first << ", graph";
    if (st["first"] != 0) {
      EXPECT_NE(hv.str().find(line.str()), std::string::npos) << st << "\n" << hv.str();
    }
    EXPECT_NE(hv.str().find(label.str()), std::string::npos) << st;
  }
  std::filesystem::remove_all(dir);
}

// Item 6: in a file without K and L, a follower of the paper's plant got
// the paper's K = [-5 -5] from the parser and started there silently while
// the others started mid-box. Now every follower the spec's K_poles and
// L_poles cover starts from them, each with its note, and the starting
// problem (summary.json) has one K for the paper's plants.
TEST(NewUser, GainsLeftOutStartFromTheSpecForEveryFollower) {
  const std::string dir = TempDir("gains");
  json problem = json::parse(std::ifstream(kProblem));
  problem["design"]["followers"].erase("K");
  problem["design"]["followers"].erase("L");
  problem["system"]["followers"][1]["A"] = {{0, 1}, {0, -0.77}};  // not one of the paper's
  std::ofstream(dir + "/mix.json") << problem.dump();
  std::ofstream(dir + "/spec.json") << R"({"parameters": [
      {"name": "K_poles", "lower": -6, "upper": -1, "per_follower": true},
      {"name": "L_poles", "lower": -8, "upper": -2, "per_follower": true}],
    "objective": {"minimize": "messages"}, "method": "sbplx", "budget": 1})";
  const Output r = Capture(std::string(PETUNE_EXE) + " tune " + dir + "/mix.json --spec " + dir +
                           "/spec.json --threads 1 --out " + dir + "/out 2>&1");
  ASSERT_EQ(r.status, 0) << r.out;
  for (int i = 0; i < 4; ++i)
    for (const char* gain : {"K", "L"}) {
      const std::string note = "petune: note: design.followers[" + std::to_string(i) + "]." + gain +
                               " (follower " + std::to_string(i + 1) +
                               ") is not in the problem file: the search starts from";
      EXPECT_NE(r.out.find(note), std::string::npos) << note << "\nin:\n" << r.out;
    }
  const json start = json::parse(std::ifstream(dir + "/out/summary.json"))["problem"];
  const json& followers = start["design"]["followers"];
  // The paper's plants (followers 1, 3, 4) start from the spec's poles too,
  // not from the paper's K = [-5 -5].
  for (int i : {0, 2, 3}) EXPECT_NE(followers[i]["K"], json::parse("[[-5, -5]]")) << i + 1;
  // A design the file gives keeps it: with K in the file, no note for K.
  problem["design"]["followers"]["K"] = {{-5, -5}};
  problem["system"]["followers"][1]["A"] = {{0, 1}, {0, -0.4}};
  std::ofstream(dir + "/given.json") << problem.dump();
  const Output g = Capture(std::string(PETUNE_EXE) + " tune " + dir + "/given.json --spec " + dir +
                           "/spec.json --threads 1 --out " + dir + "/given 2>&1");
  EXPECT_EQ(g.out.find("].K (follower"), std::string::npos) << g.out;
  std::filesystem::remove_all(dir);
}

// Item 6: "max_i |e_i| not below 0.020000 at the horizon" (std::to_string)
// in a failing start's message.
TEST(NewUser, NotConvergedReasonWritesItsNumbersPlainly) {
  const Output r =
      Capture(std::string(PETUNE_EXE) + " tune " + kProblem + " --set horizon=2 --spec " +
              PETUNE_SOURCE_DIR + "/examples/paper/tune.json --budget 1 --out " +
              TempDir("reason") + "/out 2>&1");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("(not_converged: max_i |e_i| not below 0.02 at the 2 s horizon)"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("0.020000"), std::string::npos) << r.out;
}

// Item 4, "where designs are reported": `petune design` on the paper's
// example lowers μ to 0.8 at γ = 1, which is above μ min Re λ(H) = 0.8 —
// the designed design's 630 messages against the start's 173 came without
// a word. It now warns (stderr and --json), and the γ it names cuts PETM-A.
TEST(NewUser, DesignWarnsOfItsDesignedDesign) {
  const std::string dir = TempDir("design");
  const std::string args = " design " + kProblem + " --spec " + PETUNE_SOURCE_DIR +
                           "/examples/paper/design.json --out " + dir + "/designed.json";
  const Output text = Capture(std::string(PETUNE_EXE) + args + " 2>&1");
  ASSERT_EQ(text.status, 0) << text.out;
  EXPECT_NE(text.out.find("petune: warning: designed design: PETM-A: gamma_S = 1 1/s"),
            std::string::npos)
      << text.out;
  const json j = json::parse(Capture(std::string(PETUNE_EXE) + args + " --json").out);
  ASSERT_EQ(j["warnings"].size(), 2u) << j["warnings"];
  const std::string w = j["warnings"][0].get<std::string>();
  const std::size_t at = w.find("--set gamma_S=");
  ASSERT_NE(at, std::string::npos) << w;
  const std::string gamma = w.substr(at + 14, w.find(')', at) - at - 14);
  const auto petm_a = [&](const std::string& set) {
    return ChannelTotal(json::parse(Capture(std::string(PETUNE_EXE) + " simulate " + dir +
                                            "/designed.json" + set + " --json 2>/dev/null")
                                        .out),
                        "petm_a");
  };
  EXPECT_LT(petm_a(" --set gamma_S=" + gamma + " --set gamma_v=" + gamma), petm_a(""));
  std::filesystem::remove_all(dir);
}

}  // namespace
