// `--set NAME=VALUE` overrides (docs/design.md §5 parameter names).
#include <gtest/gtest.h>

#include <string>

#include "io_test_helpers.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/io/problem_io.hpp"

namespace petune::io {
namespace {

using nlohmann::json;
using testing::ExpectIdentical;
using testing::ExpectInputError;
using testing::ExpectParseError;
using testing::LoadExampleJson;

Problem WithOverride(const std::string& assignment) {
  json document = LoadExampleJson("paper");
  ApplyOverride(document, assignment);
  return ParseProblem(document);
}

void ExpectOverrideError(const std::string& assignment, const std::string& fragment) {
  json document = LoadExampleJson("paper");
  const json before = document;
  ExpectInputError([&] { ApplyOverride(document, assignment); }, "--set", fragment);
  EXPECT_EQ(document, before) << "a rejected override must not change the document";
}

TEST(Override, PerFollowerNameWithoutSuffixSetsAllFollowers) {
  const Problem problem = WithOverride("iota_S=1");
  for (const FollowerDesign& follower : problem.design.followers) {
    EXPECT_EQ(follower.iota_S, 1.0);
    EXPECT_EQ(follower.iota_v, 2.0);
  }
}

// Entries of design.followers that set the name themselves must not win.
TEST(Override, AllFollowersEvenWhenEntriesOverride) {
  json document = LoadExampleJson("heterogeneous");
  document["design"]["followers"][2]["sigma"] = 0.3;
  ApplyOverride(document, "sigma=0.7");
  const Problem problem = ParseProblem(document);
  for (const FollowerDesign& follower : problem.design.followers) EXPECT_EQ(follower.sigma, 0.7);

  document = LoadExampleJson("paper");  // design.followers is one object holding Ts
  ApplyOverride(document, "Ts=0.005");
  for (const FollowerDesign& follower : ParseProblem(document).design.followers) {
    EXPECT_EQ(follower.Ts, 0.005);
  }
}

TEST(Override, SuffixSetsOneFollowerOnly) {
  const Problem problem = WithOverride("sigma.3=0.5");
  Problem expected = PaperExampleProblem();
  expected.design.followers[2].sigma = 0.5;
  ExpectIdentical(problem, expected);
}

TEST(Override, SuffixThenSharedThenSuffix) {
  json document = LoadExampleJson("paper");
  ApplyOverride(document, "rho.2=0.25");
  ApplyOverride(document, "rho=0.5");  // all followers, including 2
  ApplyOverride(document, "rho.4=0");
  const Problem problem = ParseProblem(document);
  EXPECT_EQ(problem.design.followers[0].rho, 0.5);
  EXPECT_EQ(problem.design.followers[1].rho, 0.5);
  EXPECT_EQ(problem.design.followers[2].rho, 0.5);
  EXPECT_EQ(problem.design.followers[3].rho, 0.0);
}

TEST(Override, BooleanMatrixAndSimulationValues) {
  EXPECT_TRUE(WithOverride("petm_c=true").design.petm_c);

  const Problem gains = WithOverride("K=[[-6,-4]]");
  for (const FollowerDesign& follower : gains.design.followers) {
    EXPECT_EQ(follower.K, (Eigen::MatrixXd(1, 2) << -6, -4).finished());
  }
  const Problem one = WithOverride("L.2=[[-3],[-2]]");
  EXPECT_EQ(one.design.followers[1].L, (Eigen::MatrixXd(2, 1) << -3, -2).finished());
  EXPECT_EQ(one.design.followers[0].L, (Eigen::MatrixXd(2, 1) << -5, -5).finished());

  EXPECT_EQ(WithOverride("horizon=20").simulation.horizon, 20.0);
  EXPECT_EQ(WithOverride("mu2=4.5").design.mu2, 4.5);
  EXPECT_EQ(WithOverride("zeta1=0.3").theory.zeta1, 0.3);
  EXPECT_TRUE(WithOverride("derive_zeta2=true").theory.derive_zeta2);
  EXPECT_EQ(WithOverride("final_window=1").simulation.final_window, 1.0);
}

TEST(Override, BareWordsAreStrings) {
  EXPECT_EQ(WithOverride("trigger_rule=and").simulation.trigger_rule, TriggerRule::kAnd);
  EXPECT_EQ(WithOverride("trigger_rule=\"or\"").simulation.trigger_rule, TriggerRule::kOr);
  EXPECT_EQ(WithOverride("observer_input=omega").simulation.observer_input, ObserverInput::kOmega);
  EXPECT_EQ(WithOverride("petm_b_signal=output").simulation.petm_b_signal, PetmBSignal::kOutput);
}

TEST(Override, CreatesMissingSections) {
  json document = {{"system", LoadExampleJson("paper")["system"]}};
  ApplyOverride(document, "epsilon=0.02");
  ApplyOverride(document, "iota_psi.1=1.5");
  ApplyOverride(document, "horizon=10");
  const Problem problem = ParseProblem(document);
  EXPECT_EQ(problem.theory.epsilon, 0.02);
  EXPECT_EQ(problem.design.followers[0].iota_psi, 1.5);
  EXPECT_EQ(problem.design.followers[1].iota_psi, 2.0);
  EXPECT_EQ(problem.simulation.horizon, 10.0);
}

TEST(OverrideErrors, UnknownNameListsCloseMatches) {
  ExpectOverrideError("iota_s=1", "unknown parameter 'iota_s' (did you mean iota_S, iota_v");
  ExpectOverrideError("horizn=3", "(did you mean horizon?)");
  ExpectOverrideError("frobnicate=3", "unknown parameter 'frobnicate'");
  ExpectOverrideError("iota_s.2=1", "unknown parameter 'iota_s'");
}

TEST(OverrideErrors, FollowerOutOfRange) {
  ExpectOverrideError("sigma.9=0.5", "follower 9 does not exist (N = 4)");
  ExpectOverrideError("sigma.0=0.5", "follower 0 does not exist (N = 4)");
  ExpectOverrideError("sigma.x=0.5", "NAME.k with k a follower number");
  ExpectOverrideError("sigma.=0.5", "NAME.k");
}

TEST(OverrideErrors, SharedNameCannotAddressOneFollower) {
  ExpectOverrideError("mu1.2=3", "'mu1' is shared by all followers");
  ExpectOverrideError("horizon.1=3", "shared by all followers");
}

TEST(OverrideErrors, MalformedAssignment) {
  ExpectOverrideError("mu1", "expected NAME=VALUE, got 'mu1'");
  ExpectOverrideError("=3", "missing parameter name");
  ExpectOverrideError("mu1=", "missing value");
  ExpectOverrideError("K=[[-6,-4]", "not valid JSON");
  // Control characters are escaped: the message stays one line.
  ExpectOverrideError("T=1\n2", "'T=1\\n2': the value is not valid JSON");
  ExpectOverrideError("io\rta_S=1", "unknown parameter 'io\\rta_S'");
}

// The value's type and range are checked when the document is parsed.
TEST(OverrideErrors, ParseValidatesTheOverriddenValue) {
  json document = LoadExampleJson("paper");
  ApplyOverride(document, "T=-1");
  ExpectParseError(document, "design.T", "must be > 0, got -1");

  document = LoadExampleJson("paper");
  ApplyOverride(document, "trigger_rule=xor");
  ExpectParseError(document, "simulation.trigger_rule", "expected \"or\" or \"and\"");

  document = LoadExampleJson("paper");
  ApplyOverride(document, "sigma.2=\"big\"");
  ExpectParseError(document, "design.followers[1].sigma", "expected a number, got string");

  document = LoadExampleJson("paper");
  ApplyOverride(document, "gamma_v.3=-2");
  ExpectParseError(document, "design.followers[2].gamma_v", "must be >= 0");

  document = LoadExampleJson("paper");
  ApplyOverride(document, "K=[[-6,-4,1]]");
  ExpectParseError(document, "design.K", "expected 1x2, got 1x3");
}

}  // namespace
}  // namespace petune::io

namespace petune::io {
namespace {

// Overrides on documents of any shape: an InputError or success, nothing else.
TEST(OverrideErrors, MalformedDocumentsNeverCrash) {
  const nlohmann::json documents[] = {
      nullptr,
      nlohmann::json::array(),
      {{"design", 3}},
      {{"design", {{"followers", 3}}}, {"system", {{"followers", {1, 2}}}}},
      {{"design", {{"followers", {1, 2}}}}, {"system", {{"followers", {1, 2}}}}},
      {{"design", {{"followers", {{{"sigma", 1}}}}}}, {"system", {{"followers", {1, 2}}}}},
      {{"system", 3}},
      {{"simulation", "x"}, {"theory", {1}}},
  };
  const char* assignments[] = {"sigma=1",          "sigma.2=1",       "mu1=3",
                               "horizon=2",        "zeta1=1",         "K.1=[[1,2]]",
                               "trigger_rule=and", "sigma.99999999=1"};
  for (const nlohmann::json& original : documents) {
    for (const char* assignment : assignments) {
      nlohmann::json document = original;
      try {
        ApplyOverride(document, assignment);
      } catch (const InputError& error) {
        EXPECT_EQ(error.path(), "--set") << error.what();
      } catch (const std::exception& error) {
        ADD_FAILURE() << original.dump() << " " << assignment << ": " << error.what();
      }
    }
  }
}

}  // namespace
}  // namespace petune::io
