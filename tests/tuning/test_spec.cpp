#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/design/design.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/objectives/design_quantities.hpp"
#include "petune/objectives/units.hpp"
#include "petune/theory/theory.hpp"
#include "petune/tuning/pareto.hpp"
#include "petune/tuning/simulation_problem.hpp"
#include "petune/tuning/space.hpp"
#include "petune/tuning/spec.hpp"
#include "petune/tuning/tuner.hpp"

namespace petune::tuning {
namespace {

using nlohmann::json;

json Minimal() {
  return json::parse(R"({
    "parameters": [{"name": "iota_psi", "lower": 0.1, "upper": 10, "scale": "log"}],
    "objective": {"minimize": "messages", "constraints": ["convergence_time <= baseline"]}
  })");
}

std::string ErrorOf(const json& spec) {
  try {
    ParseTuningSpec(spec, PaperExampleProblem());
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Spec, ParsesMinimalAndExamples) {
  const TuningSpec s = ParseTuningSpec(Minimal(), PaperExampleProblem());
  EXPECT_EQ(s.parameters.size(), 1u);
  EXPECT_EQ(s.objective.constraints.size(), 1u);
  EXPECT_TRUE(s.objective.constraints[0].baseline);
  EXPECT_EQ(s.method.name, "cobyla");
  const Problem paper = io::LoadProblemFile(PETUNE_SOURCE_DIR "/examples/paper/problem.json");
  const TuningSpec t =
      ParseTuningSpec(io::ReadJsonFile(PETUNE_SOURCE_DIR "/examples/paper/tune.json"), paper);
  EXPECT_GT(t.parameters.size(), 5u);
  // The robust example (docs/robustness.md): damping spread, 90 % quantile.
  const TuningSpec r =
      ParseTuningSpec(io::ReadJsonFile(PETUNE_SOURCE_DIR "/examples/paper/robust.json"), paper);
  EXPECT_EQ(r.scenarios.aggregate, objectives::Aggregate::kQuantile);
  EXPECT_EQ(r.scenarios.A_relative_spread(1, 1), 0.1);
  EXPECT_EQ(r.scenarios.A_relative_spread(0, 1), 0.0);
}

TEST(Spec, ErrorsNameTheField) {
  json j = Minimal();
  j["parameters"][0]["upper"] = 0.01;
  EXPECT_EQ(ErrorOf(j).rfind("parameters[0].upper:", 0), 0u) << ErrorOf(j);
  j = Minimal();
  j["parameters"][0]["name"] = "iota_sp";
  EXPECT_NE(ErrorOf(j).find("parameters[0].name:"), std::string::npos);
  j = Minimal();
  j["objective"]["constraints"][0] = "convergence_tim <= 3";
  EXPECT_EQ(ErrorOf(j).rfind("objective.constraints[0]:", 0), 0u) << ErrorOf(j);
  EXPECT_NE(ErrorOf(j).find("convergence_time"), std::string::npos);  // suggestion
  j = Minimal();
  j["objective"]["constraints"][0] = "final_error < 0.01";
  EXPECT_EQ(ErrorOf(j).rfind("objective.constraints[0]:", 0), 0u);
  j = Minimal();
  j["method"] = {{"name", "cobila"}};
  EXPECT_EQ(ErrorOf(j).rfind("method.name:", 0), 0u);
  j = Minimal();
  j["budgett"] = 3;
  EXPECT_EQ(ErrorOf(j).rfind("budgett:", 0), 0u);
  j = Minimal();
  j["budget"] = 0;
  EXPECT_EQ(ErrorOf(j).rfind("budget:", 0), 0u);
  j = Minimal();
  j["parameters"].push_back({{"name", "mu1"}, {"lower", 1}, {"upper", 5}, {"per_follower", true}});
  EXPECT_EQ(ErrorOf(j).rfind("parameters[1].per_follower:", 0), 0u);
  j = Minimal();
  j["parameters"].push_back({{"name", "T_fraction"}, {"lower", 0.1}, {"upper", 1.5}});
  EXPECT_EQ(ErrorOf(j).rfind("parameters[1].lower:", 0), 0u);
  j = Minimal();
  j["parameters"].push_back({{"name", "K_poles"}, {"lower", -5}, {"upper", 1}});
  EXPECT_EQ(ErrorOf(j).rfind("parameters[1].upper:", 0), 0u);
  j = Minimal();
  j["parameters"].push_back({{"name", "K_poles"}, {"lower", -5}, {"upper", -1}});
  j["parameters"].push_back({{"name", "K"}, {"lower", -5}, {"upper", -1}});
  EXPECT_EQ(ErrorOf(j).rfind("parameters[2].name:", 0), 0u);
  j = Minimal();
  j["parameters"][0]["followers"] = {1, 5};
  EXPECT_EQ(ErrorOf(j).rfind("parameters[0].followers[1]:", 0), 0u);
  j = Minimal();
  j["scenarios"] = {{"count", 2}, {"aggregate", "median"}};
  EXPECT_EQ(ErrorOf(j).rfind("scenarios.aggregate:", 0), 0u);
}

// Issue 16, item 7: a description is text (it is copied into reports).
// The not-converged penalty, under its name and under the name earlier
// versions gave it (specs stored in old journals use that one).
TEST(Spec, NotConvergedPenaltyAndItsEarlierName) {
  json j = Minimal();
  EXPECT_TRUE(std::isnan(ParseTuningSpec(j, PaperExampleProblem()).metrics.not_converged_penalty));
  j["metrics"] = {{"not_converged_penalty", 40}};
  EXPECT_EQ(ParseTuningSpec(j, PaperExampleProblem()).metrics.not_converged_penalty, 40);
  j["metrics"] = {{"not_converged_time", 30}};
  EXPECT_EQ(ParseTuningSpec(j, PaperExampleProblem()).metrics.not_converged_penalty, 30);
  j["metrics"] = {{"not_converged_penalty", -1}};
  EXPECT_THROW(ParseTuningSpec(j, PaperExampleProblem()), InputError);
}

TEST(Spec, DescriptionMustBeAString) {
  json j = Minimal();
  j["description"] = "fine";
  EXPECT_EQ(ErrorOf(j), "no error");
  for (const json& bad : {json(5), json::array({"a"}), json::object({{"a", 1}}), json(nullptr)}) {
    j["description"] = bad;
    EXPECT_EQ(ErrorOf(j).rfind("description: expected a string", 0), 0u) << ErrorOf(j);
  }
  EXPECT_THROW(design::ParseDesignSpec(json{{"description", 1}}), InputError);
  EXPECT_NO_THROW(design::ParseDesignSpec(json{{"description", "x"}}));
}

// "expected 1 or 1 values" for a one-value parameter; the count given too.
TEST(Space, InitialValueCountMessage) {
  std::vector<FreeParameter> parameters =
      ParseTuningSpec(Minimal(), PaperExampleProblem()).parameters;
  parameters[0].initial = {1.0, 2.0};
  try {
    const ParameterSpace space(PaperExampleProblem(), parameters);
    ADD_FAILURE() << "two initial values for one accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "parameters[0].initial: expected 1 value, got 2");
  }
}

TEST(Space, CertifiedParameterisationsDecode) {
  const Problem base = PaperExampleProblem();
  const json j = json::parse(R"({
    "parameters": [
      {"name": "mu1", "lower": 1, "upper": 10, "scale": "log"},
      {"name": "K_poles", "lower": -8, "upper": -0.5, "per_follower": true},
      {"name": "L_poles", "lower": -8, "upper": -0.5, "scale": "log"},
      {"name": "T_fraction", "lower": 0.1, "upper": 0.9},
      {"name": "Ts_fraction", "lower": 0.1, "upper": 0.9, "per_follower": true}
    ],
    "objective": {"minimize": "messages"}})");
  const TuningSpec spec = ParseTuningSpec(j, base);
  const ParameterSpace space(base, spec.parameters);
  EXPECT_EQ(space.dimension(), 1u + 8u + 2u + 1u + 4u);
  EXPECT_EQ(space.names()[1], "K_poles.1[0]");
  const Vector x0 = space.Initial();
  for (std::size_t k = 0; k < x0.size(); ++k) {
    EXPECT_GE(x0[k], space.lower()[k]);
    EXPECT_LE(x0[k], space.upper()[k]);
  }
  // The initial point reproduces the paper's design (up to rounding).
  const Problem p0 = space.Decode(x0);
  EXPECT_NEAR(p0.design.T, base.design.T, 1e-12);
  EXPECT_NEAR(p0.design.followers[2].K(0, 1), base.design.followers[2].K(0, 1), 1e-9);
  // Corners of the box are certified too.
  for (const Vector* corner : {&space.lower(), &space.upper()}) {
    const Problem p = space.Decode(*corner);
    EXPECT_TRUE(theory::Certify(p).certified) << theory::Certify(p).BriefReport();
  }
  const Vector e = space.External(space.upper());
  EXPECT_NEAR(e[0], 10.0, 1e-12);
  EXPECT_NEAR(e[9], -8.0, 1e-12);  // log10 of −pole: the upper end is the fastest pole

  // Coordinates inverts Decode: a design built from x maps back to x (poles
  // come back sorted, so x's pole pairs are drawn sorted: slow, then fast).
  Vector x(space.dimension());
  for (std::size_t k = 0; k < x.size(); ++k)
    x[k] = space.lower()[k] +
           (0.2 + 0.6 * static_cast<double>(k % 5) / 4.0) * (space.upper()[k] - space.lower()[k]);
  for (std::size_t k = 1; k + 1 < 11; k += 2) {
    // External pole values ascending = the order RealPoles returns.
    const Vector pe = space.External(x);
    if (!(pe[k] <= pe[k + 1])) std::swap(x[k], x[k + 1]);
  }
  const Vector back = space.Coordinates(space.Decode(x).design);
  ASSERT_EQ(back.size(), x.size());
  for (std::size_t k = 0; k < x.size(); ++k) EXPECT_NEAR(back[k], x[k], 1e-9) << space.names()[k];
  // A design outside the box comes back clamped into it.
  Design fast = base.design;
  fast.mu1 = 1000.0;
  EXPECT_DOUBLE_EQ(space.Coordinates(fast)[0], space.upper()[0]);
}

// Ts_common_fraction: one sensor period θ · min_i 𝒯_max,i for every follower
// (eq:16-1), against the bounds computed here from each follower's own A_i,
// L_i, C_mi; one owner of Ts, and one value only.
TEST(Space, CommonSensorPeriodIsTheSmallestBoundsFraction) {
  const Problem base = PaperExampleProblem();
  json j = json::parse(R"({
    "parameters": [
      {"name": "L_poles", "lower": -8, "upper": -0.5, "per_follower": true},
      {"name": "Ts_common_fraction", "lower": 0.1, "upper": 0.9}
    ],
    "objective": {"minimize": "messages"}})");
  const ParameterSpace space(base, ParseTuningSpec(j, base).parameters);
  ASSERT_EQ(space.dimension(), 4u * 2u + 1u);
  Vector x(space.dimension());
  for (std::size_t k = 0; k + 1 < x.size(); ++k)  // distinct observers: distinct bounds
    x[k] = (k % 2 == 0 ? -1.5 : -3.0) - 0.7 * static_cast<double>(k / 2);
  x.back() = 0.6;
  const Problem p = space.Decode(x);
  double smallest = 1e300, largest = 0.0;
  for (int i = 0; i < base.system.N(); ++i) {
    const FollowerModel& f = p.system.followers[i];
    const double bound = theory::SensorPeriodMax(f.A, p.design.followers[i].L, f.Cm);
    smallest = std::min(smallest, bound);
    largest = std::max(largest, bound);
  }
  ASSERT_GT(largest, 1.05 * smallest);  // the test means something only if they differ
  for (int i = 0; i < base.system.N(); ++i)
    EXPECT_NEAR(p.design.followers[i].Ts, 0.6 * smallest, 1e-15) << "follower " << i + 1;
  EXPECT_TRUE(theory::Certify(p).certified) << theory::Certify(p).BriefReport();
  // Coordinates inverts it (the largest θ_i is θ when the periods are equal).
  EXPECT_NEAR(space.Coordinates(p.design).back(), 0.6, 1e-12);

  json both = j;
  both["parameters"].push_back({{"name", "Ts_fraction"}, {"lower", 0.1}, {"upper", 0.9}});
  EXPECT_NE(ErrorOf(both).find("'Ts' is already set by parameters[1] ('Ts_common_fraction')"),
            std::string::npos)
      << ErrorOf(both);
  json per = j;
  per["parameters"][1]["per_follower"] = true;
  EXPECT_NE(ErrorOf(per).find("one value for all followers"), std::string::npos) << ErrorOf(per);
}

}  // namespace
}  // namespace petune::tuning

namespace petune::tuning {
namespace {

// Robust scenarios (issue 15): the quantile aggregate and plant spreads.
TEST(Spec, QuantileAndPlantSpreads) {
  json j = Minimal();
  j["scenarios"] = {{"count", 4},
                    {"aggregate", "quantile"},
                    {"quantile", 0.8},
                    {"A_relative_spread", {{0, 0}, {0, 0.1}}},
                    {"B_absolute_spread", 0.05},
                    {"S_frequency_spread", 0.02}};
  const TuningSpec s = ParseTuningSpec(j, PaperExampleProblem());
  EXPECT_EQ(s.scenarios.aggregate, objectives::Aggregate::kQuantile);
  EXPECT_EQ(s.scenarios.quantile, 0.8);
  ASSERT_EQ(s.scenarios.A_relative_spread.rows(), 2);
  EXPECT_EQ(s.scenarios.A_relative_spread(1, 1), 0.1);
  EXPECT_EQ(s.scenarios.B_absolute_spread(0, 0), 0.05);
  EXPECT_EQ(s.scenarios.S_frequency_spread, 0.02);

  j["scenarios"] = {{"count", 2}, {"quantile", 0.9}};
  EXPECT_EQ(ErrorOf(j).rfind("scenarios.quantile: needs", 0), 0u) << ErrorOf(j);
  j["scenarios"] = {{"count", 2}, {"aggregate", "quantile"}, {"quantile", 1.5}};
  EXPECT_EQ(ErrorOf(j).rfind("scenarios.quantile:", 0), 0u);
  j["scenarios"] = {{"count", 2}, {"A_relative_spread", {{0, 0, 0}}}};
  EXPECT_NE(ErrorOf(j).find("expected a number or a 2x2 matrix (follower 1)"), std::string::npos)
      << ErrorOf(j);
  j["scenarios"] = {{"count", 2}, {"B_relative_spread", {{0.1}, {0.1, 0.2}}}};
  EXPECT_EQ(ErrorOf(j).rfind("scenarios.B_relative_spread[1]:", 0), 0u) << ErrorOf(j);
  j["scenarios"] = {{"count", 2}, {"A_absolute_spread", -0.1}};
  EXPECT_EQ(ErrorOf(j).rfind("scenarios:", 0), 0u) << ErrorOf(j);
  j["scenarios"] = {{"count", 2}, {"A_absolute_spread", "wide"}};
  EXPECT_EQ(ErrorOf(j).rfind("scenarios.A_absolute_spread:", 0), 0u) << ErrorOf(j);
}

// A design is certified for a scenario set only when every perturbed plant
// is: a spread that makes some plant's A + B K unstable fails the
// evaluation as uncertified, naming the scenario; no spread certifies.
TEST(Spec, EveryPerturbedPlantMustBeCertified) {
  const Problem p = PaperExampleProblem();
  json j = Minimal();
  j["scenarios"] = {{"count", 3}, {"B_relative_spread", 0.0}};
  const TuningSpec calm = ParseTuningSpec(j, p);
  const objectives::Evaluation ok =
      SimulationProblem(p, calm, EvaluateBaseline(p, calm).metrics).EvaluateProblem(p);
  EXPECT_EQ(ok.status, objectives::EvaluationStatus::kOk) << ok.reason;
  EXPECT_EQ(ok.metrics.at("certified"), 1.0);
  // B_i scaled by 1 + 3 U, U in (−1, 1): some scenario reverses the input's
  // sign (B < 0), so A + B K is unstable for the design's K.
  j["scenarios"] = {{"count", 3}, {"B_relative_spread", 3.0}};
  const TuningSpec wild = ParseTuningSpec(j, p);
  const objectives::Evaluation bad =
      SimulationProblem(p, wild, EvaluateBaseline(p, calm).metrics).EvaluateProblem(p);
  EXPECT_EQ(bad.status, objectives::EvaluationStatus::kUncertified) << bad.reason;
  EXPECT_NE(bad.reason.find("(perturbed plant)"), std::string::npos) << bad.reason;
}

// TuningSpec::IsValid: every spec ParseTuningSpec returns passes it (so a
// run from a file is never refused by it), and a hand-built spec that
// breaks an invariant the parser enforces is refused, by Tune and
// RunPareto too, before anything is simulated.
std::string InvalidReason(const TuningSpec& spec) {
  std::string error;
  return spec.IsValid(&error) ? "valid" : error;
}

TEST(SpecIsValid, EveryParsedSpecIsValid) {
  const Problem paper = PaperExampleProblem();
  EXPECT_EQ(InvalidReason(ParseTuningSpec(Minimal(), paper)), "valid");
  for (const char* name : {"tune", "robust", "pareto", "pareto3"}) {
    const std::string file = std::string(PETUNE_SOURCE_DIR "/examples/paper/") + name + ".json";
    EXPECT_EQ(InvalidReason(ParseTuningSpec(io::ReadJsonFile(file), paper)), "valid") << file;
  }
  const Problem heterogeneous =
      io::LoadProblemFile(PETUNE_SOURCE_DIR "/examples/heterogeneous/problem.json");
  EXPECT_EQ(InvalidReason(ParseTuningSpec(
                io::ReadJsonFile(PETUNE_SOURCE_DIR "/examples/heterogeneous/pareto.json"),
                heterogeneous)),
            "valid");
}

TEST(SpecIsValid, HandBuiltSpecsBreakingAnInvariant) {
  const TuningSpec good = ParseTuningSpec(Minimal(), PaperExampleProblem());
  const auto reason = [&](const std::function<void(TuningSpec&)>& change) {
    TuningSpec s = good;
    change(s);
    return InvalidReason(s);
  };
  const auto starts = [](const std::string& text, const std::string& prefix) {
    return text.rfind(prefix, 0) == 0;
  };
  const auto param = [](const char* name, ParameterRole role, double lower, double upper) {
    FreeParameter p;
    p.name = name, p.role = role, p.lower = lower, p.upper = upper;
    return p;
  };
  std::string r = reason([](TuningSpec& s) { s.parameters.clear(); });
  EXPECT_TRUE(starts(r, "parameters:")) << r;
  r = reason([](TuningSpec& s) { s.parameters[0].upper = 0.01; });
  EXPECT_TRUE(starts(r, "parameters[0].upper: must be greater than lower")) << r;
  r = reason([](TuningSpec& s) { s.parameters[0].upper = std::nan(""); });
  EXPECT_TRUE(starts(r, "parameters[0]: bounds must be finite")) << r;
  // A period fraction of 1.5 would tune T past T_max: uncertified designs.
  r = reason([&](TuningSpec& s) {
    s.parameters.push_back(param("T_fraction", ParameterRole::kTFraction, 0.1, 1.5));
  });
  EXPECT_TRUE(starts(r, "parameters[1].lower: a period fraction")) << r;
  r = reason([&](TuningSpec& s) {
    s.parameters.push_back(param("K_poles", ParameterRole::kKPoles, -5, 1));
  });
  EXPECT_TRUE(starts(r, "parameters[1].upper: closed-loop poles")) << r;
  r = reason(
      [&](TuningSpec& s) { s.parameters.push_back(param("K_lqr", ParameterRole::kKLqr, 0, 10)); });
  EXPECT_TRUE(starts(r, "parameters[1].lower: LQR")) << r;
  r = reason([](TuningSpec& s) { s.parameters[0].lower = -1; });  // log scale
  EXPECT_TRUE(starts(r, "parameters[0].lower: log scale")) << r;
  // The role decides what a parameter sets; its name must agree.
  r = reason([&](TuningSpec& s) {
    s.parameters.push_back(param("K_poles", ParameterRole::kNumber, -5, -1));
  });
  EXPECT_TRUE(starts(r, "parameters[1].name:")) << r;
  r = reason([&](TuningSpec& s) {
    s.parameters.push_back(param("Ts_fraction", ParameterRole::kTFraction, 0.1, 0.9));
  });
  EXPECT_TRUE(starts(r, "parameters[1].name:")) << r;
  r = reason([&](TuningSpec& s) {
    s.parameters.push_back(param("iota_psi", ParameterRole::kNumber, 1, 2));
  });
  EXPECT_TRUE(starts(r, "parameters[1].name: 'iota_psi' is already set by parameters[0]")) << r;
  r = reason([](TuningSpec& s) { s.parameters[0].followers = {2, 1}; });
  EXPECT_TRUE(starts(r, "parameters[0].followers:")) << r;
  r = reason([](TuningSpec& s) { s.parameters[0].followers = {0}; });
  EXPECT_TRUE(starts(r, "parameters[0].followers:")) << r;
  r = reason([&](TuningSpec& s) {
    FreeParameter p = param("mu1", ParameterRole::kNumber, 1, 5);
    p.followers = {1};
    s.parameters.push_back(p);
  });
  EXPECT_TRUE(starts(r, "parameters[1].followers: 'mu1' is one value")) << r;
  r = reason([](TuningSpec& s) { s.parameters[0].initial = {20}; });
  EXPECT_TRUE(starts(r, "parameters[0].initial:")) << r;
  // Nothing to minimise would make every design equally good.
  r = reason([](TuningSpec& s) { s.objective.weights.clear(); });
  EXPECT_TRUE(starts(r, "objective.minimize:")) << r;
  r = reason([](TuningSpec& s) { s.objective.weights = {{"mesages", 1.0}}; });
  EXPECT_TRUE(starts(r, "objective.minimize.mesages: unknown metric")) << r;
  r = reason([](TuningSpec& s) {
    s.objective.weights.clear();
    s.objective.objectives = {"messages", "messages"};
  });
  EXPECT_TRUE(starts(r, "objective.minimize[1]: duplicate objective")) << r;
  r = reason([](TuningSpec& s) { s.objective.constraints[0].metric = "convergence_tim"; });
  EXPECT_TRUE(starts(r, "objective.constraints[0]: unknown metric")) << r;
  // Every metric is listed, so the user sees what can be constrained.
  for (const std::string_view metric : objectives::MetricNames())
    EXPECT_NE(r.find(metric), std::string::npos) << metric << " not in: " << r;
  // A design parameter is named as one, with where it is bounded (issue 27,
  // item 5: "unknown metric 'T'" said neither); T is a design quantity now,
  // which a constraint bounds (SpecDesignQuantities below).
  r = reason([](TuningSpec& s) { s.objective.constraints[0].metric = "mu1"; });
  EXPECT_NE(r.find("'mu1' is a design parameter, not a metric: bound it by the lower and upper"),
            std::string::npos)
      << r;
  EXPECT_EQ(r.find("did you mean"), std::string::npos) << r;
  for (const std::string& q : objectives::DesignQuantityNames())
    EXPECT_NE(r.find(q), std::string::npos) << q << " not in: " << r;
  r = reason([](TuningSpec& s) { s.method.name = "ceres"; });
  EXPECT_TRUE(starts(r, "objective.constraints: the ceres method")) << r;
  r = reason([](TuningSpec& s) { s.budget = 0; });
  EXPECT_TRUE(starts(r, "budget:")) << r;
  r = reason([](TuningSpec& s) { s.evaluation_time_limit = -1; });
  EXPECT_TRUE(starts(r, "evaluation_time_limit:")) << r;
  r = reason([](TuningSpec& s) { s.scenarios.count = -1; });
  EXPECT_TRUE(starts(r, "scenarios:")) << r;
  r = reason([](TuningSpec& s) { s.metrics.failure_value = 0; });
  EXPECT_TRUE(starts(r, "metrics:")) << r;
}

TEST(SpecIsValid, TuneAndParetoRefuseAnInvalidSpec) {
  const Problem paper = PaperExampleProblem();
  TuningSpec spec = ParseTuningSpec(Minimal(), paper);
  spec.parameters[0].upper = 0.01;
  TuneOptions tune;
  tune.threads = 1;
  try {
    Tune(paper, spec, tune);
    ADD_FAILURE() << "Tune ran an invalid spec";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "spec");
    EXPECT_NE(std::string(e.what()).find("parameters[0].upper"), std::string::npos) << e.what();
  }
  json j = Minimal();
  j["objective"] = {{"minimize", {"messages", "convergence_time"}}};
  TuningSpec multi = ParseTuningSpec(j, paper);
  multi.budget = -3;
  ParetoOptions pareto;
  pareto.threads = 1;
  try {
    RunPareto(paper, multi, pareto);
    ADD_FAILURE() << "RunPareto ran an invalid spec";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "spec");
    EXPECT_NE(std::string(e.what()).find("budget"), std::string::npos) << e.what();
  }
}

// A candidate whose run would not fit in simulation.memory_limit is an
// invalid design, as one beyond the step limit (issue 31, item 2); a start
// that would not fit is refused before the baseline, naming the delay.
TEST(Spec, ACandidateBeyondTheMemoryLimitIsInvalid) {
  const Problem p = PaperExampleProblem();
  const TuningSpec spec = ParseTuningSpec(Minimal(), p);
  Problem candidate = p;
  candidate.simulation.delay_a = 5;
  candidate.simulation.memory_limit = 1e5;
  const objectives::Evaluation e =
      SimulationProblem(p, spec, EvaluateBaseline(p, spec).metrics).EvaluateProblem(candidate);
  EXPECT_EQ(e.status, objectives::EvaluationStatus::kInvalid) << e.reason;
  EXPECT_NE(e.reason.find("memory_limit"), std::string::npos) << e.reason;
  TuneOptions o;
  o.threads = 1;
  o.budget = 2;
  try {
    Tune(candidate, ParseTuningSpec(Minimal(), candidate), o);
    ADD_FAILURE() << "expected a WorkLimitError";
  } catch (const WorkLimitError& error) {
    EXPECT_EQ(error.path(), "simulation.delay_a") << error.what();
  }
}

}  // namespace
}  // namespace petune::tuning

namespace petune::tuning {
namespace {

json DesignQuantitySpec(const std::string& constraint) {
  json j = Minimal();
  j["objective"]["constraints"] = json::array({constraint});
  return j;
}

// Issue 27, item 5: the design quantities (T, Ts, the gains' norms, the
// poles) are constraints of a spec, per follower or for every follower;
// they are not objectives, and a follower number must exist.
TEST(SpecDesignQuantities, ConstraintsOnEveryRowOfTheTable) {
  const Problem paper = PaperExampleProblem();
  for (const objectives::DesignQuantityDefinition& d : objectives::DesignQuantityTable()) {
    const std::string name(d.name);
    const TuningSpec s = ParseTuningSpec(DesignQuantitySpec(name + " >= 0.005"), paper);
    EXPECT_EQ(s.objective.constraints[0].metric, name);
    EXPECT_TRUE(s.IsValid(nullptr)) << name;
    const std::string one = name + ".2 <= baseline";
    if (d.per_follower) {
      EXPECT_NO_THROW(ParseTuningSpec(DesignQuantitySpec(one), paper)) << one;
      EXPECT_NE(ErrorOf(DesignQuantitySpec(name + ".5 <= 1"))
                    .find("'" + name + ".5' names no design quantity: " + name +
                          ".i takes a follower i from 1 to 4"),
                std::string::npos)
          << name << ".5: the paper has 4 followers";
    } else {
      EXPECT_NE(ErrorOf(DesignQuantitySpec(one)), "") << one << ": one value for the network";
    }
    json objective = Minimal();
    objective["objective"]["minimize"] = name;
    EXPECT_NE(ErrorOf(objective).find("'" + name + "' is a design quantity: it bounds the design"),
              std::string::npos)
        << ErrorOf(objective);
  }
}

// The table's rows evaluate what they say on the paper's design: K = [-5 -5]
// on A = [0 1; 0 -d] has ‖K‖ = 5√2 and closed-loop poles from
// s² + (d + 5) s + 5; every follower's binding value is the extreme one.
TEST(SpecDesignQuantities, ValuesOfThePaperDesign) {
  Problem p = PaperExampleProblem();
  p.design.followers[2].Ts = 0.02;
  const auto value = [&](const std::string& name, bool upper) {
    return objectives::DesignQuantityValue(objectives::ParseDesignQuantityName(name, 4), p, upper);
  };
  EXPECT_EQ(value("T", true), 0.01);
  EXPECT_EQ(value("Ts", true), 0.02);  // max over followers
  EXPECT_EQ(value("Ts", false), 0.01);
  EXPECT_EQ(value("Ts.3", false), 0.02);
  EXPECT_NEAR(value("K_norm.1", true), 5 * std::sqrt(2.0), 1e-12);
  for (int i = 1; i <= 4; ++i) {
    const double d = -p.system.followers[i - 1].A(1, 1);
    const double b = d + 5, disc = b * b - 20;  // s² + b s + 5
    const std::string k = ".";
    const double slow = disc >= 0 ? (-b + std::sqrt(disc)) / 2 : -b / 2;
    const double fast = disc >= 0 ? (b + std::sqrt(disc)) / 2 : std::sqrt(5.0);
    EXPECT_NEAR(value("K_abscissa" + k + std::to_string(i), true), slow, 1e-9) << i;
    EXPECT_NEAR(value("K_radius" + k + std::to_string(i), true), fast, 1e-9) << i;
  }
  EXPECT_EQ(
      objectives::DesignQuantityKey("Ts", objectives::ParseDesignQuantityName("Ts", 4), false),
      "min(Ts)");
  EXPECT_EQ(objectives::UnitOf("max(K_abscissa)"), "1/s");
}

// docs/tuning.md lists every row of the table with its unit.
TEST(SpecDesignQuantities, DocumentedInTuningMd) {
  std::ifstream in(std::string(PETUNE_SOURCE_DIR) + "/docs/tuning.md");
  std::stringstream doc;
  doc << in.rdbuf();
  for (const objectives::DesignQuantityDefinition& d : objectives::DesignQuantityTable())
    EXPECT_NE(doc.str().find("| `" + std::string(d.name) + "` | " + std::string(d.unit) + " |"),
              std::string::npos)
        << d.name;
}

}  // namespace
}  // namespace petune::tuning
