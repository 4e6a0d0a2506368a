// Issue 14's input edges end to end: a problem file without K / L that the
// tuning spec frees is tuned from an announced start, simulate / check on it
// name the missing gain, and `petune design` computes missing gains, and on
// failure explains why and writes nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "capture.hpp"
#include "petune/core/internal/eigen_solvers.hpp"
#include "petune/io/problem_io.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

Output Petune(const std::string& args, bool with_stderr = false) {
  return Capture(std::string(PETUNE_EXE) + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null"));
}

// Only stderr (stdout discarded).
Output PetuneStderr(const std::string& args) {
  return Capture(std::string(PETUNE_EXE) + " " + args + " 2>&1 >/dev/null");
}

class CliEdges : public ScratchDirectory {
 protected:
  CliEdges() : ScratchDirectory("petune_cli_edges") {}
  std::string Write(const std::string& name, const json& j) {
    const fs::path file = dir_ / name;
    std::ofstream(file) << j.dump(2);
    return file.string();
  }
};

// The paper's example with every follower's damping changed (its size, none
// of its plants) and no gains at all, over a short horizon.
json ProblemWithoutGains() {
  json j = petune::io::ReadJsonFile(PETUNE_SOURCE_DIR "/examples/paper/problem.json");
  for (json& f : j["system"]["followers"]) f["A"][1][1] = f["A"][1][1].get<double>() - 0.05;
  j["design"].erase("followers");
  j["simulation"]["horizon"] = 4;
  return j;
}

double Abscissa(const Eigen::MatrixXd& M) {
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
  double a = -1e300;
  for (Eigen::Index k = 0; k < ev.size(); ++k) a = std::max(a, ev[k].real());
  return a;
}

TEST_F(CliEdges, SimulateAndCheckNameTheMissingGain) {
  const std::string problem = Write("problem.json", ProblemWithoutGains());
  for (const char* command : {"simulate ", "check "}) {
    const Output o = PetuneStderr(command + problem);
    EXPECT_EQ(o.status, 2) << o.out;
    EXPECT_EQ(o.out.rfind("petune: design.followers[0].K (follower 1): required for this plant", 0),
              0u)
        << o.out;
    EXPECT_NE(o.out.find("petune design"), std::string::npos) << o.out;
  }
}

TEST_F(CliEdges, TuneStartsFromTheSpecsGainsAndSaysSo) {
  const std::string problem = Write("problem.json", ProblemWithoutGains());
  // K by poles, L by Kalman weights: tune runs from the middle of both.
  const std::string good = Write(
      "good.json", {{"parameters",
                     {{{"name", "K_poles"}, {"lower", -6}, {"upper", -1}, {"per_follower", true}},
                      {{"name", "L_kalman"}, {"lower", 1}, {"upper", 4}}}},
                    {"objective", {{"minimize", "messages"}}},
                    {"method", "random"},
                    {"budget", 3}});
  const fs::path out = dir_ / "run";
  const Output o = PetuneStderr("tune " + problem + " --spec " + good + " --out " + out.string() +
                                " --threads 1");
  ASSERT_NE(o.status, 2) << o.out;
  for (int i = 0; i < 4; ++i) {
    const std::string who = "design.followers[" + std::to_string(i) + "].";
    EXPECT_NE(o.out.find("note: " + who + "K (follower " + std::to_string(i + 1) + ")"),
              std::string::npos)
        << o.out;
    EXPECT_NE(o.out.find("note: " + who + "L (follower " + std::to_string(i + 1) + ")"),
              std::string::npos)
        << o.out;
  }
  // The recorded start has K_i with the poles at 1/3 and 2/3 of [-6, -1].
  const json summary = petune::io::ReadJsonFile((out / "summary.json").string());
  const petune::Problem start = petune::io::ParseProblem(summary["problem"]);
  const petune::FollowerModel& f = start.system.followers[1];
  const petune::FollowerDesign& d = start.design.followers[1];
  const Eigen::VectorXcd ev =
      Eigen::EigenSolver<Eigen::MatrixXd>(f.A + f.B * d.K, false).eigenvalues();
  EXPECT_NEAR(std::min(ev[0].real(), ev[1].real()), -6 + 5.0 / 3.0, 1e-6);
  EXPECT_NEAR(std::max(ev[0].real(), ev[1].real()), -6 + 10.0 / 3.0, 1e-6);
  EXPECT_LT(Abscissa(f.A + d.L * f.Cm), 0.0);
  // best.json is a complete problem file: it simulates without the spec.
  EXPECT_EQ(Petune("simulate " + (out / "best.json").string()).status, 0);
}

// A spec that frees only K: the missing L is named, nothing runs.
TEST_F(CliEdges, TuneRefusesAGainTheSpecDoesNotFree) {
  const std::string problem = Write("problem.json", ProblemWithoutGains());
  const std::string spec =
      Write("spec.json", {{"parameters", {{{"name", "K_poles"}, {"lower", -6}, {"upper", -1}}}},
                          {"objective", {{"minimize", "messages"}}},
                          {"budget", 3}});
  const fs::path out = dir_ / "run";
  const Output o = PetuneStderr("tune " + problem + " --spec " + spec + " --out " + out.string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("design.followers[0].L (follower 1): required for this plant"),
            std::string::npos)
      << o.out;
  EXPECT_FALSE(fs::exists(out / "run.sqlite"));
}

TEST_F(CliEdges, DesignComputesGainsTheFileLeavesOut) {
  const std::string problem = Write("problem.json", ProblemWithoutGains());
  const std::string designed = (dir_ / "designed.json").string();
  const Output o = Petune("design " + problem + " --out " + designed, true);
  ASSERT_EQ(o.status, 0) << o.out;
  // Independent check: the written gains are Hurwitz, and `check` certifies it.
  const petune::Problem p = petune::io::LoadProblemFile(designed);
  for (int i = 0; i < p.system.N(); ++i) {
    const auto& f = p.system.followers[i];
    const auto& d = p.design.followers[i];
    EXPECT_LT(Abscissa(f.A + f.B * d.K), 0.0);
    EXPECT_LT(Abscissa(f.A + d.L * f.Cm), 0.0);
  }
  EXPECT_EQ(Petune("check " + designed).status, 0);
}

// A failed design is explained on stderr, exits 1 and writes nothing.
TEST_F(CliEdges, AFailedDesignExplainsAndWritesNothing) {
  json two_inputs = petune::io::ReadJsonFile(PETUNE_SOURCE_DIR "/examples/paper/problem.json");
  for (json& f : two_inputs["system"]["followers"]) f["B"] = {{1, 0}, {0, 0}};
  two_inputs["design"]["followers"]["K"] = {{-5, 0}, {0, 0}};
  const std::string problem = Write("problem.json", two_inputs);
  const std::string designed = (dir_ / "designed.json").string();
  Output o = PetuneStderr("design " + problem + " --out " + designed);
  EXPECT_EQ(o.status, 1) << o.out;
  EXPECT_EQ(o.out.rfind("petune: design failed: follower 1: ", 0), 0u) << o.out;
  EXPECT_NE(o.out.find("controllable"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find(designed + " not written"), std::string::npos) << o.out;
  EXPECT_FALSE(fs::exists(designed));

  const std::string spec = Write("spec.json", {{"max_iterations", 1}});
  o = PetuneStderr("design " + std::string(PETUNE_SOURCE_DIR) + "/examples/paper/problem.json" +
                   " --spec " + spec + " --out " + designed);
  EXPECT_EQ(o.status, 1) << o.out;
  EXPECT_NE(o.out.find("max_iterations = 1"), std::string::npos) << o.out;
  EXPECT_FALSE(fs::exists(designed));
  // --json says so too.
  const json j = json::parse(Petune("design " + problem + " --json").out);
  EXPECT_FALSE(j["success"].get<bool>());
  EXPECT_NE(j["reason"].get<std::string>().find("controllable"), std::string::npos);
}

}  // namespace
