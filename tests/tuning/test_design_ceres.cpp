// Ceres (decay fit, least-squares tuning) and Ipopt (`petune design`).
#include <gtest/gtest.h>

#include <cmath>

#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"
#include "petune/design/design.hpp"
#include "petune/objectives/decay_fit.hpp"
#include "petune/theory/internal/lyapunov.hpp"
#include "petune/theory/theory.hpp"
#include "petune/tuning/tuner.hpp"

namespace petune::tuning {
namespace {

using namespace petune::design;
using objectives::DecayFitOptions;
using objectives::DecayFitSummary;
using objectives::FitDecay;

using nlohmann::json;

TEST(DecayFit, RecoversRateAndBound) {
  std::vector<double> t, y;
  for (int k = 0; k <= 300; ++k) {
    t.push_back(0.05 * k);
    y.push_back(2.0 * std::exp(-0.7 * t.back()) + 0.05);
  }
  const DecayFitSummary s = FitDecay(t, y);
  EXPECT_EQ(s.status, "converged") << s.BriefReport();
  EXPECT_NEAR(s.decay_rate, 0.7, 1e-6);
  EXPECT_NEAR(s.ultimate_bound, 0.05, 1e-6);
  EXPECT_NEAR(s.amplitude, 2.0, 1e-6);
  EXPECT_EQ(DecayFitSummary{}.status, "not run");
  EXPECT_EQ(FitDecay({0, 1}, {1, 0.5}).status, "too few samples");
}

TEST(DecayFit, MetricsOfAPetmCRunSitNextToPhi8) {
  Problem p = PaperExampleProblem();
  p.design.petm_c = true;
  for (FollowerDesign& d : p.design.followers) d.iota_psi_bar = d.iota_omega_bar = 0.001;
  const json j = json::parse(R"({
    "parameters": [{"name": "iota_psi", "lower": 0.5, "upper": 4}],
    "objective": {"minimize": "ultimate_bound"}})");
  const TuningSpec spec = ParseTuningSpec(j, p);
  ASSERT_TRUE(spec.NeedsTrajectories());
  const objectives::Evaluation e = EvaluateBaseline(p, spec);
  EXPECT_GT(e.metrics.at("decay_rate"), 0.0);
  EXPECT_GE(e.metrics.at("ultimate_bound"), 0.0);
  // The observed ultimate bound lies below the theory's guarantee φ8.
  EXPECT_GT(e.metrics.at("phi8_max"), 0.0);
  EXPECT_LT(e.metrics.at("ultimate_bound"), e.metrics.at("phi8_max"));
}

TEST(CeresTuning, ReducesIseOnThePaperExample) {
  const Problem p = PaperExampleProblem();
  const json j = json::parse(R"({
    "parameters": [{"name": "K_poles", "lower": -6, "upper": -0.5}],
    "objective": {"minimize": "ise"},
    "method": {"name": "ceres", "initial_step": 0.1},
    "budget": 40})");
  const TuningSpec spec = ParseTuningSpec(j, p);
  TuneOptions o;
  o.threads = 2;
  const TuneSummary s = Tune(p, spec, o);
  EXPECT_LE(s.optimize.evaluations, 40);
  ASSERT_GE(s.optimize.best_index, 0);
  EXPECT_LT(s.best.metrics.at("ise"), s.baseline.metrics.at("ise")) << s.BriefReport();
}

TEST(Design, LargerGuaranteedPeriodsAtTheRequiredDecayRate) {
  const Problem p = PaperExampleProblem();
  DesignOptions o;
  o.decay_rate = 0.8;
  const DesignSummary s = DesignFromTheory(p, o);
  ASSERT_TRUE(s.success) << s.BriefReport();
  EXPECT_GT(s.T_max, 3 * s.T_max_start);
  for (std::size_t i = 0; i < s.Ts_max.size(); ++i) EXPECT_GT(s.Ts_max[i], s.Ts_max_start[i]);
  EXPECT_TRUE(theory::Certify(s.problem).certified);
  // μ sits on the decay-rate constraint μ λ_min(H) = α (λ_min(H) = 1 here).
  EXPECT_NEAR(s.mu, 0.8, 1e-4);
  EXPECT_NEAR(s.problem.design.T, 0.5 * s.T_max, 1e-12);
  // Every closed loop decays at least at α.
  for (int i = 0; i < p.system.N(); ++i) {
    const FollowerModel& f = p.system.followers[i];
    const FollowerDesign& d = s.problem.design.followers[i];
    EXPECT_LE(theory::SpectralAbscissa(f.A + f.B * d.K), -0.8 + 1e-6);
    EXPECT_LE(theory::SpectralAbscissa(f.A + d.L * f.Cm), -0.8 + 1e-6);
  }
  // A valid starting point for simulation: it completes and converges.
  const SimulationResult r = Simulate(s.problem, RunOptions{false, false});
  EXPECT_EQ(r.status, SimulationStatus::kCompleted);
  EXPECT_TRUE(r.converged());
}

TEST(Design, SpecValidation) {
  EXPECT_THROW(ParseDesignSpec(json{{"decay_rat", 1}}), InputError);
  EXPECT_THROW(ParseDesignSpec(json{{"period_fraction", 1.5}}), InputError);
  EXPECT_EQ(ParseDesignSpec(json{{"decay_rate", 2}}).decay_rate, 2.0);
}

}  // namespace
}  // namespace petune::tuning
