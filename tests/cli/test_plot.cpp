// End-to-end: `petune plot` on simulate, tune and pareto output directories.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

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

}  // namespace
