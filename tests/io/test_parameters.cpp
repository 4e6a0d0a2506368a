// The parameter table: the names docs/design.md §5 promises, and that each entry
// really addresses the field it claims (through --set and the parser).
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>

#include "io_test_helpers.hpp"
#include "petune/io/choices.hpp"
#include "petune/io/parameters.hpp"
#include "petune/io/problem_io.hpp"

namespace petune::io {
namespace {

using nlohmann::json;
using testing::LoadExampleJson;

TEST(Parameters, HasEveryNameOfTheDesign) {
  const char* names[] = {"mu1",
                         "mu2",
                         "kappa",
                         "iota_S",
                         "gamma_S",
                         "iota_v",
                         "gamma_v",
                         "iota_S_bar",
                         "iota_v_bar",
                         "iota_psi",
                         "gamma_psi",
                         "iota_psi_bar",
                         "petm_c",
                         "iota_omega",
                         "gamma_omega",
                         "iota_omega_bar",
                         "T",
                         "sigma",
                         "rho",
                         "Ts",
                         "K",
                         "L",
                         "horizon",
                         "trigger_rule",
                         "observer_input",
                         "epsilon",
                         "zeta1",
                         "zeta2",
                         "zeta3",
                         "petm_b_signal",
                         "max_step",
                         "convergence_tol",
                         "final_window",
                         "step_limit",
                         "memory_limit",
                         "measurement_noise",
                         "noise_distribution",
                         "noise_seed",
                         "loss_b",
                         "loss_c",
                         "loss_seed",
                         "loss_a",
                         "delay_a",
                         "delay_b",
                         "delay_c",
                         "delay_distribution",
                         "delay_seed",
                         "derive_zeta2"};
  for (const char* name : names) EXPECT_NE(FindParameter(name), nullptr) << name;
  EXPECT_EQ(Parameters().size(), std::size(names));
  std::set<std::string_view> unique;
  for (const Parameter& parameter : Parameters()) {
    EXPECT_TRUE(unique.insert(parameter.name).second) << parameter.name;
    EXPECT_FALSE(parameter.description.empty()) << parameter.name;
  }
  EXPECT_EQ(FindParameter("iota_s"), nullptr);  // case-sensitive
}

TEST(Parameters, SharedAndPerFollowerScopes) {
  for (const char* name : {"mu1", "mu2", "kappa", "T", "petm_c"}) {
    EXPECT_EQ(FindParameter(name)->scope, ParameterScope::kDesignShared) << name;
  }
  for (const char* name : {"sigma", "rho", "Ts", "K", "L", "iota_S", "gamma_omega"}) {
    EXPECT_EQ(FindParameter(name)->scope, ParameterScope::kPerFollower) << name;
  }
  EXPECT_EQ(FindParameter("horizon")->scope, ParameterScope::kSimulation);
  EXPECT_EQ(FindParameter("zeta2")->scope, ParameterScope::kTheory);
  EXPECT_EQ(SectionName(ParameterScope::kTheory), "theory");
}

// Exactly the member pointer matching scope and kind is set.
TEST(Parameters, MemberPointersMatchScopeAndKind) {
  for (const Parameter& p : Parameters()) {
    const int set = (p.design_number != nullptr) + (p.design_flag != nullptr) +
                    (p.follower_number != nullptr) + (p.follower_matrix != nullptr) +
                    (p.simulation_number != nullptr) + (p.theory_number != nullptr) +
                    (p.theory_flag != nullptr);
    if (p.kind == ParameterKind::kChoice) {
      EXPECT_EQ(set, 0) << p.name;
      EXPECT_FALSE(p.choices.empty()) << p.name;
      continue;
    }
    EXPECT_EQ(set, 1) << p.name;
    switch (p.scope) {
      case ParameterScope::kDesignShared:
        EXPECT_TRUE(p.kind == ParameterKind::kNumber ? p.design_number != nullptr
                                                     : p.design_flag != nullptr)
            << p.name;
        break;
      case ParameterScope::kPerFollower:
        EXPECT_TRUE(p.kind == ParameterKind::kNumber ? p.follower_number != nullptr
                                                     : p.follower_matrix != nullptr)
            << p.name;
        break;
      case ParameterScope::kSimulation:
        EXPECT_NE(p.simulation_number, nullptr) << p.name;
        break;
      case ParameterScope::kTheory:
        EXPECT_TRUE(p.kind == ParameterKind::kNumber ? p.theory_number != nullptr
                                                     : p.theory_flag != nullptr)
            << p.name;
        break;
    }
  }
}

// Each number parameter set through --set lands in the field its pointer names.
TEST(Parameters, OverrideReachesTheFieldTheTableNames) {
  for (const Parameter& p : Parameters()) {
    if (p.kind != ParameterKind::kNumber) continue;
    json document = LoadExampleJson("paper");
    // Valid for every number parameter (a step limit is at least one step,
    // a seed an integer).
    const bool integer = p.name == "step_limit" || p.name == "memory_limit" ||
                         p.name == "noise_seed" || p.name == "loss_seed" || p.name == "delay_seed";
    const double value = p.name == "rho" ? 0.0 : integer ? 375.0 : 0.375;
    const std::string target =
        p.scope == ParameterScope::kPerFollower ? std::string(p.name) + ".2" : std::string(p.name);
    ApplyOverride(document, target + "=" + std::to_string(value));
    const Problem problem = ParseProblem(document);
    if (p.design_number) {
      EXPECT_EQ(problem.design.*p.design_number, value) << p.name;
    } else if (p.simulation_number) {
      EXPECT_EQ(problem.simulation.*p.simulation_number, value) << p.name;
    } else if (p.theory_number) {
      EXPECT_EQ(problem.theory.*p.theory_number, value) << p.name;
    } else {
      ASSERT_NE(p.follower_number, nullptr) << p.name;
      EXPECT_EQ(problem.design.followers[1].*p.follower_number, value) << p.name;
      EXPECT_NE(problem.design.followers[0].*p.follower_number, value) << p.name;
    }
  }
}

// The table's choices are exactly the strings the parser accepts.
TEST(Parameters, EveryChoiceParses) {
  for (const Parameter& p : Parameters()) {
    for (std::string_view choice : p.choices) {
      json document = LoadExampleJson("paper");
      ApplyOverride(document, std::string(p.name) + "=" + std::string(choice));
      EXPECT_NO_THROW((void)ParseProblem(document)) << p.name << "=" << choice;
      const json exported = ProblemToJson(ParseProblem(document));
      EXPECT_EQ(exported["simulation"][std::string(p.name)], std::string(choice));
    }
  }
}

// Each choice enum's table: distinct spellings, every value once, and
// ToString / FromString inverse to each other.
template <typename Enum>
void ExpectRoundTrips(const char* what) {
  std::set<std::string_view> names;
  std::set<Enum> values;
  for (const ChoiceEntry<Enum>& e : ChoiceTable<Enum>::entries) {
    EXPECT_TRUE(names.insert(e.name).second) << what << ": " << e.name;
    EXPECT_TRUE(values.insert(e.value).second) << what << ": " << e.name;
    EXPECT_EQ(ToString(e.value), e.name) << what;
    Enum back{};
    ASSERT_TRUE(FromString(e.name, &back)) << what << ": " << e.name;
    EXPECT_EQ(back, e.value) << what << ": " << e.name;
  }
  Enum untouched = ChoiceTable<Enum>::entries[1].value;
  EXPECT_FALSE(FromString("no such choice", &untouched)) << what;
  EXPECT_EQ(untouched, ChoiceTable<Enum>::entries[1].value) << what;
}

TEST(Choices, EveryChoiceRoundTrips) {
  ExpectRoundTrips<TriggerRule>("trigger_rule");
  ExpectRoundTrips<ObserverInput>("observer_input");
  ExpectRoundTrips<PetmBSignal>("petm_b_signal");
  ExpectRoundTrips<NoiseDistribution>("noise_distribution");
  ExpectRoundTrips<DelayDistribution>("delay_distribution");
}

TEST(ClosestNames, CaseEditDistanceAndPrefix) {
  const std::vector<std::string> close = ClosestNames("iota_s");
  ASSERT_FALSE(close.empty());
  EXPECT_EQ(close.front(), "iota_S");
  EXPECT_NE(std::find(close.begin(), close.end(), "iota_v"), close.end());

  EXPECT_EQ(ClosestNames("horizn"), std::vector<std::string>{"horizon"});
  const std::vector<std::string> prefixed = ClosestNames("converge");
  EXPECT_EQ(prefixed, std::vector<std::string>{"convergence_tol"});
  EXPECT_TRUE(ClosestNames("frobnicate").empty());
  EXPECT_LE(ClosestNames("iota").size(), 5u);
  const std::vector<std::string> near_mu1 = ClosestNames("mu1");  // mu2, not mu1 itself
  EXPECT_EQ(std::find(near_mu1.begin(), near_mu1.end(), "mu1"), near_mu1.end());
  EXPECT_NE(std::find(near_mu1.begin(), near_mu1.end(), "mu2"), near_mu1.end());
  EXPECT_EQ(JoinNames({"a", "b"}), "a, b");
}

}  // namespace
}  // namespace petune::io
