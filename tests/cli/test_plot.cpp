// End-to-end: `petune plot` on simulate, tune and pareto output directories
// (one file: the cases share the runs they draw, made once per suite).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "capture.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kExample = std::string(PETUNE_SOURCE_DIR) + "/examples/paper/problem.json";
const std::array<const char*, 5> kFigures = {"outputs", "errors", "events", "inter_event",
                                             "inputs"};

Output RunShell(const std::string& command) { return Capture(command + " 2>&1"); }

Output Petune(const std::string& args) { return RunShell(std::string(PETUNE_EXE) + " " + args); }

bool GnuplotAvailable() { return RunShell("command -v gnuplot").status == 0; }

bool IsPng(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::array<char, 8> signature{};
  in.read(signature.data(), signature.size());
  return in && std::string(signature.data(), 8) == "\x89PNG\r\n\x1a\n";
}

// One simulation (PETM-C on, so every channel has events) shared by the tests.
class Plot : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("petune_test_plot_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    const Output o = Petune("simulate " + kExample +
                            " --set petm_c=true --set iota_omega_bar=0.001 --set horizon=6 --out " +
                            (*dir_ / "sim").string());
    ASSERT_EQ(o.status, 0) << o.out;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path* dir_;
};

fs::path* Plot::dir_ = nullptr;

TEST_F(Plot, DrawsEveryFigureAsPngWithItsScript) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not on PATH";
  const fs::path sim = *dir_ / "sim";
  const Output o = Petune("plot " + sim.string());
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_EQ(o.out.find("gnuplot ("), std::string::npos) << "gnuplot warned: " << o.out;
  for (const char* figure : kFigures) {
    const fs::path png = sim / "figures" / (std::string(figure) + ".png");
    ASSERT_TRUE(fs::is_regular_file(png)) << png;
    EXPECT_TRUE(IsPng(png)) << png;
    EXPECT_GT(fs::file_size(png), 10000u) << png;
    EXPECT_TRUE(fs::is_regular_file(sim / "figures" / (std::string(figure) + ".gp"))) << figure;
  }
  for (const char* data : {"events_petm_a.csv", "events_petm_b.csv", "events_petm_c.csv"}) {
    EXPECT_TRUE(fs::is_regular_file(sim / "figures" / data)) << data;
  }
}

TEST_F(Plot, SvgIntoOut) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not on PATH";
  const fs::path out = *dir_ / "svg figures";
  const Output o =
      Petune("plot " + (*dir_ / "sim").string() + " --format svg --out '" + out.string() + "'");
  ASSERT_EQ(o.status, 0) << o.out;
  for (const char* figure : kFigures) {
    const fs::path svg = out / (std::string(figure) + ".svg");
    ASSERT_TRUE(fs::is_regular_file(svg)) << svg;
    std::ifstream in(svg);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("<svg"), std::string::npos) << svg;
  }
}

// The cells of a markdown table row ("| a | b |" -> {"a", "b"}).
std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> cells;
  if (line.empty() || line[0] != '|') return cells;
  std::istringstream in(line.substr(1));
  std::string cell;
  while (std::getline(in, cell, '|')) {
    const size_t begin = cell.find_first_not_of(' '), end = cell.find_last_not_of(' ');
    cells.push_back(begin == std::string::npos ? "" : cell.substr(begin, end - begin + 1));
  }
  return cells;
}

nlohmann::json ReadJson(const fs::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

void WriteSpec(const fs::path& file, const std::string& objective, int budget) {
  std::ofstream(file) << R"({"parameters": [
      {"name": "iota_psi", "lower": 0.1, "upper": 10, "scale": "log", "per_follower": true},
      {"name": "gamma_psi", "lower": 0.2, "upper": 3, "scale": "log"},
      {"name": "Ts_fraction", "lower": 0.05, "upper": 0.9}],
    "objective": {"minimize": )"
                      << objective
                      << R"(}, "method": {"name": "random"}, "pareto": {"population": 8},
    "seed": 3, "budget": )"
                      << budget << "}\n";
}

TEST_F(Plot, TuneDirectoryProgressAndTheTunedDesign) {
  const fs::path spec = *dir_ / "tune_spec.json";
  WriteSpec(spec, "\"messages\"", 24);
  const fs::path tune = *dir_ / "tune";
  // stdout only: the progress lines go to stderr.
  Output o = RunShell("(" + std::string(PETUNE_EXE) + " tune " + kExample + " --spec " +
                      spec.string() + " --out " + tune.string() + " --json 2>/dev/null)");
  ASSERT_EQ(o.status, 0) << o.out;
  ASSERT_TRUE(fs::is_regular_file(tune / "summary.json"));
  // --json prints summary.json (without the starting problem) and the directory.
  const nlohmann::json printed = nlohmann::json::parse(o.out);
  EXPECT_EQ(printed["best_metrics"], ReadJson(tune / "summary.json")["best_metrics"]);
  EXPECT_EQ(printed["out"], tune.string());
  EXPECT_FALSE(printed.contains("problem"));
  o = Petune("plot " + tune.string());
  ASSERT_EQ(o.status, 0) << o.out;
  const fs::path best = tune / "figures" / "best";
  // The tuned design was simulated: its counts are those the tune run reported.
  const nlohmann::json simulated = ReadJson(best / "summary.json");
  const nlohmann::json summary = ReadJson(tune / "summary.json");
  EXPECT_EQ(simulated["metrics"]["messages"], summary["best_metrics"]["messages"]);
  EXPECT_EQ(ReadJson(best / "problem.json"), ReadJson(tune / "best.json"));
  // history.csv has 24 evaluations: the derived data has one row per ok evaluation.
  std::ifstream feasible(tune / "figures" / "tune_feasible.csv");
  std::ifstream infeasible(tune / "figures" / "tune_infeasible.csv");
  const auto lines = [](std::ifstream& in) {
    return std::count(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>(), '\n');
  };
  EXPECT_LE(lines(feasible) - 1 + lines(infeasible) - 1, 24);
  if (GnuplotAvailable()) {
    EXPECT_TRUE(IsPng(tune / "figures" / "progress.png"));
    for (const char* figure : kFigures)
      EXPECT_TRUE(IsPng(best / (std::string(figure) + ".png"))) << figure;
  }
  o = Petune("plot " + tune.string() + " --pick knee");
  EXPECT_EQ(o.status, 2) << o.out;

  // report.md's certificate table: T_max (PETM-A's common period) is the
  // network's check, every other row a follower's 1..N.
  std::ifstream report(tune / "report.md");
  std::string line;
  int rows = 0, network_rows = 0;
  while (std::getline(report, line)) {
    const std::vector<std::string> cells = Cells(line);
    if (cells.size() < 3 || (cells[0] != "T_max" && cells[0] != "Ts_max")) continue;
    ++rows;
    if (cells[0] == "T_max") {
      ++network_rows;
      EXPECT_EQ(cells[1].find_first_of("0123456789"), std::string::npos) << line;
    } else {
      EXPECT_GE(std::stoi(cells[1]), 1) << line;
      EXPECT_LE(std::stoi(cells[1]), 4) << line;
    }
  }
  EXPECT_EQ(network_rows, 1);
  EXPECT_EQ(rows, 5);  // T_max and the paper's 4 followers' Ts_max

  // export of a tune directory: best.json itself (with provenance), or a C
  // header that compiles.
  o = Petune("export " + tune.string() + " -o " + (*dir_ / "tuned.json").string());
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_EQ(ReadJson(*dir_ / "tuned.json"), ReadJson(tune / "best.json"));
  const nlohmann::json provenance = ReadJson(*dir_ / "tuned.json.provenance.json");
  EXPECT_EQ(provenance["metrics"]["messages"], summary["best_metrics"]["messages"]);
  EXPECT_EQ(provenance["spec_hash"].get<std::string>().size(), 16u);
  const fs::path header = *dir_ / "tuned.h";
  o = Petune("export " + tune.string() + " --format c-header -o " + header.string());
  ASSERT_EQ(o.status, 0) << o.out;
  o = RunShell("cc -std=c99 -pedantic -fsyntax-only -x c " + header.string());
  EXPECT_EQ(o.status, 0) << o.out;
  o = Petune("export " + tune.string() + " --pick knee");
  EXPECT_EQ(o.status, 2) << o.out;
}

TEST_F(Plot, ParetoDirectoryFrontAndPickedDesigns) {
  const fs::path spec = *dir_ / "pareto_spec.json";
  WriteSpec(spec, "[\"messages\", \"convergence_time\"]", 24);
  const fs::path pareto = *dir_ / "pareto";
  Output o =
      Petune("pareto " + kExample + " --spec " + spec.string() + " --out " + pareto.string());
  ASSERT_EQ(o.status, 0) << o.out;
  o = Petune("plot " + pareto.string() + " --pick knee --pick best:messages");
  ASSERT_EQ(o.status, 0) << o.out;
  const nlohmann::json front = ReadJson(pareto / "front.json");
  for (const auto& [label, pick] :
       {std::pair<const char*, std::string>{"knee", "knee"}, {"best-messages", "best:messages"}}) {
    const fs::path d = pareto / "figures" / label;
    ASSERT_TRUE(fs::is_regular_file(d / "summary.json")) << label << "\n" << o.out;
    // The picked point, found independently: the knee id, or the least messages.
    nlohmann::json point;
    for (const nlohmann::json& p : front["points"]) {
      const bool better = point.is_null() || p["objectives"]["messages"].get<double>() <
                                                 point["objectives"]["messages"].get<double>();
      if (pick == "knee" ? p["id"] == front["knee"] : better) point = p;
    }
    ASSERT_FALSE(point.is_null());
    const nlohmann::json simulated = ReadJson(d / "summary.json")["metrics"];
    EXPECT_EQ(simulated["messages"], point["metrics"]["messages"]) << label;
    EXPECT_EQ(simulated["convergence_time"], point["metrics"]["convergence_time"]) << label;
    if (GnuplotAvailable()) {
      for (const char* figure : kFigures)
        EXPECT_TRUE(IsPng(d / (std::string(figure) + ".png"))) << label << " " << figure;
    }
  }
  if (GnuplotAvailable()) {
    EXPECT_TRUE(IsPng(pareto / "figures" / "front.png"));
    EXPECT_TRUE(IsPng(pareto / "figures" / "hypervolume.png"));
  }
  // --pick none: the front only; a bad pick: exit 2, one line.
  const fs::path only = *dir_ / "front only";
  o = Petune("plot " + pareto.string() + " --pick none --out '" + only.string() + "'");
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_FALSE(fs::exists(only / "knee"));
  o = Petune("plot " + pareto.string() + " --pick 99999");
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_EQ(std::count(o.out.begin(), o.out.end(), '\n'), 1) << o.out;
}

TEST_F(Plot, WithoutGnuplotWritesScriptsAndSucceeds) {
  const fs::path out = *dir_ / "no_gnuplot";
  const Output o = RunShell("env PATH=/nonexistent " + std::string(PETUNE_EXE) + " plot " +
                            (*dir_ / "sim").string() + " --out " + out.string());
  EXPECT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("gnuplot not found"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find(out.string()), std::string::npos) << o.out;
  for (const char* figure : kFigures) {
    EXPECT_TRUE(fs::is_regular_file(out / (std::string(figure) + ".gp"))) << figure;
    EXPECT_FALSE(fs::exists(out / (std::string(figure) + ".png"))) << figure;
  }
  EXPECT_TRUE(fs::is_regular_file(out / "events_petm_a.csv"));
}

TEST_F(Plot, BadDirectoriesExitTwoWithOneLine) {
  Output o = Petune("plot " + (*dir_ / "missing").string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_EQ(std::count(o.out.begin(), o.out.end(), '\n'), 1) << o.out;
  const fs::path empty = *dir_ / "empty";
  fs::create_directories(empty);
  o = Petune("plot " + empty.string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("trajectories.csv"), std::string::npos) << o.out;  // says what is expected
  EXPECT_EQ(std::count(o.out.begin(), o.out.end(), '\n'), 1) << o.out;
  const fs::path pareto = *dir_ / "half_pareto";
  fs::create_directories(pareto);
  std::ofstream(pareto / "front.csv") << "x\n";
  o = Petune("plot " + pareto.string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("not a petune output directory"), std::string::npos) << o.out;
  o = Petune("plot " + (*dir_ / "sim").string() + " --pick knee");
  EXPECT_EQ(o.status, 2) << o.out;
  o = Petune("plot " + (*dir_ / "sim").string() + " --format jpg");
  EXPECT_EQ(o.status, 2) << o.out;
}

std::string ReadText(const fs::path& file) {
  std::ifstream in(file);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The scripts (*.gp) of a figure directory.
std::vector<fs::path> Scripts(const fs::path& dir) {
  std::vector<fs::path> scripts;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().extension() == ".gp") scripts.push_back(entry.path());
  std::sort(scripts.begin(), scripts.end());
  return scripts;
}

// Runs `script` with gnuplot in its directory: gnuplot's output (warnings,
// errors) and, on its last line, the ranges of the axes it drew.
struct Drawn {
  int status;
  std::string messages;
  double x_min, x_max, y_min, y_max;
};
Drawn Draw(const fs::path& script) {
  const Output o = RunShell("cd '" + script.parent_path().string() + "' && gnuplot -e \"load '" +
                            script.filename().string() +
                            "'; print sprintf('ranges %.17g %.17g %.17g %.17g', GPVAL_X_MIN, "
                            "GPVAL_X_MAX, GPVAL_Y_MIN, GPVAL_Y_MAX)\"");
  Drawn d{o.status, o.out, NAN, NAN, NAN, NAN};
  const size_t at = o.out.rfind("ranges ");
  if (at != std::string::npos) {
    d.messages = o.out.substr(0, at);
    std::istringstream(o.out.substr(at + 7)) >> d.x_min >> d.x_max >> d.y_min >> d.y_max;
  }
  return d;
}

// No script names a file by an absolute path (nor the directory it was
// written in): each works from its own directory, wherever that is.
void ExpectRelativePaths(const fs::path& fig_dir, const fs::path& source) {
  for (const fs::path& script : Scripts(fig_dir)) {
    const std::string text = ReadText(script);
    EXPECT_EQ(text.find(source.string()), std::string::npos) << script;
    EXPECT_EQ(text.find("'/"), std::string::npos) << script;  // an absolute path string
  }
}

TEST_F(Plot, AMovedDirectoryIsRedrawnFromItsScripts) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not on PATH";
  const fs::path run = *dir_ / "to_move";
  Output o = Petune("simulate " + kExample + " --set horizon=3 --out " + run.string());
  ASSERT_EQ(o.status, 0) << o.out;
  o = Petune("plot " + run.string());
  ASSERT_EQ(o.status, 0) << o.out;
  ExpectRelativePaths(run / "figures", run);
  const fs::path moved = *dir_ / "moved here" / "run";
  fs::create_directories(moved.parent_path());
  fs::rename(run, moved);
  const std::vector<fs::path> scripts = Scripts(moved / "figures");
  ASSERT_EQ(scripts.size(), kFigures.size());
  for (const fs::path& script : scripts) {
    fs::path png = script;
    png.replace_extension(".png");
    fs::remove(png);
    const Drawn d = Draw(script);
    EXPECT_EQ(d.status, 0) << script << "\n" << d.messages;
    EXPECT_EQ(d.messages, "") << script;
    EXPECT_TRUE(IsPng(png)) << png;
  }
}

// A fresh directory for a test that writes its own output directory (no
// simulation: these run under the sanitizers too), removed at the end.
struct ScratchDirectory {
  explicit ScratchDirectory(const std::string& name)
      : path(fs::temp_directory_path() /
             ("petune_test_plot_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~ScratchDirectory() { fs::remove_all(path); }
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;
  fs::path path;
};

// The titles in a script's key, and the room the right margin leaves them.
// Measured on pngcairo's Sans 11: the text starts about 45 px right of the
// key's place and a character takes about 7.5 px ("follower 1 (component 2)"
// was cut after 18 characters in a 1000 px figure).
void ExpectKeyFits(const fs::path& script) {
  const std::string text = ReadText(script);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text, m, std::regex("pngcairo size ([0-9]+),"))) << script;
  const double width = std::stod(m[1]);
  ASSERT_TRUE(std::regex_search(text, m, std::regex("set key at screen ([0-9.]+),"))) << script;
  const double room = (1.0 - std::stod(m[1])) * width - 45.0;
  const std::regex title("title '((?:[^']|'')*)'");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), title);
       it != std::sregex_iterator(); ++it) {
    const size_t at = it->position(0);
    if (at >= 4 && text.compare(at - 4, 4, "set ") == 0) continue;  // a panel's title
    const std::string t = (*it)[1];
    const size_t characters =
        std::count_if(t.begin(), t.end(), [](char c) { return (c & 0xC0) != 0x80; });
    EXPECT_LE(7.5 * characters, room) << script.filename() << ": key title '" << t << "'";
  }
}

TEST_F(Plot, TwoOutputsKeepTheKeyAndTheToleranceLines) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not on PATH";
  const std::string problem =
      std::string(PETUNE_SOURCE_DIR) + "/examples/heterogeneous/problem.json";
  size_t outputs = 0;  // the most outputs of a follower
  const nlohmann::json spec = ReadJson(problem);
  for (const nlohmann::json& f : spec["system"]["followers"])
    outputs = std::max(outputs, f["C"].size());
  ASSERT_EQ(outputs, 2u);
  const fs::path run = *dir_ / "two_outputs";
  Output o = Petune("simulate " + problem + " --set horizon=8 --out " + run.string());
  ASSERT_EQ(o.status, 0) << o.out;
  o = Petune("plot " + run.string());
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_EQ(o.out.find("gnuplot ("), std::string::npos) << "gnuplot warned: " << o.out;
  for (const char* figure : {"outputs", "errors", "inter_event", "inputs"})
    ExpectKeyFits(run / "figures" / (std::string(figure) + ".gp"));
  // Every linear panel of e_i (one per output component) has the band
  // ±tolerance: a line at tol and one at -tol.
  const std::string errors = ReadText(run / "figures" / "errors.gp");
  const auto count = [&](const std::string& part) {
    size_t n = 0;
    for (size_t at = errors.find(part); at != std::string::npos; at = errors.find(part, at + 1))
      ++n;
    return n;
  };
  EXPECT_EQ(count("title '±tolerance "), outputs) << errors;
  EXPECT_EQ(count("\n     -tol with lines"), outputs) << errors;
  const double tolerance = ReadJson(run / "summary.json")["tolerance"].get<double>();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(errors, m, std::regex("\ntol = ([^\n]+)\n")));
  EXPECT_DOUBLE_EQ(std::stod(m[1]), tolerance);
}

TEST(PlotFigures, ProgressAxisOfACountStaysAboveZero) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not on PATH";
  // A tune directory whose best design needs a sixth of the start's
  // messages (the paper's example tuned hard gets there).
  const ScratchDirectory scratch("tune_far");
  const fs::path& tune = scratch.path;
  std::ofstream(tune / "history.csv") << "index,status,objective,g1\n"
                                      << "0,ok,3000,-1\n1,ok,2500,2\n2,ok,1200,-1\n"
                                      << "3,failed,nan,nan\n4,ok,500,-1\n5,ok,900,-1\n";
  std::ofstream(tune / "summary.json")
      << R"({"objective": {"text": "messages"}, "baseline_objective": 3000})";
  std::ofstream(tune / "best.json") << "{}\n";
  const Output o = Petune("plot " + tune.string() + " --pick none");
  ASSERT_EQ(o.status, 0) << o.out;
  ExpectRelativePaths(tune / "figures", tune);
  const Drawn d = Draw(tune / "figures" / "progress.gp");
  ASSERT_EQ(d.status, 0) << d.messages;
  EXPECT_EQ(d.messages, "");
  EXPECT_GE(d.y_min, 0.0);     // messages are never negative
  EXPECT_LT(d.y_min, 500.0);   // the best so far is drawn
  EXPECT_GT(d.y_max, 3000.0);  // and the start
}

TEST(PlotFigures, FrontFramesTheHypervolumeReference) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not on PATH";
  // A front over more than a decade of messages (a log axis) and a
  // reference point (--reference) well beyond every point.
  const ScratchDirectory scratch("pareto_far_reference");
  const fs::path& pareto = scratch.path;
  nlohmann::json front = {
      {"algorithm", "nsga2"},
      {"evaluations", 40},
      {"objectives", {"messages", "convergence_time"}},
      {"knee", 2},
      {"reference", {9000.0, 30.0}},
      {"reference_rule", "--reference"},
      {"hypervolume", 1.0e5},
      {"baseline", {{"objectives", {{"messages", 173}, {"convergence_time", 4.6}}}}}};
  const std::vector<std::pair<double, double>> points = {
      {60, 9.0}, {120, 6.0}, {173, 4.5}, {900, 3.0}};
  for (size_t i = 0; i < points.size(); ++i)
    front["points"].push_back(
        {{"id", i + 1},
         {"objectives", {{"messages", points[i].first}, {"convergence_time", points[i].second}}}});
  std::ofstream(pareto / "front.json") << front.dump(1);
  std::ofstream(pareto / "front.csv") << "id,messages,convergence_time\n";
  std::ofstream(pareto / "hypervolume.csv")
      << "generation,evaluations,front_size,hypervolume\n0,20,3,5e4\n1,40,4,1e5\n";
  const Output o = Petune("plot " + pareto.string() + " --pick none");
  ASSERT_EQ(o.status, 0) << o.out;
  ExpectRelativePaths(pareto / "figures", pareto);
  for (const char* figure : {"front", "hypervolume"}) {
    const Drawn d = Draw(pareto / "figures" / (std::string(figure) + ".gp"));
    ASSERT_EQ(d.status, 0) << figure << "\n" << d.messages;
    EXPECT_EQ(d.messages, "") << figure;
    if (std::string(figure) != "front") continue;
    // The reference lines are drawn inside the frame, and so is every point.
    EXPECT_LT(d.x_min, 60.0);
    EXPECT_GT(d.x_max, 9000.0);
    EXPECT_LT(d.y_min, 3.0);
    EXPECT_GT(d.y_max, 30.0);
  }
}

TEST_F(Plot, ReadsQuotedFieldsAndCrlfLines) {
  // The simulate directory's events.csv rewritten as another CSV writer
  // might: quoted fields and CRLF line ends. The derived per-channel data
  // must not change.
  const fs::path sim = *dir_ / "sim";
  const fs::path copy = *dir_ / "sim_quoted";
  fs::copy(sim, copy, fs::copy_options::recursive);
  fs::remove_all(copy / "figures");
  std::ifstream in(sim / "events.csv");
  std::ofstream out(copy / "events.csv", std::ios::binary);
  std::string line;
  while (std::getline(in, line)) {
    const size_t comma = line.find(',');
    out << '"' << line.substr(0, comma) << '"' << line.substr(comma) << "\r\n";
  }
  out.close();
  const fs::path original = *dir_ / "sim_figures";
  Output o = RunShell("env PATH=/nonexistent " + std::string(PETUNE_EXE) + " plot " + sim.string() +
                      " --out " + original.string());
  ASSERT_EQ(o.status, 0) << o.out;
  o = RunShell("env PATH=/nonexistent " + std::string(PETUNE_EXE) + " plot " + copy.string());
  ASSERT_EQ(o.status, 0) << o.out;
  for (const char* data : {"events_petm_a.csv", "events_petm_b.csv", "events_petm_c.csv"})
    EXPECT_EQ(ReadText(copy / "figures" / data), ReadText(original / data)) << data;
  // An unterminated quote: exit 2, one line naming the file and line.
  std::ofstream(copy / "events.csv") << "channel,follower,t\n\"PETM-A,1,0.5\n";
  o = Petune("plot " + copy.string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_EQ(std::count(o.out.begin(), o.out.end(), '\n'), 1) << o.out;
  EXPECT_NE(o.out.find("events.csv:2"), std::string::npos) << o.out;
}

}  // namespace

namespace {

// The rows of a CSV file written by `petune plot` (header dropped), split.
std::vector<std::vector<std::string>> CsvRows(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream l(line);
    std::string cell;
    while (std::getline(l, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

}  // namespace

// A robustness study (PETM-A losses and uniform delays on): histograms of
// messages and convergence time over its scenarios, box plots per channel;
// the histograms hold every scenario of scenarios.csv.
TEST_F(Plot, RobustnessDirectoryHistogramsAndBoxPlots) {
  const fs::path spec = *dir_ / "study_spec.json";
  std::ofstream(spec) << R"({"scenarios": {"count": 9, "seed": 3, "x0_spread": 0.2}})";
  const fs::path study = *dir_ / "study";
  Output o = Petune("robustness " + kExample + " --scenarios " + spec.string() +
                    " --set horizon=6 --set loss_a=0.1 --set delay_a=0.01 --set delay_b=0.02 "
                    "--set delay_distribution=uniform --out " +
                    study.string() + " --threads 2");
  ASSERT_EQ(o.status, 0) << o.out;
  o = Petune("plot " + study.string() + " --pick best");
  EXPECT_EQ(o.status, 2) << o.out;  // no designs to pick
  o = RunShell("env PATH=/nonexistent " + std::string(PETUNE_EXE) + " plot " + study.string());
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("gnuplot not found"), std::string::npos) << o.out;
  const fs::path figures = study / "figures";
  for (const char* file : {"histograms.gp", "channels.gp", "robustness_messages_hist.csv",
                           "robustness_convergence_hist.csv", "robustness_channels.csv"})
    EXPECT_TRUE(fs::is_regular_file(figures / file)) << file;
  ExpectRelativePaths(figures, study);
  // The messages of scenarios.csv, counted into the histogram's bins.
  const std::vector<std::vector<std::string>> scenarios = CsvRows(study / "scenarios.csv");
  std::ifstream header_in(study / "scenarios.csv");
  std::string header;
  std::getline(header_in, header);
  std::stringstream h(header);
  std::string cell;
  size_t column = 0;
  for (size_t k = 0; std::getline(h, cell, ','); ++k)
    if (cell == "messages") column = k;
  ASSERT_GT(column, 0u);
  ASSERT_EQ(scenarios.size(), 10u);
  const std::vector<std::vector<std::string>> bins =
      CsvRows(figures / "robustness_messages_hist.csv");
  int total = 0;
  for (const std::vector<std::string>& bin : bins) {
    const double lo = std::stod(bin[0]), hi = std::stod(bin[1]);
    int expected = 0;
    for (const std::vector<std::string>& row : scenarios) {
      const double m = std::stod(row[column]);
      if (m >= lo && m < hi) ++expected;
    }
    EXPECT_EQ(std::stoi(bin[2]), expected) << lo << " " << hi;
    total += std::stoi(bin[2]);
  }
  EXPECT_EQ(total, 10);
  // One row per scenario in the channels' data: PETM-A and PETM-B (PETM-C off).
  const std::vector<std::vector<std::string>> channels =
      CsvRows(figures / "robustness_channels.csv");
  ASSERT_EQ(channels.size(), 10u);
  EXPECT_EQ(channels[0].size(), 5u);  // scenario, events and min inter-event of A and B
  if (GnuplotAvailable()) {
    o = Petune("plot " + study.string());
    ASSERT_EQ(o.status, 0) << o.out;
    EXPECT_EQ(o.out.find("gnuplot ("), std::string::npos) << "gnuplot warned: " << o.out;
    for (const char* figure : {"histograms.png", "channels.png"}) {
      EXPECT_TRUE(IsPng(figures / figure)) << figure;
      EXPECT_GT(fs::file_size(figures / figure), 10000u) << figure;
    }
  }
}
