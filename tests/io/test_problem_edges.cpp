// The problem file's rough edges (issue 14): errors about one follower name
// it as the paper does, and K / L default to the paper's only on the paper's
// own plants; a caller that computes the gains may parse without them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "io_test_helpers.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/io/problem_io.hpp"

namespace petune::io {
namespace {

using nlohmann::json;
using testing::ExpectInputError;
using testing::Heterogeneous;
using testing::Paper;

// The InputError of parsing `document`: path() and what().
std::pair<std::string, std::string> ErrorOf(const json& document,
                                            const ParseOptions& options = {}) {
  try {
    (void)ParseProblem(document, options);
  } catch (const InputError& error) {
    return {error.path(), error.what()};
  }
  ADD_FAILURE() << "no InputError";
  return {"", ""};
}

bool StartsWith(const std::string& text, const std::string& prefix) {
  return text.rfind(prefix, 0) == 0;
}

// The paper's follower 3 plant with another damping: the paper's size, not
// one of its plants (delta_3 = -0.5 in the paper).
json WithNonPaperFollower3(json document) {
  document["system"]["followers"][2]["A"] = {{0, 1}, {0, -0.35}};
  return document;
}

// --- follower numbering ----------------------------------------------------

TEST(FollowerNumbering, SystemAndDesignErrorsNameTheFollowerAfterTheJsonPath) {
  json document = Heterogeneous();
  document["system"]["followers"][1]["x0"] = {0.3, 0.0};  // n = 3
  auto [path, what] = ErrorOf(document);
  EXPECT_EQ(path, "system.followers[1].x0");  // JSON's index kept
  EXPECT_TRUE(StartsWith(what, "system.followers[1].x0 (follower 2): expected 3 entries")) << what;

  document = Heterogeneous();
  document["design"]["followers"][0]["K"] = {{-5, -5, 0}};
  std::tie(path, what) = ErrorOf(document);
  EXPECT_EQ(path, "design.followers[0].K");
  EXPECT_TRUE(StartsWith(what, "design.followers[0].K (follower 1): expected 1x2, got 1x3"))
      << what;

  // A parse-time error (not Validate's) too: a ragged row.
  document = Heterogeneous();
  document["system"]["followers"][2]["A"] = {{0, 1}, {0}};
  std::tie(path, what) = ErrorOf(document);
  EXPECT_EQ(path, "system.followers[2].A[1]");
  EXPECT_TRUE(StartsWith(what, "system.followers[2].A[1] (follower 3): ragged matrix")) << what;

  document = Paper();
  document["simulation"]["initial_estimates"] =
      json::array({json::object(), json::object(), json::object(), {{"x_hat", {1, 2, 3}}}});
  std::tie(path, what) = ErrorOf(document);
  EXPECT_EQ(path, "simulation.initial_estimates[3].x_hat");
  EXPECT_TRUE(StartsWith(what, "simulation.initial_estimates[3].x_hat (follower 4): ")) << what;
}

// A shared value that does not fit one follower: the path is where the file
// sets it, the follower is the one it does not fit.
TEST(FollowerNumbering, ASharedValueNamesTheFollowerItDoesNotFit) {
  json document = Heterogeneous();
  document["design"]["followers"] = {{"K", {{-5, -5}}}, {"L", {{-5}, {-5}}}};  // one object for all
  const auto [path, what] = ErrorOf(document);
  EXPECT_EQ(path, "design.followers.K");
  EXPECT_TRUE(StartsWith(what, "design.followers.K (follower 2): expected 2x3, got 1x2")) << what;
}

TEST(FollowerNumbering, ErrorsAboutNoFollowerAreUnchanged) {
  json document = Paper();
  document["design"]["T"] = -1;
  const auto [path, what] = ErrorOf(document);
  EXPECT_EQ(path, "design.T");
  EXPECT_TRUE(StartsWith(what, "design.T: must be > 0")) << what;
  EXPECT_EQ(what.find("(follower"), std::string::npos) << what;
}

TEST(FollowerNumbering, DuplicateKeyInAFollowerEntry) {
  const std::string file = (std::filesystem::temp_directory_path() /
                            ("petune_edges_" + std::to_string(::getpid()) + ".json"))
                               .string();
  std::ofstream(file) << R"({"design": {"followers": [{}, {"sigma": 1, "sigma": 2}]}})";
  ExpectInputError([&] { (void)ReadJsonFile(file); }, "design.followers[1].sigma", "duplicate key");
  try {
    (void)ReadJsonFile(file);
  } catch (const InputError& error) {
    EXPECT_TRUE(StartsWith(error.what(), "design.followers[1].sigma (follower 2): duplicate key"))
        << error.what();
  }
  std::remove(file.c_str());
}

// --- defaults that do not fit a plant --------------------------------------

TEST(PaperGains, DefaultOnThePapersPlants) {
  json document = Paper();
  document["design"]["followers"].erase("K");
  document["design"]["followers"].erase("L");
  const Problem problem = ParseProblem(document);
  // The paper's K = [-5 -5], L = [-5; -5] (Section 4), independent of the code's constant.
  for (const FollowerDesign& d : problem.design.followers) {
    EXPECT_EQ(d.K, (Eigen::MatrixXd(1, 2) << -5, -5).finished());
    EXPECT_EQ(d.L, (Eigen::MatrixXd(2, 1) << -5, -5).finished());
  }
  EXPECT_TRUE(MissingGains(problem).empty());
}

// The paper's size is not the paper's plant: its gains are not assumed.
TEST(PaperGains, RefusedOnAPlantOfThePapersSizeThatIsNotThePapers) {
  json document = WithNonPaperFollower3(Paper());
  document["design"]["followers"].erase("K");
  auto [path, what] = ErrorOf(document);
  EXPECT_EQ(path, "design.followers[2].K");
  EXPECT_TRUE(StartsWith(what, "design.followers[2].K (follower 3): required for this plant"))
      << what;
  // It says what to give and how else to get one.
  for (const char* fragment : {"1x2", "A + B K Hurwitz", "petune design", "K_poles"})
    EXPECT_NE(what.find(fragment), std::string::npos) << fragment << " not in: " << what;

  document = WithNonPaperFollower3(Paper());
  document["design"]["followers"].erase("L");
  std::tie(path, what) = ErrorOf(document);
  EXPECT_EQ(path, "design.followers[2].L");
  for (const char* fragment : {"(follower 3)", "2x1", "A + L Cm Hurwitz", "L_kalman"})
    EXPECT_NE(what.find(fragment), std::string::npos) << fragment << " not in: " << what;

  // Given for that follower only, the file parses: the others keep the default.
  document = WithNonPaperFollower3(Paper());
  document["design"]["followers"] = json::array(
      {json::object(), json::object(), {{"K", {{-4, -3}}}, {"L", {{-6}, {-7}}}}, json::object()});
  const Problem problem = ParseProblem(document);
  EXPECT_EQ(problem.design.followers[2].K, (Eigen::MatrixXd(1, 2) << -4, -3).finished());
  EXPECT_EQ(problem.design.followers[3].K, (Eigen::MatrixXd(1, 2) << -5, -5).finished());
}

// A system error is reported before a missing gain (the gain's size follows
// from the system).
TEST(PaperGains, SystemErrorsComeFirst) {
  json document = WithNonPaperFollower3(Paper());
  document["design"]["followers"].erase("K");
  document["system"]["followers"][3]["x0"] = {1, 2, 3};
  EXPECT_EQ(ErrorOf(document).first, "system.followers[3].x0");
}

TEST(MissingGains, AllowedLeavesThemEmptyAndListsThem) {
  json document = WithNonPaperFollower3(Heterogeneous());
  document["design"]["followers"][2].erase("K");
  document["design"]["followers"][2].erase("L");
  document["design"]["followers"][1].erase("L");  // the 3-state, 2-input follower
  ParseOptions options;
  options.allow_missing_gains = true;
  const Problem problem = ParseProblem(document, options);
  const std::vector<MissingGain> missing = MissingGains(problem);
  ASSERT_EQ(missing.size(), 3u);
  EXPECT_EQ(missing[0].Path(), "design.followers[1].L");
  EXPECT_EQ(missing[1].Path(), "design.followers[2].K");
  EXPECT_EQ(missing[2].Path(), "design.followers[2].L");
  EXPECT_EQ(problem.design.followers[2].K.size(), 0);
  EXPECT_EQ(problem.design.followers[1].K.rows(), 2);  // given, kept

  // RequireGains refuses it exactly as the strict parse does.
  const auto [path, what] = ErrorOf(document);
  ExpectInputError([&] { RequireGains(problem); }, path);
  try {
    RequireGains(problem);
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()), what);
  }
  EXPECT_EQ(path, "design.followers[1].L");
  EXPECT_NE(what.find("(follower 2)"), std::string::npos) << what;
  EXPECT_NE(what.find("3x2"), std::string::npos) << what;  // n x ny of follower 2
}

// Allowing missing gains relaxes nothing else: a given gain of a wrong size
// (an empty one included) is still refused.
TEST(MissingGains, AllowedStillChecksEverythingElse) {
  ParseOptions options;
  options.allow_missing_gains = true;
  json document = WithNonPaperFollower3(Paper());
  document["design"]["followers"] =
      json::array({json::object(), json::object(), json::object(), {{"K", json::array()}}});
  const auto [path, what] = ErrorOf(document, options);
  EXPECT_EQ(path, "design.followers[3].K");
  EXPECT_NE(what.find("expected 1x2, got 0x0"), std::string::npos) << what;

  document = WithNonPaperFollower3(Paper());
  document["design"]["followers"].erase("K");
  document["design"]["mu1"] = 0;
  EXPECT_EQ(ErrorOf(document, options).first, "design.mu1");
}

}  // namespace
}  // namespace petune::io
