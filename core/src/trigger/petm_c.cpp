// PETM-C (eq:26-1-1-1, eq:26-1-1-1-1): at follower i's sensor instants the
// controller compares ω_i with what it last sent to the actuator, which
// applies what arrives (u_i = ω_i(ς̄_m), eq:10-2).
#include "trigger/channel_checks.hpp"
#include "trigger/event_record.hpp"
#include "trigger/network_model.hpp"

namespace petune::internal {

void CheckPetmC(const Simulator::Impl& s, SimulationContext::Buffers& c, int i, double t,
                const RunOptions& options, SimulationResult& r) {
  const FollowerData& f = s.followers[i];
  FollowerHeld& h = c.held[i];
  const double thr_c =
      Threshold(f.design.iota_omega, Decay(s, c, f.decay_omega, t), f.design.iota_omega_bar);
  InFlight& q = c.flight_c[i];
  if (Norm(h.omega - h.u_sent) > thr_c) {
    CheckRoundOff(r, Channel::kC, i, t, thr_c,
                  kRoundOffUlps * kEps * (Norm(h.omega) + Norm(h.u_sent)), h);
    h.u_sent = h.omega;
    RecordEvent(r, Channel::kC, i, t, options, h);
    ++r.messages;
    // A lost message: the actuator keeps applying what it holds.
    if (Lost(s.problem.simulation, Channel::kC, i, h.loss_draws[static_cast<int>(Channel::kC)])) {
      RecordLost(r, Channel::kC, i, t, options);
    } else if (q.capacity == 0) {
      h.u_held = h.omega;
      // The metrics see the new input (‖u_i‖², and e_i, y_mi through D_i, Dm_i).
      f.kernel->Outputs(c.y.data(), h.u_held, h);
      StoreLaneOutputs(s, c, i);
      return;
    } else {
      q.value[Push(q, t, Delay(s, Channel::kC, i, q))] = h.omega;
    }
  }
  // Delayed messages arrived by t reach the actuator.
  if (q.capacity == 0) return;
  if (const int k = Arrived(q, t, s.instant_tol); k >= 0) {
    h.u_held = q.value[k];
    f.kernel->Outputs(c.y.data(), h.u_held, h);
    StoreLaneOutputs(s, c, i);
  }
}

}  // namespace petune::internal
