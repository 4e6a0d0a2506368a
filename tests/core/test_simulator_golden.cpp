// Golden regression test of the simulator: results of a set of variants
// (every option and kernel path) recorded before the performance work of the
// `perf` branch. Event instants must stay identical and the metrics and final
// states must agree to round-off; any change of the arithmetic (reordering,
// fusing, caching) is checked against these numbers.
//
// To regenerate after an intended change of the results, run
//   test_simulator_golden --gtest_also_run_disabled_tests --gtest_filter='*PrintGolden*'
// and paste the printed entries into kGolden below.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"

namespace petune {
namespace {

struct Variant {
  const char* name;
  std::function<Problem()> make;
  bool dynamic_kernels = false;
};

Problem PetmC(double floor) {
  Problem p = PaperExampleProblem();
  p.design.petm_c = true;
  for (auto& f : p.design.followers) f.iota_psi_bar = f.iota_omega_bar = floor;
  return p;
}

// Non-zero E, D, Dm, Fm (the paper's are zero): the kernels' optional terms.
Problem DenseFollowerProblem() {
  Problem p = PetmC(0.001);
  FollowerModel& f = p.system.followers[2];
  f.E = (Eigen::MatrixXd(2, 2) << 0.0, 0.1, -0.05, 0.02).finished();
  f.D = (Eigen::MatrixXd(1, 1) << 0.05).finished();
  f.Dm = (Eigen::MatrixXd(1, 1) << 0.02).finished();
  f.Fm = (Eigen::MatrixXd(1, 2) << 0.1, -0.1).finished();
  p.design.followers[2].sigma = 0.7;
  p.design.followers[2].rho = 0.4;
  return p;
}

// A follower with 3 states and 2 inputs and 2 outputs among 2-state ones.
Problem HeterogeneousProblem() {
  Problem p = PaperExampleProblem();
  FollowerModel f;
  f.A = (Eigen::MatrixXd(3, 3) << 0, 1, 0, 0, -0.2, 0.5, 0, 0, -1).finished();
  f.B = (Eigen::MatrixXd(3, 2) << 0, 0, 1, 0, 0, 1).finished();
  f.C = (Eigen::MatrixXd(2, 3) << 1, 0, 0, 0, 0, 1).finished();
  f.D = Eigen::MatrixXd::Zero(2, 2);
  f.E = Eigen::MatrixXd::Zero(3, 2);
  f.F = (Eigen::MatrixXd(2, 2) << -1, 0, 0, -1).finished();
  f.Cm = f.C;
  f.Dm = Eigen::MatrixXd::Zero(2, 2);
  f.Fm = Eigen::MatrixXd::Zero(2, 2);
  f.x0 = (Eigen::VectorXd(3) << 0.3, 0.0, -0.2).finished();
  p.system.followers[1] = f;
  FollowerDesign& d = p.design.followers[1];
  d.K = (Eigen::MatrixXd(2, 3) << -4, -4, -0.5, 0, 0, -2).finished();
  d.L = (Eigen::MatrixXd(3, 2) << -5, 0, -6, -0.5, 0, -4).finished();
  return p;
}

std::vector<Variant> Variants() {
  std::vector<Variant> v;
  v.push_back({"paper", [] { return PaperExampleProblem(); }});
  v.push_back({"petm_c_0.001", [] { return PetmC(0.001); }});
  v.push_back({"petm_c_0.02", [] { return PetmC(0.02); }});
  v.push_back({"petm_c_omega", [] {
                 Problem p = PetmC(0.001);
                 p.simulation.observer_input = ObserverInput::kOmega;
                 return p;
               }});
  v.push_back({"output_b", [] {
                 Problem p = PaperExampleProblem();
                 p.simulation.petm_b_signal = PetmBSignal::kOutput;
                 return p;
               }});
  v.push_back({"and_rule", [] {
                 Problem p = PaperExampleProblem();
                 p.simulation.trigger_rule = TriggerRule::kAnd;
                 return p;
               }});
  v.push_back({"sigma_rho_0", [] {
                 Problem p = PaperExampleProblem();
                 for (auto& f : p.design.followers) f.sigma = f.rho = 0.0;
                 return p;
               }});
  v.push_back({"merged_grid", [] {
                 // Non-commensurate periods, several RK4 steps per interval,
                 // per-follower decay rates.
                 Problem p = PetmC(0.001);
                 p.design.T = 0.0123;
                 const double Ts[4] = {0.013, 0.007, 0.011, 0.0095};
                 const double gamma[4] = {1.0, 0.8, 1.3, 0.6};
                 for (int i = 0; i < 4; ++i) {
                   p.design.followers[i].Ts = Ts[i];
                   p.design.followers[i].gamma_psi = gamma[i];
                   p.design.followers[i].gamma_omega = gamma[3 - i];
                 }
                 p.design.followers[1].gamma_S = 0.9;
                 p.simulation.max_step = 0.004;
                 return p;
               }});
  v.push_back({"dense_follower", [] { return DenseFollowerProblem(); }});
  v.push_back({"heterogeneous", [] { return HeterogeneousProblem(); }});
  v.push_back({"heterogeneous_c", [] {
                 Problem p = HeterogeneousProblem();
                 p.design.petm_c = true;
                 for (auto& f : p.design.followers) f.iota_psi_bar = f.iota_omega_bar = 0.001;
                 return p;
               }});
  v.push_back({"dynamic_petm_c", [] { return PetmC(0.001); }, true});
  v.push_back({"dynamic_dense", [] { return DenseFollowerProblem(); }, true});
  return v;
}

// What is compared: per channel the counts and Σ t, Σ t² of the trigger
// instants per follower (a moved instant changes them by at least a period);
// the metrics; Σ |entries| of the final states.
struct Golden {
  const char* name;
  std::vector<int> counts;         // channel-major, N per channel
  std::vector<double> time_sums;   // channel-major: Σ t per follower
  std::vector<double> time_sums2;  // channel-major: Σ t² per follower
  int messages;
  double convergence_time, final_error, max_error, iae, ise, control_effort;
  double state_sum;
};

Golden Measure(const char* name, const SimulationResult& r) {
  Golden g{name,          {},          {},    {},    r.messages,       r.convergence_time,
           r.final_error, r.max_error, r.iae, r.ise, r.control_effort, 0.0};
  for (const ChannelEvents& ev : r.events) {
    for (size_t i = 0; i < ev.counts.size(); ++i) {
      g.counts.push_back(ev.counts[i]);
      double s = 0, s2 = 0;
      for (double t : ev.times[i]) s += t, s2 += t * t;
      g.time_sums.push_back(s);
      g.time_sums2.push_back(s2);
    }
  }
  double sum = r.final_v.cwiseAbs().sum();
  for (size_t i = 0; i < r.final_x.size(); ++i) {
    const InitialEstimates& e = r.final_estimates[i];
    sum += r.final_x[i].cwiseAbs().sum() + e.S_hat.cwiseAbs().sum() + e.v_hat.cwiseAbs().sum() +
           e.X_hat.cwiseAbs().sum() + e.U_hat.cwiseAbs().sum() + e.x_hat.cwiseAbs().sum();
  }
  g.state_sum = sum;
  return g;
}

SimulationResult RunVariant(const Variant& v, const RunOptions& options = {}) {
  return Simulator(v.make(), v.dynamic_kernels).Simulate(options);
}

// Recorded before the optimisations (commit 9e7f090).
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// clang-format off
const std::vector<Golden> kGolden = {
{"paper",
 {17, 23, 23, 43, 27, 26, 19, 21, 0, 0, 0, 0},
 {130.72000000000003, 182.33000000000004, 182.33000000000004, 337.94, 240.49000000000001, 243.20000000000002, 152.39000000000001, 165.77000000000001, 0, 0, 0, 0},
 {1368.1106000000002, 1910.8597000000002, 1910.8597000000002, 3408.8011999999999, 2725.2837, 2615.5313999999998, 1558.9843000000001, 1639.6867000000002, 0, 0, 0, 0},
 173, 4.5824603967416602, 2.1332494019810078e-05, 0.80000000000000004,
 2.7068254464858872, 0.8638183120334092, 67.651457105127193, 37.385613554590563},
{"petm_c_0.001",
 {17, 23, 23, 43, 18, 11, 12, 10, 951, 962, 969, 989},
 {130.72000000000003, 182.33000000000004, 182.33000000000004, 337.94, 115.90999999999998, 78.379999999999995, 77.340000000000003, 71.210000000000008, 9383.0900000000001, 9458.0999999999985, 9458.5999999999985, 9559.0499999999993},
 {1368.1106000000002, 1910.8597000000002, 1910.8597000000002, 3408.8011999999999, 974.85069999999996, 743.21639999999991, 715.05500000000006, 689.53290000000004, 102768.09810000003, 103084.09240000002, 103115.1468, 103813.93610000002},
 4002, 4.6053252848977388, 0.0013877437665102965, 0.80000000000000004,
 2.8446462430190027, 0.91124059881408326, 72.255413194191846, 37.39264864937433},
{"petm_c_0.02",
 {17, 23, 23, 43, 11, 8, 7, 7, 333, 342, 369, 375},
 {130.72000000000003, 182.33000000000004, 182.33000000000004, 337.94, 62.390000000000001, 50.400000000000006, 25.770000000000003, 48.340000000000003, 2974.7699999999982, 3213.9800000000009, 3350.0600000000004, 3283.1399999999981},
 {1368.1106000000002, 1910.8597000000002, 1910.8597000000002, 3408.8011999999999, 507.16049999999996, 410.63240000000002, 113.09050000000001, 463.13560000000001, 31585.410499999994, 35019.095400000013, 36028.398999999998, 34585.287800000013},
 1532, 6.7392353413059674, 0.014956793871791607, 0.80000000000000004,
 3.2393300712686028, 0.93051659787711682, 73.548891777009331, 37.401744605807764},
{"petm_c_omega",
 {17, 23, 23, 43, 32, 29, 29, 33, 957, 953, 971, 953},
 {130.72000000000003, 182.33000000000004, 182.33000000000004, 337.94, 285.70999999999998, 277.91000000000003, 265.21999999999997, 284.95999999999998, 9432.6999999999989, 9440.0700000000015, 9507.7699999999986, 9423.7000000000007},
 {1368.1106000000002, 1910.8597000000002, 1910.8597000000002, 3408.8011999999999, 3044.6929, 3027.7763000000004, 2828.9300000000003, 3008.3564000000001, 103134.61839999999, 103109.48790000002, 103490.09310000001, 102941.9198},
 4037, 5.9471719749772847, 0.0043408847963755104, 0.80000000000000004,
 3.2059015760890999, 1.1163544002620085, 68.521814585447672, 37.413274753728409},
{"output_b",
 {17, 23, 23, 43, 968, 967, 970, 970, 0, 0, 0, 0},
 {130.72000000000003, 182.33000000000004, 182.33000000000004, 337.94, 9732.6799999999985, 9730.5199999999986, 9741.0899999999983, 9738.7599999999984, 0, 0, 0, 0},
 {1368.1106000000002, 1910.8597000000002, 1910.8597000000002, 3408.8011999999999, 106490.17599999998, 106482.55679999998, 106526.43489999996, 106508.60679999998, 0, 0, 0, 0},
 3955, 4.8986130618076276, 4.5436148953248434e-06, 0.80000000000000004,
 2.7452323770117046, 0.90599154252548009, 70.006020239519486, 37.385615444922948},
{"and_rule",
 {19, 13, 13, 23, 51, 1025, 1031, 993, 0, 0, 0, 0},
 {126.81000000000002, 115.56999999999999, 115.56999999999999, 190.06999999999999, 470.36000000000001, 10019.01, 10048.059999999998, 9955.6899999999987, 0, 0, 0, 0},
 {1195.1471000000001, 1215.3640999999998, 1215.3640999999998, 2107.8858999999998, 4976.3661999999995, 107982.87389999998, 108155.61739999999, 108137.94669999999, 0, 0, 0, 0},
 3164, kNaN, 712714.94059026206, 712714.94059026206,
 891530.9482464249, 444568671889.99786, 12944185599614.748, 1178460.4552277604},
{"sigma_rho_0",
 {17, 23, 23, 43, 971, 971, 972, 971, 0, 0, 0, 0},
 {130.72000000000003, 182.33000000000004, 182.33000000000004, 337.94, 9744.0299999999988, 9746.4599999999991, 9746.9499999999989, 9743.119999999999, 0, 0, 0, 0},
 {1368.1106000000002, 1910.8597000000002, 1910.8597000000002, 3408.8011999999999, 106536.50509999997, 106549.98119999997, 106544.62949999997, 106528.92819999997, 0, 0, 0, 0},
 3965, 5.5168662563718769, 3.0848524964488533e-06, 0.80000000000000004,
 2.8377920276601372, 0.84741340971342982, 58.799600177140967, 37.385615145176807},
{"merged_grid",
 {17, 20, 23, 42, 16, 12, 20, 12, 525, 1562, 786, 1073},
 {133.0368, 155.71799999999999, 171.75720000000001, 329.43089999999995, 113.32099999999998, 96.712000000000003, 123.321, 97.584000000000003, 5705.0889999999999, 14333.725, 8079.6320000000005, 10169.807000000001},
 {1416.39331932, 1604.9917359000001, 1696.7016158399997, 3297.1015489500001, 1081.000219, 964.77913000000001, 997.2146029999999, 948.86521549999998, 67189.338619000089, 150576.34109699991, 90514.517059999969, 109329.08952350001},
 4083, 6.6896420974506494, 0.0016875044416755358, 0.80000000000000004,
 3.2030305336635507, 0.93404236876767488, 79.765498658961874, 37.456660745897722},
{"dense_follower",
 {17, 23, 23, 43, 18, 11, 884, 10, 951, 962, 940, 989},
 {130.72000000000003, 182.33000000000004, 182.33000000000004, 337.94, 115.90999999999998, 78.379999999999995, 9070.0100000000002, 71.210000000000008, 9383.0900000000001, 9458.0999999999985, 9346.5, 9559.0499999999993},
 {1368.1106000000002, 1910.8597000000002, 1910.8597000000002, 3408.8011999999999, 974.85069999999996, 743.21639999999991, 100584.27829999998, 689.53290000000004, 102768.09810000003, 103084.09240000002, 102452.65600000002, 103813.93610000002},
 4845, 5.3331441816991871, 0.0013092200135351728, 0.80000000000000004,
 2.8909442560077006, 0.91230917311144, 65.741127738744453, 37.390492662718593},
{"heterogeneous",
 {17, 23, 23, 43, 27, 38, 19, 21, 0, 0, 0, 0},
 {130.72000000000003, 182.33000000000004, 182.33000000000004, 337.94, 240.49000000000001, 313.94999999999999, 152.39000000000001, 165.77000000000001, 0, 0, 0, 0},
 {1368.1106000000002, 1910.8597000000002, 1910.8597000000002, 3408.8011999999999, 2725.2837, 3231.3643000000006, 1558.9843000000001, 1639.6867000000002, 0, 0, 0, 0},
 185, 5.2958000274210653, 2.1332494019810078e-05, 0.82946845491679044,
 3.1938157664958897, 1.2208245967837559, 80.315952511171417, 40.696443618319599},
{"heterogeneous_c",
 {17, 23, 23, 43, 18, 25, 12, 10, 951, 1101, 969, 989},
 {130.72000000000003, 182.33000000000004, 182.33000000000004, 337.94, 115.90999999999998, 191.57999999999998, 77.340000000000003, 71.210000000000008, 9383.0900000000001, 10359.370000000001, 9458.5999999999985, 9559.0499999999993},
 {1368.1106000000002, 1910.8597000000002, 1910.8597000000002, 3408.8011999999999, 974.85069999999996, 1919.0332000000001, 715.05500000000006, 689.53290000000004, 102768.09810000003, 109874.63429999996, 103115.1468, 103813.93610000002},
 4155, 4.6053252848977388, 0.0029180204239750798, 0.84893809356668137,
 3.4010619943734062, 1.302266564463056, 85.293988360883176, 40.706947556951519},
{"dynamic_petm_c",
 {17, 23, 23, 43, 18, 11, 12, 10, 951, 962, 969, 989},
 {130.72000000000003, 182.33000000000004, 182.33000000000004, 337.94, 115.90999999999998, 78.379999999999995, 77.340000000000003, 71.210000000000008, 9383.0900000000001, 9458.0999999999985, 9458.5999999999985, 9559.0499999999993},
 {1368.1106000000002, 1910.8597000000002, 1910.8597000000002, 3408.8011999999999, 974.85069999999996, 743.21639999999991, 715.05500000000006, 689.53290000000004, 102768.09810000003, 103084.09240000002, 103115.1468, 103813.93610000002},
 4002, 4.6053252848977388, 0.0013877437665102965, 0.80000000000000004,
 2.8446462430190027, 0.91124059881408326, 72.255413194191846, 37.39264864937433},
{"dynamic_dense",
 {17, 23, 23, 43, 18, 11, 884, 10, 951, 962, 940, 989},
 {130.72000000000003, 182.33000000000004, 182.33000000000004, 337.94, 115.90999999999998, 78.379999999999995, 9070.0100000000002, 71.210000000000008, 9383.0900000000001, 9458.0999999999985, 9346.5, 9559.0499999999993},
 {1368.1106000000002, 1910.8597000000002, 1910.8597000000002, 3408.8011999999999, 974.85069999999996, 743.21639999999991, 100584.27829999998, 689.53290000000004, 102768.09810000003, 103084.09240000002, 102452.65600000002, 103813.93610000002},
 4845, 5.3331441816991871, 0.0013092200135351728, 0.80000000000000004,
 2.8909442560077006, 0.91230917311144, 65.741127738744453, 37.390492662718593},

};
// clang-format on

void ExpectClose(double expected, double actual, double rel, const std::string& what) {
  if (std::isnan(expected)) {
    EXPECT_TRUE(std::isnan(actual)) << what;
    return;
  }
  EXPECT_LE(std::abs(actual - expected), rel * std::abs(expected) + 1e-300)
      << what << ": expected " << expected << ", got " << actual;
}

TEST(Golden, ResultsMatchTheRecordedOnesToRoundOff) {
  const std::vector<Variant> variants = Variants();
  ASSERT_EQ(variants.size(), kGolden.size());
  for (size_t k = 0; k < variants.size(); ++k) {
    const Golden& want = kGolden[k];
    ASSERT_STREQ(variants[k].name, want.name);
    const Golden got = Measure(variants[k].name, RunVariant(variants[k]));
    const std::string name = want.name;
    EXPECT_EQ(got.counts, want.counts) << name;
    EXPECT_EQ(got.messages, want.messages) << name;
    for (size_t j = 0; j < want.time_sums.size() && j < got.time_sums.size(); ++j) {
      ExpectClose(want.time_sums[j], got.time_sums[j], 1e-12, name + " Σt");
      ExpectClose(want.time_sums2[j], got.time_sums2[j], 1e-12, name + " Σt²");
    }
    // Round-off accumulated over 1500+ RK4 steps; a changed trigger decision
    // would move these by far more.
    const double rel = 1e-10;
    ExpectClose(want.convergence_time, got.convergence_time, rel, name + " convergence_time");
    ExpectClose(want.final_error, got.final_error, 1e-8, name + " final_error");
    ExpectClose(want.max_error, got.max_error, rel, name + " max_error");
    ExpectClose(want.iae, got.iae, rel, name + " iae");
    ExpectClose(want.ise, got.ise, rel, name + " ise");
    ExpectClose(want.control_effort, got.control_effort, rel, name + " control_effort");
    ExpectClose(want.state_sum, got.state_sum, rel, name + " state_sum");
  }
}

TEST(Golden, SummaryModeEqualsRecordedMode) {
  // Summary mode (what tuners run) must make the same decisions and compute
  // the same metrics, bit for bit, as the fully recorded run.
  for (const Variant& v : Variants()) {
    const SimulationResult full = RunVariant(v);
    const SimulationResult summary = RunVariant(v, RunOptions{false, false});
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(full.events[c].counts, summary.events[c].counts) << v.name;
      const double a = full.events[c].min_inter_event, b = summary.events[c].min_inter_event;
      EXPECT_TRUE(a == b || (std::isnan(a) && std::isnan(b))) << v.name;
    }
    EXPECT_EQ(full.iae, summary.iae) << v.name;
    EXPECT_EQ(full.ise, summary.ise) << v.name;
    EXPECT_EQ(full.control_effort, summary.control_effort) << v.name;
    EXPECT_EQ(full.final_v, summary.final_v) << v.name;
    const double a = full.convergence_time, b = summary.convergence_time;
    EXPECT_TRUE(a == b || (std::isnan(a) && std::isnan(b))) << v.name;
  }
}

std::string Number(double x) {
  if (std::isnan(x)) return "kNaN";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", x);
  return buffer;
}

void PrintVector(const std::vector<double>& values) {
  std::printf("{");
  for (size_t i = 0; i < values.size(); ++i) {
    std::printf("%s%s", i ? ", " : "", Number(values[i]).c_str());
  }
  std::printf("}");
}

TEST(Golden, DISABLED_PrintGolden) {
  for (const Variant& v : Variants()) {
    const Golden g = Measure(v.name, RunVariant(v));
    std::printf("{\"%s\",\n {", g.name);
    for (size_t i = 0; i < g.counts.size(); ++i) std::printf(i ? ", %d" : "%d", g.counts[i]);
    std::printf("},\n ");
    PrintVector(g.time_sums);
    std::printf(",\n ");
    PrintVector(g.time_sums2);
    std::printf(",\n %d, %s, %s, %s,\n %s, %s, %s, %s},\n", g.messages,
                Number(g.convergence_time).c_str(), Number(g.final_error).c_str(),
                Number(g.max_error).c_str(), Number(g.iae).c_str(), Number(g.ise).c_str(),
                Number(g.control_effort).c_str(), Number(g.state_sum).c_str());
  }
}

}  // namespace
}  // namespace petune
