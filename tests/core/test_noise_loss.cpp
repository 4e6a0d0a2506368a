// Measurement noise and lost messages (issue 15): off is the paper's run
// exactly; a lost PETM-C message leaves the actuator's input unchanged
// (seen on the recorded input trace); the draws depend on their seeds alone.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"
#include "same_run.hpp"

namespace petune {
namespace {

SimulationResult RunOnce(const Problem& p, bool trajectories = false) {
  return Simulate(p, RunOptions{trajectories, trajectories});
}

TEST(NoiseAndLoss, OffIsThePapersRunExactly) {
  Problem p = PaperExampleProblem();
  p.design.petm_c = true;
  const SimulationResult nominal = RunOnce(p);
  // Off, whatever the seeds and the distribution say.
  Problem q = p;
  q.simulation.noise_seed = 12345;
  q.simulation.loss_seed = 99;
  q.simulation.noise_distribution = NoiseDistribution::kUniform;
  ExpectSameRun(RunOnce(q), nominal);
  // The paper's Table 1 count with PETM-C off still holds.
  EXPECT_EQ(RunOnce(PaperExampleProblem()).messages, 173);
}

// The recorded applied input u_i (trajectories.u) changes only at PETM-C
// events that were delivered: the number of jumps between samples is the
// count minus the lost ones.
int InputJumps(const SimulationResult& r, int i) {
  const Eigen::MatrixXd& u = r.trajectories.u[static_cast<std::size_t>(i)];
  int jumps = 0;
  for (Eigen::Index k = 1; k < u.cols(); ++k)
    if (u.col(k) != u.col(k - 1)) ++jumps;
  return jumps;
}

TEST(NoiseAndLoss, ALostActuatorMessageLeavesTheInputUnchanged) {
  Problem p = PaperExampleProblem();
  p.design.petm_c = true;
  const SimulationResult full = RunOnce(p, true);
  const ChannelEvents& c0 = full.channel(Channel::kC);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(c0.lost[i], 0);
    EXPECT_EQ(InputJumps(full, i), c0.counts[i]) << "follower " << i + 1;
  }
  p.simulation.loss_c = 0.3;
  p.simulation.loss_seed = 7;
  const SimulationResult lossy = RunOnce(p, true);
  const ChannelEvents& c = lossy.channel(Channel::kC);
  int sent = 0, lost = 0;
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(InputJumps(lossy, i), c.counts[i] - c.lost[i]) << "follower " << i + 1;
    sent += c.counts[i];
    lost += c.lost[i];
  }
  // Binomial(sent, 0.3): within 5 standard deviations.
  const double sd = std::sqrt(sent * 0.3 * 0.7);
  EXPECT_NEAR(lost, 0.3 * sent, 5 * sd) << sent << " sent";
  EXPECT_GT(lost, 0);
  // Every message is counted, lost or not: Table 1's count, PETM-A
  // broadcasts times out-degree (the paper's graph: 1 -> 2, 3; 2, 3 -> 4)
  // plus every PETM-B and PETM-C trigger.
  int b = 0;
  for (int n : lossy.channel(Channel::kB).counts) b += n;
  const std::vector<int>& a = lossy.channel(Channel::kA).counts;
  EXPECT_EQ(lossy.messages, 2 * a[0] + a[1] + a[2] + b + sent);
}

TEST(NoiseAndLoss, ALostSensorMessageIsCountedAndTheSameSeedGivesTheSameRun) {
  Problem p = PaperExampleProblem();
  p.simulation.loss_b = 0.5;
  p.simulation.loss_seed = 3;
  const SimulationResult a = RunOnce(p), b = RunOnce(p);
  ExpectSameRun(a, b);
  int lost = 0;
  for (int n : a.channel(Channel::kB).lost) lost += n;
  EXPECT_GT(lost, 0);
  p.simulation.loss_seed = 4;
  const SimulationResult c = RunOnce(p);
  EXPECT_NE(c.channel(Channel::kB).lost, a.channel(Channel::kB).lost);
}

// docs/robustness.md's point: with noise on y_mi and no floor, PETM-B's
// threshold ι e^{−γt} decays below the noise and the sensor fires at almost
// every instant late in the run; a floor ῑ above the noise's jumps (2a for
// U(−a, a), ny = 1) brings it back near the noiseless count.
int LateTriggers(const SimulationResult& r, Channel ch, double from) {
  int n = 0;
  for (const std::vector<double>& times : r.channel(ch).times)
    for (double t : times)
      if (t >= from) ++n;
  return n;
}

TEST(NoiseAndLoss, NoiseWithoutAFloorFiresTheSensorAtEveryInstant) {
  Problem p = PaperExampleProblem();
  p.simulation.measurement_noise = 0.01;
  p.simulation.noise_distribution = NoiseDistribution::kUniform;
  const SimulationResult noisy = Simulate(p, RunOptions{false, true});
  // The last 5 s: 500 sensor instants per follower (Ts = 0.01 s).
  const double from = p.simulation.horizon - 5.0;
  EXPECT_GT(LateTriggers(noisy, Channel::kB, from), 0.8 * 4 * 500);
  Problem floored = p;
  for (FollowerDesign& f : floored.design.followers) f.iota_psi_bar = 0.05;
  Problem clean = floored;
  clean.simulation.measurement_noise = 0.0;
  const int with_floor =
      LateTriggers(Simulate(floored, RunOptions{false, true}), Channel::kB, from);
  const int without_noise =
      LateTriggers(Simulate(clean, RunOptions{false, true}), Channel::kB, from);
  EXPECT_LT(with_floor, 0.05 * 4 * 500);
  EXPECT_LE(with_floor, without_noise + 20);
}

TEST(NoiseAndLoss, NoiseDependsOnItsSeed) {
  Problem p = PaperExampleProblem();
  p.simulation.measurement_noise = 0.002;
  p.simulation.noise_seed = 1;
  const SimulationResult a = RunOnce(p), again = RunOnce(p);
  ExpectSameRun(a, again);
  p.simulation.noise_seed = 2;
  EXPECT_NE(RunOnce(p).final_x, a.final_x);
}

TEST(NoiseAndLoss, BadSettingsAreNamed) {
  Problem p = PaperExampleProblem();
  p.simulation.loss_c = 1.0;
  EXPECT_THROW(Simulator{p}, InputError);
  p = PaperExampleProblem();
  p.simulation.measurement_noise = -0.1;
  EXPECT_THROW(Simulator{p}, InputError);
  p = PaperExampleProblem();
  p.simulation.noise_seed = 0.5;
  try {
    Simulator s(p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("simulation.noise_seed"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace petune
