// Issue 14's input edges end to end: a problem file without K / L that the
// tuning spec frees is tuned from an announced start, simulate / check on it
// name the missing gain, and `petune design` computes missing gains, and on
// failure explains why and writes nothing. Issue 27: `petune design` on
// generated third-order plants, and the simulations it reports.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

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

// Issue 27: every generated third-order plant failed (the observer poles the
// design heads for are a nearly repeated triple, whose placement was
// refused). Chains and trees of 2, 5 and 16 followers are designed; the
// written gains put A_i + B_i K_i and A_i + L_i C_mi, computed here, at the
// poles the design reports, inside the box [−pole_limit, −decay_rate].
TEST_F(CliEdges, DesignsGeneratedThirdOrderChainsAndTrees) {
  for (const char* family : {"chain", "tree"}) {
    for (const int n : {2, 5, 16}) {
      const std::string what = std::string(family) + " of " + std::to_string(n);
      const std::string problem = (dir_ / "problem.json").string();
      const std::string designed = (dir_ / "designed.json").string();
      ASSERT_EQ(Petune("generate " + std::string(family) + " -N " + std::to_string(n) +
                       " --plant third-order -o " + problem)
                    .status,
                0)
          << what;
      const Output o = Petune("design " + problem + " --json --out " + designed);
      ASSERT_EQ(o.status, 0) << what << ": " << o.out;
      const json j = json::parse(o.out);
      const petune::Problem p = petune::io::LoadProblemFile(designed);
      ASSERT_EQ(p.system.N(), n) << what;
      for (int i = 0; i < n; ++i) {
        const auto& f = p.system.followers[i];
        const auto& d = p.design.followers[i];
        const Eigen::MatrixXd loops[2] = {f.A + f.B * d.K, f.A + d.L * f.Cm};
        const char* keys[2] = {"K_poles", "L_poles"};
        for (int gain = 0; gain < 2; ++gain) {
          const std::vector<double> want = j[keys[gain]][i].get<std::vector<double>>();
          ASSERT_EQ(want.size(), 3u) << what;
          const Eigen::VectorXcd ev =
              Eigen::EigenSolver<Eigen::MatrixXd>(loops[gain], false).eigenvalues();
          std::vector<bool> used(3, false);
          for (Eigen::Index k = 0; k < ev.size(); ++k) {
            EXPECT_LE(ev[k].real(), -0.5 + 1e-3) << what << ", follower " << i + 1;  // Hurwitz
            EXPECT_GE(ev[k].real(), -20 - 1e-3) << what << ", follower " << i + 1;
            // Matched to a requested pole: a repeated one scatters by ~1e-5.
            double best = 1e300;
            int best_l = -1;
            for (int l = 0; l < 3; ++l) {
              if (!used[l] && std::abs(ev[k] - want[l]) < best) {
                best = std::abs(ev[k] - want[l]);
                best_l = l;
              }
            }
            ASSERT_GE(best_l, 0);
            used[best_l] = true;
            EXPECT_LT(best, 1e-3 * std::max(1.0, std::abs(want[best_l])))
                << what << ", follower " << i + 1 << ", " << keys[gain] << " " << ev[k];
          }
        }
      }
    }
  }
}

// The numbers after "messages " and "convergence_time " in `line` (the
// convergence time NaN when it reads "none").
std::pair<double, double> MessagesAndConvergence(const std::string& line) {
  const auto number = [&](const std::string& key) {
    const std::size_t at = line.find(key);
    if (at == std::string::npos) return -1.0;
    const std::string rest = line.substr(at + key.size());
    return rest.rfind("none", 0) == 0 ? std::nan("") : std::stod(rest);
  };
  return {number("messages "), number("convergence_time ")};
}

// After a design, stdout has the start's and the design's messages and
// convergence times: those `petune simulate --json` reports for the
// starting and the written problem (issue 27). The paper's example, with
// the design spec of examples/paper.
TEST_F(CliEdges, DesignPrintsTheMessagesOfTheStartAndOfTheDesign) {
  const std::string problem = PETUNE_SOURCE_DIR "/examples/paper/problem.json";
  const std::string spec = PETUNE_SOURCE_DIR "/examples/paper/design.json";
  const std::string designed = (dir_ / "designed.json").string();
  const Output o = Petune("design " + problem + " --spec " + spec + " --out " + designed);
  ASSERT_EQ(o.status, 0) << o.out;
  const std::size_t at = o.out.find("\nstart: messages ");
  ASSERT_NE(at, std::string::npos) << o.out;
  const std::string line = o.out.substr(at + 1, o.out.find('\n', at + 1) - at - 1);
  const std::size_t split = line.find(";  designed: ");
  ASSERT_NE(split, std::string::npos) << line;
  const auto [start_messages, start_time] = MessagesAndConvergence(line.substr(0, split));
  const auto [messages, time] = MessagesAndConvergence(line.substr(split));
  const json start = json::parse(Petune("simulate --json " + problem).out)["metrics"];
  const json result = json::parse(Petune("simulate --json " + designed).out)["metrics"];
  EXPECT_EQ(start_messages, start["messages"].get<double>()) << line;
  EXPECT_NEAR(start_time, start["convergence_time"].get<double>(), 1e-5) << line;  // %g
  EXPECT_EQ(messages, result["messages"].get<double>()) << line;
  EXPECT_NEAR(time, result["convergence_time"].get<double>(), 1e-5) << line;
  EXPECT_NE(start_messages, messages) << line;  // two different runs
  // --json: the same, exactly.
  const json j = json::parse(Petune("design " + problem + " --spec " + spec + " --json").out);
  EXPECT_EQ(j["messages_start"], start["messages"]);
  EXPECT_EQ(j["convergence_time_start"], start["convergence_time"]);
  EXPECT_EQ(j["messages"], result["messages"]);
  EXPECT_EQ(j["convergence_time"], result["convergence_time"]);
  EXPECT_TRUE(j["not_simulated"].empty()) << j["not_simulated"];
  // A start without gains is not simulated, and says so.
  const std::string partial = Write("partial.json", ProblemWithoutGains());
  const Output q = Petune("design " + partial);
  ASSERT_EQ(q.status, 0) << q.out;
  EXPECT_NE(q.out.find("\nstart: no gains (not simulated);  designed: messages "),
            std::string::npos)
      << q.out;
  const json k = json::parse(Petune("design " + partial + " --json").out);
  EXPECT_TRUE(k["messages_start"].is_null());
  EXPECT_TRUE(k["messages"].is_number_integer());
  EXPECT_EQ(k["not_simulated"]["start"], "no gains (not simulated)");
}

}  // namespace
