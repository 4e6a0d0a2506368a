// The deployable C controller (`petune export --format c`, docs/deploy.md),
// verified against the simulator: the generated library and example program
// are built with `cc -std=c99 -Wall -Wextra -Werror -pedantic`, the closed
// loop is run, and every trigger instant of every channel and follower must
// equal the simulator's, and the errors e_i at every instant of the merged
// grid must agree within 1e-9.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "petune/core/errors.hpp"
#include "petune/core/simulator.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/codegen/c_export.hpp"
#include "petune/io/run_outputs.hpp"

namespace petune::codegen {
namespace {

using io::ExportSource;
using io::LoadExportSource;
using io::ReadableJson;

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kPaper = std::string(PETUNE_SOURCE_DIR) + "/examples/paper/problem.json";
const std::string kHetero = std::string(PETUNE_SOURCE_DIR) + "/examples/heterogeneous/problem.json";

struct Shell {
  int status = -1;
  std::string out;
};

Shell RunShell(const std::string& command) {
  Shell s;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return s;
  char buffer[4096];
  std::size_t got = 0;
  while ((got = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) s.out.append(buffer, got);
  const int raw = ::pclose(pipe);
  s.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return s;
}

// What the C program printed: trigger instants per channel and follower,
// and e_i per instant.
struct CRun {
  std::array<std::vector<std::vector<double>>, 3> times;
  std::map<double, std::vector<std::vector<double>>> errors;  // t -> e_i per follower
};

CRun Parse(const std::string& text, int N) {
  CRun r;
  for (auto& ch : r.times) ch.assign(static_cast<std::size_t>(N), {});
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::istringstream l(line);
    std::string tag;
    l >> tag;
    if (tag == "A" || tag == "B" || tag == "C") {
      int i = 0;
      double t = 0;
      l >> i >> t;
      r.times[static_cast<std::size_t>(tag[0] - 'A')][static_cast<std::size_t>(i - 1)].push_back(t);
    } else if (tag == "e") {
      double t = 0, x = 0;
      int i = 0;
      l >> t >> i;
      auto& row = r.errors[t];
      row.resize(static_cast<std::size_t>(N));
      while (l >> x) row[static_cast<std::size_t>(i - 1)].push_back(x);
    }
  }
  return r;
}

class ExportC : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("petune_export_c_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static Problem Load(const std::string& file, const std::vector<std::string>& sets,
                      const json& initial = json()) {
    json doc = io::ReadJsonFile(file);
    for (const std::string& s : sets) io::ApplyOverride(doc, s);
    if (!initial.is_null()) doc["simulation"]["initial_estimates"] = initial;
    return io::ParseProblem(doc);
  }

  // Exports, builds with `flags`, runs; the program's output.
  std::string BuildAndRun(const Problem& problem, const std::string& name,
                          const std::string& flags) {
    const fs::path d = dir_ / name;
    fs::create_directories(d);
    const ControllerSources c = ControllerC(problem, json{{"source", "test " + name}});
    std::ofstream(d / "petune_controller.h") << c.header;
    std::ofstream(d / "petune_controller.c") << c.source;
    std::ofstream(d / "petune_example.c") << c.example;
    const std::string exe = (d / "loop").string();
    const Shell build =
        RunShell("cd " + d.string() + " && cc -std=c99 -Wall -Wextra -Werror -pedantic " + flags +
                 " petune_controller.c petune_example.c -lm -o " + exe);
    EXPECT_EQ(build.status, 0) << build.out;
    if (build.status != 0) return "";
    const Shell run = RunShell(exe);
    EXPECT_EQ(run.status, 0) << run.out.substr(0, 2000);
    return run.out;
  }

  struct Comparison {
    int channels_differing = 0;  // (channel, follower) pairs whose trigger instants differ
    std::string first_difference;
    int triggers = 0;  // trigger instants compared
    double worst = 0;  // max |e_C - e_sim| over the instants
    std::size_t matched = 0, instants = 0;
  };

  // The C program's output against the simulator on `problem`.
  static Comparison Compare(const Problem& problem, const std::string& output) {
    const SimulationResult sim = Simulator(problem).Simulate();
    EXPECT_EQ(sim.status, SimulationStatus::kCompleted);
    const int N = problem.system.N();
    const CRun c = Parse(output, N);
    Comparison r;
    for (int ch = 0; ch < 3; ++ch) {
      for (int i = 0; i < N; ++i) {
        const auto& want =
            sim.events[static_cast<std::size_t>(ch)].times[static_cast<std::size_t>(i)];
        const auto& got = c.times[static_cast<std::size_t>(ch)][static_cast<std::size_t>(i)];
        r.triggers += static_cast<int>(want.size());
        if (got != want) {
          if (r.channels_differing++ == 0)
            r.first_difference = std::string(ChannelName(static_cast<Channel>(ch))) + " follower " +
                                 std::to_string(i + 1) + ": " + std::to_string(got.size()) +
                                 " triggers in C, " + std::to_string(want.size()) + " simulated";
        }
      }
    }
    // e_i at every instant of the merged grid (the simulator's samples at
    // those instants are taken after the instant's events, as the C's).
    const Trajectories& tr = sim.trajectories;
    r.instants = c.errors.size();
    for (std::size_t k = 0; k < tr.t.size(); ++k) {
      const auto it = c.errors.find(tr.t[k]);
      if (it == c.errors.end()) continue;
      ++r.matched;
      for (int i = 0; i < N; ++i) {
        const auto& e = it->second[static_cast<std::size_t>(i)];
        const Eigen::MatrixXd& want = tr.e[static_cast<std::size_t>(i)];
        if (static_cast<Eigen::Index>(e.size()) != want.rows()) {
          r.worst = std::numeric_limits<double>::infinity();
          continue;
        }
        for (std::size_t q = 0; q < e.size(); ++q)
          r.worst = std::max(r.worst, std::abs(e[q] - want(static_cast<Eigen::Index>(q),
                                                           static_cast<Eigen::Index>(k))));
      }
    }
    return r;
  }

  // Exports `problem`, runs it in C and checks it against the simulator.
  void Check(const std::string& name, const Problem& problem, const std::string& flags = "-O2") {
    const std::string out = BuildAndRun(problem, name, flags);
    if (out.empty()) return;
    const Comparison r = Compare(problem, out);
    EXPECT_EQ(r.channels_differing, 0) << r.first_difference;
    EXPECT_GT(r.triggers, 0);
    EXPECT_EQ(r.matched, r.instants) << "C instants the simulator does not have";
    // Every instant of the merged grid, and t = 0.
    EXPECT_GE(
        r.instants,
        static_cast<std::size_t>(std::floor(problem.simulation.horizon / problem.design.T)) + 1);
    EXPECT_LT(r.worst, 1e-9);
    std::printf(
        "[ %s ] %d trigger instants identical: %s; max |e_C - e_simulator| = %.3g over %zu "
        "instants\n",
        name.c_str(), r.triggers, r.channels_differing == 0 ? "yes" : "NO", r.worst, r.matched);
  }

  fs::path dir_;
};

TEST_F(ExportC, PaperExampleMatchesSimulator) { Check("paper", Load(kPaper, {})); }

TEST_F(ExportC, PaperExamplePetmCMatchesSimulator) {
  Check("paper_petm_c", Load(kPaper, {"petm_c=true"}));
}

TEST_F(ExportC, HeterogeneousExampleMatchesSimulator) { Check("heterogeneous", Load(kHetero, {})); }

TEST_F(ExportC, OutputBasedPetmBMatchesSimulator) {
  Check("petm_b_output", Load(kPaper, {"petm_b_signal=output"}));
}

// The other options that change the controller: the "and" rule, x̂ driven by
// ω with PETM-C, the floors ῑ_ψ, ῑ_ω, initial estimates, and sensor periods
// that differ from T and from each other (a merged grid of non-commensurate
// instants).
TEST_F(ExportC, OptionsMatchSimulator) {
  const json initial = {{"v_hat", {0.3, -0.2}},
                        {"x_hat", {0.05, -0.1}},
                        {"S_hat", {{0.0, 0.5}, {-0.5, 0.0}}},
                        {"X_hat", {{0.1, 0.0}, {0.0, 0.1}}},
                        {"U_hat", {{0.2, -0.1}}}};
  Check("options_c",
        Load(kPaper,
             {"petm_c=true", "trigger_rule=and", "observer_input=omega", "iota_psi_bar=0.001",
              "iota_omega_bar=0.001", "Ts.2=0.013", "Ts.3=0.007", "sigma.4=0.5"},
             initial));
  Check("options_b",
        Load(kHetero, {"petm_b_signal=output", "trigger_rule=and", "Ts.2=0.011", "horizon=8"}));
}

// The model terms the examples leave at zero: E_i v (eq:2-1), the
// feedthroughs D_i u, Dm_i u and Fm_i v (eq:2, eq:2-2), σ ≠ 1 (eq:11, eq:12).
TEST_F(ExportC, FeedthroughAndLeaderTermsMatchSimulator) {
  json doc = io::ReadJsonFile(kPaper);
  for (json& f : doc["system"]["followers"]) {
    f["E"] = {{0.0, 0.0}, {0.2, -0.1}};
    f["D"] = {{0.1}};
    f["Dm"] = {{0.05}};
    f["Fm"] = {{0.1, 0.05}};
  }
  doc["design"]["sigma"] = 0.8;
  doc["design"]["rho"] = 0.9;
  const Problem plain = io::ParseProblem(doc);
  Check("feedthrough", plain);
  io::ApplyOverride(doc, "petm_c=true");
  io::ApplyOverride(doc, "iota_omega_bar=0.001");
  Check("feedthrough_petm_c", io::ParseProblem(doc));
}

// The same code under AddressSanitizer and UndefinedBehaviorSanitizer, when
// the compiler has them.
TEST_F(ExportC, SanitizedBuildMatchesSimulator) {
  const fs::path probe = dir_ / "probe.c";
  std::ofstream(probe) << "int main(void) { return 0; }\n";
  const std::string san = "-O1 -g -fsanitize=address,undefined -fno-sanitize-recover=all";
  if (RunShell("cc " + san + " " + probe.string() + " -o " + (dir_ / "probe").string()).status !=
          0 ||
      RunShell((dir_ / "probe").string()).status != 0)
    GTEST_SKIP() << "cc has no -fsanitize=address,undefined here";
  Check("sanitized_heterogeneous", Load(kHetero, {"petm_c=true"}), san);
}

// The comparison is sharp: code exported with half the RK4 step (a change
// docs/simulator.md#numerics measures at ~1e-8 on e_i) or with one threshold changed by 1 %
// is told apart from the simulator.
TEST_F(ExportC, ComparisonDetectsADifferentController) {
  const Problem problem = Load(kPaper, {});
  const std::string finer = BuildAndRun(Load(kPaper, {"max_step=0.005"}), "finer", "-O2");
  const Comparison a = Compare(problem, finer);
  EXPECT_TRUE(a.channels_differing > 0 || a.worst > 1e-9) << a.worst;
  const std::string other = BuildAndRun(Load(kPaper, {"iota_psi.2=2.02"}), "iota", "-O2");
  const Comparison b = Compare(problem, other);
  EXPECT_GT(b.channels_differing, 0);
  std::printf(
      "[ sensitivity ] max_step/2: %d channels differ, max |de| = %.3g; iota_psi.2 +1%%: "
      "%d channels differ\n",
      a.channels_differing, a.worst, b.channels_differing);
}

// docs/deploy.md's one-agent skeleton compiles against an export, with
// PETM-C off and on (the platform's functions declared as stubs).
TEST_F(ExportC, DeployDocSkeletonCompiles) {
  std::ifstream doc(std::string(PETUNE_SOURCE_DIR) + "/docs/deploy.md");
  const std::string text((std::istreambuf_iterator<char>(doc)), {});
  const std::size_t begin = text.find("static petune_controller_t ctrl;");
  ASSERT_NE(begin, std::string::npos);
  const std::string code = text.substr(begin, text.find("```", begin) - begin);
  const std::string stubs =
      "#include \"petune_controller.h\"\n#define ME 1\n"
      "void measure_leader(double *); void radio_broadcast(const petune_broadcast_t *);\n"
      "void radio_wait_initial_broadcasts(petune_controller_t *); void actuate(const double *);\n"
      "void measure_output(double *); void radio_deliver_pending(petune_controller_t *);\n"
      "void start(void); void on_grid_instant(void);\n";
  for (const char* petm_c : {"false", "true"}) {
    const fs::path d = dir_ / (std::string("skeleton_") + petm_c);
    fs::create_directories(d);
    std::ofstream(d / "petune_controller.h")
        << ControllerC(Load(kPaper, {std::string("petm_c=") + petm_c}), json::object()).header;
    std::ofstream(d / "agent.c") << stubs << code;
    const Shell cc = RunShell("cc -std=c99 -Wall -Wextra -Werror -pedantic -fsyntax-only " +
                              (d / "agent.c").string());
    EXPECT_EQ(cc.status, 0) << cc.out;
  }
}

TEST_F(ExportC, InvalidProblemIsAnInputErrorNamingTheField) {
  Problem p = Load(kPaper, {});
  p.design.T = -1;
  try {
    ControllerC(p, json::object());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "design.T");
  }
}

TEST_F(ExportC, ReadableJsonKeepsRowsOnOneLine) {
  const json doc = io::ReadJsonFile(kPaper);
  const std::string text = ReadableJson(doc);
  EXPECT_EQ(json::parse(text), doc);
  EXPECT_NE(text.find("\"S\": [\n"), std::string::npos) << text.substr(0, 400);
  EXPECT_NE(text.find("[0, 1],\n"), std::string::npos) << text.substr(0, 400);
  EXPECT_NE(text.find("\"v0\": [0.9, -0.5]"), std::string::npos);
}

TEST_F(ExportC, ExportSources) {
  // A plain problem file: complete, with every value explicit.
  const ExportSource file = LoadExportSource(kPaper, std::nullopt, "test");
  EXPECT_EQ(io::ParseProblem(file.problem).design.T, 0.01);
  EXPECT_TRUE(file.problem["design"].contains("followers"));
  EXPECT_THROW(LoadExportSource(kPaper, std::string("knee"), "test"), InputError);
  // A simulate output directory: its problem.json, metrics as provenance.
  const fs::path sim = dir_ / "sim";
  fs::create_directories(sim);
  std::ofstream(sim / "problem.json") << file.problem.dump();
  std::ofstream(sim / "summary.json") << json{{"metrics", {{"messages", 173}}}}.dump();
  const ExportSource s = LoadExportSource(sim.string(), std::nullopt, "test");
  EXPECT_EQ(s.problem, file.problem);
  EXPECT_EQ(s.provenance["metrics"]["messages"], 173);
  EXPECT_THROW(LoadExportSource((dir_ / "nothing").string(), std::nullopt, "test"), InputError);
  // The c-header names the options and carries the provenance.
  const std::string header = DesignCHeader(io::ParseProblem(file.problem), s.provenance);
  EXPECT_NE(header.find("#define PETUNE_TRIGGER_RULE_AND 0"), std::string::npos);
  EXPECT_NE(header.find("messages = 173"), std::string::npos);
  EXPECT_NE(header.find("petune_edges[4][2] = {{1, 2}, {1, 3}, {2, 4}, {3, 4}}"),
            std::string::npos);
  // ... and compiles cleanly, for a heterogeneous system too.
  for (const std::string& problem_file : {kPaper, kHetero}) {
    const fs::path h = dir_ / "design.h";
    std::ofstream(h) << DesignCHeader(io::LoadProblemFile(problem_file), s.provenance);
    const Shell cc =
        RunShell("cc -std=c99 -Wall -Wextra -Werror -pedantic -fsyntax-only -x c " + h.string());
    EXPECT_EQ(cc.status, 0) << cc.out;
  }
}

}  // namespace
}  // namespace petune::codegen
