// End-to-end: `petune plot` on a `petune simulate --out` directory.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;

const std::string kExample = std::string(PETUNE_SOURCE_DIR) + "/examples/paper/problem.json";
const std::array<const char*, 5> kFigures = {"outputs", "errors", "events", "inter_event",
                                             "inputs"};

struct Output {
  int status;
  std::string out;  // stdout and stderr
};

Output RunShell(const std::string& command) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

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

TEST_F(Plot, SvgIntoOutAndNestedSimulateDirectory) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not on PATH";
  // A tune/pareto-like directory carrying its design's simulation in simulate/.
  const fs::path tune = *dir_ / "tune";
  fs::create_directories(tune / "best");
  fs::copy(*dir_ / "sim", tune / "simulate", fs::copy_options::recursive);
  const fs::path out = *dir_ / "svg figures";
  const Output o = Petune("plot " + tune.string() + " --format svg --out '" + out.string() + "'");
  ASSERT_EQ(o.status, 0) << o.out;
  for (const char* figure : kFigures) {
    const fs::path svg = out / (std::string(figure) + ".svg");
    ASSERT_TRUE(fs::is_regular_file(svg)) << svg;
    std::ifstream in(svg);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("<svg"), std::string::npos) << svg;
  }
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
  EXPECT_NE(o.out.find("trajectories.csv"), std::string::npos) << o.out;
  EXPECT_EQ(std::count(o.out.begin(), o.out.end(), '\n'), 1) << o.out;
  const fs::path pareto = *dir_ / "pareto";
  fs::create_directories(pareto);
  std::ofstream(pareto / "front.csv") << "x\n";
  o = Petune("plot " + pareto.string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("not yet supported"), std::string::npos) << o.out;
  o = Petune("plot " + (*dir_ / "sim").string() + " --format jpg");
  EXPECT_EQ(o.status, 2) << o.out;
}

}  // namespace
