// A follower's sensor instant besides the triggers: the observer correction
// of eq:11, and the instant of a lane group's four followers (PETM-B, the
// correction and PETM-C, ψ_i and the corrections four at a time).
#include <Eigen/Core>

#include "trigger/channel_checks.hpp"

namespace petune::internal {

void SyncLaneOutputs(const Simulator::Impl& s, SimulationContext::Buffers& c, size_t k) {
  const LaneGroup& g = s.groups[k];
  const LaneOutLayout o = OutLayoutOf(g.dims);
  const double* const out = c.lane_out[k].data();
  for (int l = 0; l < kLanes; ++l) {
    FollowerHeld& h = c.held[g.members[l]];
    const auto get = [&](int at, Eigen::VectorXd& values) {
      for (Eigen::Index j = 0; j < values.size(); ++j) values[j] = out[kLanes * (at + j) + l];
    };
    get(o.omega, h.omega);
    get(o.e, h.e);
    get(o.ym, h.ym);
    h.e_norm = out[kLanes * o.e_norm + l];
    h.u_squared_norm = out[kLanes * o.u_squared_norm + l];
  }
}

void StoreLaneOutputs(const Simulator::Impl& s, SimulationContext::Buffers& c, int i) {
  const int k = s.followers[i].group;
  if (k < 0) return;
  const LaneGroup& g = s.groups[k];
  const LaneOutLayout o = OutLayoutOf(g.dims);
  double* const out = c.lane_out[k].data();
  const FollowerHeld& h = c.held[i];
  const int l = g.LaneOf(i);
  const auto put = [&](int at, const Eigen::VectorXd& values) {
    for (Eigen::Index j = 0; j < values.size(); ++j) out[kLanes * (at + j) + l] = values[j];
  };
  put(o.omega, h.omega);
  put(o.e, h.e);
  put(o.ym, h.ym);
  out[kLanes * o.e_norm + l] = h.e_norm;
  out[kLanes * o.u_squared_norm + l] = h.u_squared_norm;
}

void CorrectObserver(const Simulator::Impl& s, SimulationContext::Buffers& c, int i) {
  const bool petm_c = s.problem.design.petm_c;
  const bool observer_omega = s.problem.simulation.observer_input == ObserverInput::kOmega;
  FollowerHeld& h = c.held[i];
  // The input the controller last sent (the applied one unless a PETM-C
  // message was lost); the left limit: PETM-C has not decided yet.
  const Eigen::VectorXd& u_obs = petm_c && !observer_omega ? h.u_sent : h.omega;
  s.followers[i].kernel->Correction(c.y.data(), u_obs, h);
  // A lane group's copy of it: in this follower's lane (the others' h.corr
  // are not kept).
  const int k = s.followers[i].group;
  if (k < 0) return;
  const LaneGroup& g = s.groups[k];
  double* const held = c.lane_held[k].data() + kLanes * HeldLayoutOf(g.dims).corr;
  const int l = g.LaneOf(i);
  for (Eigen::Index j = 0; j < h.corr.size(); ++j) held[kLanes * j + l] = h.corr[j];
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
