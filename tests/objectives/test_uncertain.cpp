// Uncertain plants in scenarios (A_plant, B_plant, S's frequency) and the
// quantile aggregate: each checked against an independent computation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"
#include "petune/objectives/metrics.hpp"

namespace petune::objectives {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Evaluation WithMessages(double messages, EvaluationStatus status = EvaluationStatus::kOk) {
  Evaluation e;
  e.status = status;
  e.metrics = {{"messages", messages}, {"certified", 1}};
  return e;
}

// Type-7 quantile by hand: h = q (n − 1), x[floor h] + (h − floor h) (x[floor h + 1] − x[floor h]).
TEST(Quantile, InterpolatesBetweenOrderStatistics) {
  // Given out of order: the aggregate sorts.
  const std::vector<Evaluation> set{WithMessages(30), WithMessages(10), WithMessages(50),
                                    WithMessages(20), WithMessages(40)};
  // q = 0.9: h = 3.6, 40 + 0.6 · 10 = 46.
  EXPECT_DOUBLE_EQ(AggregateEvaluations(set, Aggregate::kQuantile, 0.9).metrics.at("messages"),
                   46.0);
  // q = 0.5: the median, 30; q = 0: the best, 10.
  EXPECT_DOUBLE_EQ(AggregateEvaluations(set, Aggregate::kQuantile, 0.5).metrics.at("messages"),
                   30.0);
  EXPECT_DOUBLE_EQ(AggregateEvaluations(set, Aggregate::kQuantile, 0.0).metrics.at("messages"),
                   10.0);
}

TEST(Quantile, HigherIsBetterTakesTheLowTail) {
  // min_inter_event_a is better when higher: the 0.9 quantile on the worst
  // side is the 0.1 quantile, h = 0.4: 1 + 0.4 · (2 − 1) = 1.4.
  std::vector<Evaluation> set;
  for (double v : {5.0, 1.0, 4.0, 2.0, 3.0}) {
    Evaluation e = WithMessages(0);
    e.metrics["min_inter_event_a"] = v;
    set.push_back(e);
  }
  EXPECT_DOUBLE_EQ(
      AggregateEvaluations(set, Aggregate::kQuantile, 0.9).metrics.at("min_inter_event_a"), 1.4);
}

TEST(Quantile, OneIsTheWorstCase) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 100);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Evaluation> set;
    for (int k = 0; k < 1 + trial % 7; ++k) {
      Evaluation e = WithMessages(std::floor(u(rng)));
      e.metrics["convergence_time"] = u(rng) / 10;
      e.metrics["min_inter_event_b"] = u(rng) / 100;
      set.push_back(e);
    }
    const Evaluation q = AggregateEvaluations(set, Aggregate::kQuantile, 1.0);
    const Evaluation mx = AggregateEvaluations(set, Aggregate::kMax);
    for (const char* name : {"messages", "convergence_time", "min_inter_event_b"})
      EXPECT_EQ(q.metrics.at(name), mx.metrics.at(name)) << name << " trial " << trial;
  }
}

TEST(Quantile, ToleratesAShareOfScenariosThatDoNotConverge) {
  // One of five does not converge: its convergence time is undefined and
  // ranks as the worst. q = 0.75 (h = 3) stays on the defined values; q =
  // 0.9 (h = 3.6) reaches the undefined one.
  std::vector<Evaluation> set;
  for (int k = 0; k < 5; ++k) {
    Evaluation e = WithMessages(10 * (k + 1),
                                k == 2 ? EvaluationStatus::kNotConverged : EvaluationStatus::kOk);
    e.metrics["convergence_time"] = k == 2 ? kNaN : 1.0 + k;  // 1, 2, -, 4, 5
    set.push_back(e);
  }
  const Evaluation q75 = AggregateEvaluations(set, Aggregate::kQuantile, 0.75);
  EXPECT_EQ(q75.status, EvaluationStatus::kOk);
  EXPECT_DOUBLE_EQ(q75.metrics.at("convergence_time"), 5.0);  // sorted 1 2 4 5 inf, index 3
  const Evaluation q90 = AggregateEvaluations(set, Aggregate::kQuantile, 0.9);
  EXPECT_EQ(q90.status, EvaluationStatus::kNotConverged);
  EXPECT_NE(q90.reason.find("scenario 2"), std::string::npos);
  EXPECT_TRUE(std::isnan(q90.metrics.at("convergence_time")));
}

ScenarioOptions PlantSpreads(double relative, double absolute) {
  ScenarioOptions o;
  o.count = 3;
  o.seed = 11;
  o.A_relative_spread = Eigen::MatrixXd::Constant(1, 1, relative);
  o.A_absolute_spread = Eigen::MatrixXd::Constant(1, 1, absolute);
  o.B_relative_spread = Eigen::MatrixXd::Constant(1, 1, relative);
  return o;
}

TEST(UncertainPlants, ZeroSpreadsSimulateExactlyTheNominalRun) {
  const Problem p = PaperExampleProblem();
  const std::vector<Problem> s = MakeScenarios(p, PlantSpreads(0.0, 0.0));
  ASSERT_EQ(s.size(), 4u);
  ASSERT_GT(s[1].system.followers[0].A_plant.size(), 0);  // set, equal to A
  const SimulationResult nominal = Simulate(p, RunOptions{false, false});
  const SimulationResult zero = Simulate(s[1], RunOptions{false, false});
  EXPECT_EQ(zero.messages, nominal.messages);
  EXPECT_EQ(zero.convergence_time, nominal.convergence_time);
  EXPECT_EQ(zero.final_x, nominal.final_x);
}

TEST(UncertainPlants, ScalarSpreadKeepsTheStructureAndStaysInItsRange) {
  const Problem p = PaperExampleProblem();
  const std::vector<Problem> s = MakeScenarios(p, PlantSpreads(0.1, 0.02));
  for (std::size_t k = 1; k < s.size(); ++k) {
    for (std::size_t i = 0; i < p.system.followers.size(); ++i) {
      const Eigen::MatrixXd& a = p.system.followers[i].A;
      const Eigen::MatrixXd& ap = s[k].system.followers[i].A_plant;
      EXPECT_EQ(s[k].system.followers[i].A, a);  // the controller's model is kept
      for (Eigen::Index r = 0; r < a.rows(); ++r)
        for (Eigen::Index c = 0; c < a.cols(); ++c) {
          if (a(r, c) == 0.0) {
            EXPECT_EQ(ap(r, c), 0.0);
          } else {
            EXPECT_LE(std::abs(ap(r, c) - a(r, c)), 0.1 * std::abs(a(r, c)) + 0.02 + 1e-15);
            EXPECT_NE(ap(r, c), a(r, c));
          }
        }
    }
  }
}

TEST(UncertainPlants, ScenarioDependsOnSeedAndIndexAlone) {
  const Problem p = PaperExampleProblem();
  ScenarioOptions o = PlantSpreads(0.2, 0.0);
  o.S_frequency_spread = 0.05;
  o.x0_spread = 0.1;
  const std::vector<Problem> a = MakeScenarios(p, o);
  o.count = 7;
  const std::vector<Problem> b = MakeScenarios(p, o);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].system.leader.S, b[k].system.leader.S);
    EXPECT_EQ(a[k].system.followers[2].A_plant, b[k].system.followers[2].A_plant);
    EXPECT_EQ(a[k].system.followers[2].B_plant, b[k].system.followers[2].B_plant);
  }
  // The x0 draws come first and do not move when plant spreads are added.
  ScenarioOptions x0_only;
  x0_only.count = 3;
  x0_only.seed = 11;
  x0_only.x0_spread = 0.1;
  const std::vector<Problem> c = MakeScenarios(p, x0_only);
  for (std::size_t k = 0; k < c.size(); ++k)
    EXPECT_EQ(c[k].system.followers[3].x0, a[k].system.followers[3].x0);
  // S's frequencies scale: S stays skew-symmetric with a scaled norm.
  const double ratio = a[1].system.leader.S.norm() / p.system.leader.S.norm();
  EXPECT_NEAR((a[1].system.leader.S - ratio * p.system.leader.S).norm(), 0.0, 1e-12);
  EXPECT_LE(std::abs(ratio - 1.0), 0.05);
}

TEST(UncertainPlants, EachScenarioHasItsOwnNoiseAndLosses) {
  Problem p = PaperExampleProblem();
  p.simulation.measurement_noise = 0.01;
  p.simulation.loss_b = 0.2;
  ScenarioOptions o;
  o.count = 3;
  o.seed = 9;
  const std::vector<Problem> s = MakeScenarios(p, o);
  EXPECT_EQ(s[0].simulation.noise_seed, p.simulation.noise_seed);  // nominal
  EXPECT_NE(s[1].simulation.noise_seed, s[2].simulation.noise_seed);
  EXPECT_NE(s[1].simulation.loss_seed, s[2].simulation.loss_seed);
  EXPECT_NE(s[1].simulation.delay_seed, s[2].simulation.delay_seed);
  EXPECT_NE(s[1].simulation.delay_seed, s[1].simulation.loss_seed);
  EXPECT_NE(Simulate(s[1], RunOptions{false, false}).final_x,
            Simulate(s[2], RunOptions{false, false}).final_x);
  // Seeds of the same scenario do not depend on the scenario count.
  o.count = 5;
  EXPECT_EQ(MakeScenarios(p, o)[2].simulation.noise_seed, s[2].simulation.noise_seed);
  EXPECT_EQ(MakeScenarios(p, o)[2].simulation.delay_seed, s[2].simulation.delay_seed);
}

TEST(UncertainPlants, SpreadMatrixOfTheWrongShapeIsAnInputError) {
  const Problem p = PaperExampleProblem();
  ScenarioOptions o;
  o.count = 1;
  o.A_relative_spread = Eigen::MatrixXd::Zero(3, 3);
  try {
    MakeScenarios(p, o);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scenarios.A_relative_spread"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("follower 1"), std::string::npos);
  }
}

// The simulated plant follows A_plant, B_plant. With PETM-C the applied u_i
// is held between actuator instants, so the recorded u and a fine RK4 of
// x' = A_plant x + B_plant u (E = 0 in the paper's plants) from x_i(0)
// reproduce the recorded y_mi = Cm x; the model's A does not.
TEST(UncertainPlants, PlantStateFollowsThePerturbedMatrices) {
  Problem p = PaperExampleProblem();
  p.design.petm_c = true;
  p.simulation.horizon = 3.0;
  FollowerModel& f = p.system.followers[1];
  ASSERT_TRUE(f.E.isZero(0.0) && f.Dm.isZero(0.0) && f.Fm.isZero(0.0));
  f.A_plant = f.A;
  f.A_plant(1, 1) *= 1.3;  // 30 % more damping in the plant than the model knows
  f.A_plant(1, 0) = -0.2;
  f.B_plant = 0.8 * f.B;
  const SimulationResult r = Simulate(p, RunOptions{true, false});
  ASSERT_TRUE(r.has_trajectories);
  const auto replay = [&](const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
    const Trajectories& tr = r.trajectories;
    Eigen::VectorXd x = f.x0;
    double worst = 0.0;
    for (std::size_t k = 0; k + 1 < tr.t.size(); ++k) {
      // The input on [t_k, t_k+1) is the one recorded at t_k (a sample is
      // taken after the instant's events).
      const Eigen::VectorXd u = tr.u[1].col(static_cast<Eigen::Index>(k));
      const double h = (tr.t[k + 1] - tr.t[k]) / 16;
      for (int j = 0; j < 16; ++j) {
        const auto d = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd { return A * z + B * u; };
        const Eigen::VectorXd k1 = d(x), k2 = d(x + 0.5 * h * k1), k3 = d(x + 0.5 * h * k2),
                              k4 = d(x + h * k3);
        x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      }
      const Eigen::VectorXd y = f.Cm * x;
      worst = std::max(worst, (y - tr.y[1].col(static_cast<Eigen::Index>(k + 1))).norm());
    }
    return worst;
  };
  EXPECT_LT(replay(f.A_plant, f.B_plant), 1e-7);
  EXPECT_GT(replay(f.A, f.B), 1e-3);  // the test can tell the two apart
}

}  // namespace
}  // namespace petune::objectives
