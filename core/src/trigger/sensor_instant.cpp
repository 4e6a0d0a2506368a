// A follower's sensor instant besides the triggers: the observer correction
// of eq:11, and the instant of a lane group's four followers (PETM-B, the
// correction and PETM-C, ψ_i and the corrections four at a time).
#include <Eigen/Core>

#include "trigger/channel_checks.hpp"

namespace petune::internal {

void CorrectObserver(const Simulator::Impl& s, SimulationContext::Buffers& c, int i) {
  const bool petm_c = s.problem.design.petm_c;
  const bool observer_omega = s.problem.simulation.observer_input == ObserverInput::kOmega;
  FollowerHeld& h = c.held[i];
  // The input the controller last sent (the applied one unless a PETM-C
  // message was lost); the left limit: PETM-C has not decided yet.
  const Eigen::VectorXd& u_obs = petm_c && !observer_omega ? h.u_sent : h.omega;
  s.followers[i].kernel->Correction(c.y.data(), u_obs, h);
  if (s.followers[i].group >= 0) c.lane_corr_stale[s.followers[i].group] = 1;
}

void SensorInstantOfGroup(const Simulator::Impl& s, SimulationContext::Buffers& c, int k, double t,
                          const RunOptions& options, SimulationResult& r,
                          const LaneInstant& decided) {
  const LaneGroup& g = s.groups[k];
  const bool petm_c = s.problem.design.petm_c;
  const bool observer_omega = s.problem.simulation.observer_input == ObserverInput::kOmega;
  const bool output_b = s.problem.simulation.petm_b_signal == PetmBSignal::kOutput;
  // Decided in the lanes (no noise, no delay): a sensor that does not fire
  // does nothing besides ψ_i, and CheckPetmB sees only those that fire.
  if (decided.petm_b) {
    for (int l = 0; decided.fire_b != 0 && l < kLanes; ++l) {
      if ((decided.fire_b >> l) & 1)
        CheckPetmB(s, c, g.members[l], t, options, r, true, &decided.distance_b[l]);
    }
  } else {
    double distance[kLanes];
    g.kernel->psi(c.lane_args[k], c.y.data(), output_b, c.lane_followers[k], distance);
    // With measurement noise the distance needs the instant's draw: CheckPetmB
    // computes it itself.
    const bool noise = s.problem.simulation.measurement_noise > 0.0;
    for (int l = 0; l < kLanes; ++l)
      CheckPetmB(s, c, g.members[l], t, options, r, true, noise ? nullptr : &distance[l]);
  }
  if (!decided.correction) {
    double* const held_corr = c.lane_held[k].data() + kLanes * HeldLayoutOf(g.dims).corr;
    g.kernel->correction(c.lane_args[k], c.y.data(), !(petm_c && !observer_omega),
                         c.lane_followers[k], held_corr);
  }
  if (!petm_c) return;
  if (decided.petm_c) {
    for (int l = 0; decided.fire_c != 0 && l < kLanes; ++l) {
      if ((decided.fire_c >> l) & 1) CheckPetmC(s, c, g.members[l], t, options, r);
    }
  } else {
    for (int i : g.members) CheckPetmC(s, c, i, t, options, r);
  }
}

}  // namespace petune::internal
