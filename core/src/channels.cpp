#include "petune/core/channels.hpp"

namespace petune {
namespace {

bool Always(const Design&) { return true; }
bool WithPetmC(const Design& design) { return design.petm_c; }

constexpr std::array<ChannelInfo, kChannelCount> kChannels{{
    {Channel::kA, "PETM-A", "a", "petm_a",
     "agent i's estimates (S_hat_i, v_hat_i) at kT, broadcast to its out-neighbours",
     "agent-to-agent broadcasts", "PETM-A broadcasts",
     "iota_S, gamma_S, iota_S_bar, iota_v, gamma_v, iota_v_bar (eq:9, eq:10-3)",
     "one broadcast = out-degree(i) messages", "iota_S_bar / iota_v_bar", true, &Always},
    {Channel::kB, "PETM-B", "b", "petm_b",
     "follower i's measurement signal (psi_i, or y_mi) at p Ts_i, sent to its controller",
     "sensor-to-controller", "PETM-B (sensor)",
     "iota_psi, gamma_psi, iota_psi_bar (eq:17-2, eq:17-2-1)", "one message per trigger",
     "iota_psi_bar", false, &Always},
    {Channel::kC, "PETM-C", "c", "petm_c",
     "controller i's input omega_i at p Ts_i, sent to the actuator (only with petm_c)",
     "controller-to-actuator", "PETM-C (actuator)",
     "iota_omega, gamma_omega, iota_omega_bar (eq:26-1-1-1-1)", "one message per trigger",
     "iota_omega_bar", false, &WithPetmC},
}};

}  // namespace

const std::array<ChannelInfo, kChannelCount>& Channels() { return kChannels; }

const ChannelInfo& Info(Channel channel) { return kChannels[static_cast<int>(channel)]; }

const char* ChannelName(Channel channel) { return Info(channel).name.data(); }

double ChannelPeriod(Channel channel, const Design& design, int i) {
  return Info(channel).sampled_at_T ? design.T : design.followers[i].Ts;
}

double LossProbability(Channel channel, const SimulationOptions& options) {
  constexpr double SimulationOptions::*kLoss[kChannelCount] = {
      &SimulationOptions::loss_a, &SimulationOptions::loss_b, &SimulationOptions::loss_c};
  return options.*kLoss[static_cast<int>(channel)];
}

double DelayBound(Channel channel, const SimulationOptions& options) {
  constexpr double SimulationOptions::*kDelay[kChannelCount] = {
      &SimulationOptions::delay_a, &SimulationOptions::delay_b, &SimulationOptions::delay_c};
  return options.*kDelay[static_cast<int>(channel)];
}

}  // namespace petune
