// Issue 14's tuning edges: a problem file may leave out a gain its spec
// frees (the start then takes the parameterisation at the middle of its
// bounds, or its initial values), a second owner of a gain names the first,
// and `petune design` computes gains the file leaves out and explains a
// failure.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "petune/core/errors.hpp"
#include "petune/io/problem_io.hpp"
// Closed-loop eigenvalues: Eigen's decompositions compiled once, in petune::core.
#include "petune/core/internal/eigen_solvers.hpp"
#include "petune/design/design.hpp"
#include "petune/theory/parameterisation.hpp"
#include "petune/theory/theory.hpp"
#include "petune/tuning/space.hpp"
#include "petune/tuning/spec.hpp"

namespace petune::tuning {
namespace {

using nlohmann::json;

// The paper's example with follower 3's plant changed (its size, not one of
// its plants) and that follower's K and L left out.
json ProblemWithoutGains3() {
  json document = io::ReadJsonFile(PETUNE_SOURCE_DIR "/examples/paper/problem.json");
  document["system"]["followers"][2]["A"] = {{0, 1}, {0, -0.35}};
  document["design"]["followers"] = json::array({{{"K", {{-5, -5}}}, {"L", {{-5}, {-5}}}},
                                                 {{"K", {{-5, -5}}}, {"L", {{-5}, {-5}}}},
                                                 json::object(),
                                                 {{"K", {{-5, -5}}}, {"L", {{-5}, {-5}}}}});
  return document;
}

Problem Partial(const json& document) {
  io::ParseOptions options;
  options.allow_missing_gains = true;
  return io::ParseProblem(document, options);
}

TuningSpec Spec(const json& parameters, const Problem& problem) {
  return ParseTuningSpec({{"parameters", parameters}, {"objective", {{"minimize", "messages"}}}},
                         problem);
}

std::vector<double> SortedRealEigenvalues(const Eigen::MatrixXd& M) {
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
  std::vector<double> re;
  for (Eigen::Index k = 0; k < ev.size(); ++k) {
    EXPECT_NEAR(ev[k].imag(), 0.0, 1e-9);
    re.push_back(ev[k].real());
  }
  std::sort(re.begin(), re.end());
  return re;
}

double Abscissa(const Eigen::MatrixXd& M) {
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
  double a = -INFINITY;
  for (Eigen::Index k = 0; k < ev.size(); ++k) a = std::max(a, ev[k].real());
  return a;
}

std::string WhatOf(const std::function<void()>& action) {
  try {
    action();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// --- item 5: the other owner of a gain is named ------------------------------

TEST(SpecOwners, ASecondGainParameterNamesTheFirst) {
  const Problem problem = io::LoadProblemFile(PETUNE_SOURCE_DIR "/examples/paper/problem.json");
  const json parameters = json::array({{{"name", "iota_psi"}, {"lower", 0.1}, {"upper", 10}},
                                       {{"name", "K_poles"}, {"lower", -8}, {"upper", -1}},
                                       {{"name", "K_lqr"}, {"lower", 0.1}, {"upper", 10}}});
  const std::string what = WhatOf([&] { (void)Spec(parameters, problem); });
  EXPECT_EQ(what.rfind("parameters[2].name: 'K' is already set by parameters[1] ('K_poles')", 0),
            0u)
      << what;
  const json periods = json::array({{{"name", "Ts_fraction"}, {"lower", 0.1}, {"upper", 0.9}},
                                    {{"name", "Ts"}, {"lower", 0.001}, {"upper", 0.01}}});
  const std::string what2 = WhatOf([&] { (void)Spec(periods, problem); });
  EXPECT_NE(what2.find("'Ts' is already set by parameters[0] ('Ts_fraction')"), std::string::npos)
      << what2;
}

// --- items 3 and 4: a gain the spec frees may be left out ------------------

TEST(StartingGains, PolesSpreadOverTheMiddleOfTheBounds) {
  const Problem partial = Partial(ProblemWithoutGains3());
  ASSERT_EQ(io::MissingGains(partial).size(), 2u);
  const TuningSpec spec =
      Spec(json::array({{{"name", "K_poles"}, {"lower", -7}, {"upper", -1}, {"per_follower", true}},
                        {{"name", "L_poles"},
                         {"lower", -100},
                         {"upper", -1},
                         {"scale", "log"},
                         {"followers", {3}}}}),
           partial);
  std::vector<std::string> notes;
  const Problem start = WithStartingGains(partial, spec.parameters, &notes);
  const FollowerModel& f = start.system.followers[2];
  const FollowerDesign& d = start.design.followers[2];
  // Linear bounds [-7, -1], n = 2: the poles at 1/3 and 2/3 of the range.
  const std::vector<double> k_poles = SortedRealEigenvalues(f.A + f.B * d.K);
  EXPECT_NEAR(k_poles[0], -5.0, 1e-7);
  EXPECT_NEAR(k_poles[1], -3.0, 1e-7);
  // Log bounds: |pole| from 1 to 100 at 1/3 and 2/3 in log10: 10^(2/3), 10^(4/3).
  const std::vector<double> l_poles = SortedRealEigenvalues(f.A + d.L * f.Cm);
  EXPECT_NEAR(l_poles[0], -std::pow(10.0, 4.0 / 3.0), 1e-6);
  EXPECT_NEAR(l_poles[1], -std::pow(10.0, 2.0 / 3.0), 1e-6);
  // The given gains are kept.
  EXPECT_EQ(start.design.followers[0].K, partial.design.followers[0].K);
  // Announced, naming the gain, the follower and the parameter.
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_NE(notes[0].find("design.followers[2].K (follower 3)"), std::string::npos) << notes[0];
  EXPECT_NE(notes[0].find("parameters[0] ('K_poles')"), std::string::npos) << notes[0];
  EXPECT_NE(notes[1].find("design.followers[2].L (follower 3)"), std::string::npos) << notes[1];
  // The search's starting point is that design: Initial() decodes to it.
  const ParameterSpace space(start, spec.parameters);
  const Problem decoded = space.Decode(space.Initial());
  EXPECT_LT((decoded.design.followers[2].K - d.K).norm(), 1e-6);
  EXPECT_LT((decoded.design.followers[2].L - d.L).norm(), 1e-6);
}

TEST(StartingGains, LqrAndKalmanAtTheCentreOrTheInitialValues) {
  const Problem partial = Partial(ProblemWithoutGains3());
  const TuningSpec spec = Spec(
      json::array({{{"name", "K_lqr"}, {"lower", 0.1}, {"upper", 10}, {"scale", "log"}},
                   {{"name", "L_kalman"}, {"lower", 1}, {"upper", 3}, {"initial", {2.5, 1.5}}}}),
      partial);
  const Problem start = WithStartingGains(partial, spec.parameters);
  const FollowerModel& f = start.system.followers[2];
  // Log scale: the geometric centre, q = 1; R = I.
  const Eigen::MatrixXd K =
      theory::LqrGain(f.A, f.B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1));
  EXPECT_LT((start.design.followers[2].K - K).norm(), 1e-9);
  const Eigen::VectorXd w = (Eigen::VectorXd(2) << 2.5, 1.5).finished();
  const Eigen::MatrixXd L =
      theory::KalmanGain(f.A, f.Cm, w.asDiagonal(), Eigen::MatrixXd::Identity(1, 1));
  EXPECT_LT((start.design.followers[2].L - L).norm(), 1e-9);
  EXPECT_LT(Abscissa(f.A + f.B * start.design.followers[2].K), 0.0);
}

// Entries are not Hurwitz by construction: a centre that is not is refused.
TEST(StartingGains, EntriesOnlyWhenTheCentreIsHurwitz) {
  const Problem partial = Partial(ProblemWithoutGains3());
  const json kalman = {{"name", "L_kalman"}, {"lower", 1}, {"upper", 3}};
  const TuningSpec good = Spec(json::array({{{"name", "K"}, {"lower", -8}, {"upper", -2}}, kalman}),
                               partial);  // K = [-5 -5]
  const Problem start = WithStartingGains(partial, good.parameters);
  EXPECT_EQ(start.design.followers[2].K, (Eigen::MatrixXd(1, 2) << -5, -5).finished());

  const TuningSpec bad =
      Spec(json::array({{{"name", "K"}, {"lower", 1}, {"upper", 3}}, kalman}), partial);  // [2 2]
  const std::string what = WhatOf([&] { (void)WithStartingGains(partial, bad.parameters); });
  EXPECT_EQ(what.rfind("design.followers[2].K (follower 3): missing, and parameters[0] ('K')", 0),
            0u)
      << what;
  EXPECT_NE(what.find("not Hurwitz"), std::string::npos) << what;
}

TEST(StartingGains, AGainNoParameterSetsIsRefused) {
  const Problem partial = Partial(ProblemWithoutGains3());
  // K is freed, L is not: the error is about L, and says what to do.
  const TuningSpec k_only =
      Spec(json::array({{{"name", "K_poles"}, {"lower", -7}, {"upper", -1}}}), partial);
  std::string what = WhatOf([&] { (void)WithStartingGains(partial, k_only.parameters); });
  EXPECT_EQ(what.rfind("design.followers[2].L (follower 3): required for this plant", 0), 0u)
      << what;
  EXPECT_NE(what.find("L_poles"), std::string::npos) << what;
  // Freed for other followers only.
  const TuningSpec others =
      Spec(json::array({{{"name", "K_poles"}, {"lower", -7}, {"upper", -1}, {"followers", {1, 2}}},
                        {{"name", "L_poles"}, {"lower", -7}, {"upper", -1}}}),
           partial);
  what = WhatOf([&] { (void)WithStartingGains(partial, others.parameters); });
  EXPECT_EQ(what.rfind("design.followers[2].K (follower 3): required", 0), 0u) << what;
  // A parameter space is never built on a problem without its gains.
  what = WhatOf([&] { const ParameterSpace space(partial, k_only.parameters); });
  EXPECT_EQ(what.rfind("design.followers[2].K (follower 3): required", 0), 0u) << what;
}

// --- `petune design` ---------------------------------------------------------

// The design sets every gain, so the file may leave them out; the result is
// certified and meets the decay rate.
TEST(DesignEdges, ComputesGainsTheFileLeavesOut) {
  const Problem partial = Partial(ProblemWithoutGains3());
  DesignOptions options;
  options.decay_rate = 0.8;
  const DesignSummary s = DesignFromTheory(partial, options);
  ASSERT_TRUE(s.success) << s.status << ": " << s.reason;
  EXPECT_TRUE(s.reason.empty());
  EXPECT_TRUE(theory::Certify(s.problem).certified);
  for (int i = 0; i < s.problem.system.N(); ++i) {
    const FollowerModel& f = s.problem.system.followers[i];
    const FollowerDesign& d = s.problem.design.followers[i];
    EXPECT_LE(Abscissa(f.A + f.B * d.K), -options.decay_rate + 1e-6) << "follower " << i + 1;
    EXPECT_LE(Abscissa(f.A + d.L * f.Cm), -options.decay_rate + 1e-6) << "follower " << i + 1;
  }
}

// Two inputs, the second unused, and B's first column reaching only x1:
// x2' = delta_i x2 is a stable mode no input reaches (stabilisable, so a
// valid problem), and pole placement of all n poles is impossible.
TEST(DesignEdges, AModeNoInputReachesIsExplainedNotDesigned) {
  json document = io::ReadJsonFile(PETUNE_SOURCE_DIR "/examples/paper/problem.json");
  for (json& f : document["system"]["followers"]) f["B"] = {{1, 0}, {0, 0}};
  document["design"]["followers"]["K"] = {{-5, 0}, {0, 0}};
  const Problem problem = io::ParseProblem(document);
  const DesignSummary s = DesignFromTheory(problem, DesignOptions{});
  EXPECT_FALSE(s.success);
  // Follower 1's uncontrolled mode is its delta_1 = -0.3 (the paper's).
  for (const char* fragment : {"follower 1", "(A_i, B_i) controllable", "-0.3", "K_lqr"})
    EXPECT_NE(s.reason.find(fragment), std::string::npos) << fragment << " not in: " << s.reason;
}

TEST(DesignEdges, AnIpoptFailureHasAReason) {
  const Problem problem = io::LoadProblemFile(PETUNE_SOURCE_DIR "/examples/paper/problem.json");
  DesignOptions options;
  options.max_iterations = 1;  // the paper's example needs ~20
  const DesignSummary s = DesignFromTheory(problem, options);
  EXPECT_FALSE(s.success);
  EXPECT_NE(s.reason.find("max_iterations = 1"), std::string::npos) << s.reason;
  EXPECT_NE(s.reason.find("Maximum_Iterations_Exceeded"), std::string::npos) << s.reason;
}

}  // namespace
}  // namespace petune::tuning
