// PETM-B (eq:26-1-1, eq:17-2 / eq:17-2-1 / eq:17-2-2): at follower i's
// sensor instants the sensor compares ψ_i (or y_mi) as measured with what
// it last sent and sends on a trigger; the observer holds what arrives.
#include "trigger/channel_checks.hpp"
#include "trigger/event_record.hpp"
#include "trigger/network_model.hpp"
#include "trigger/random_draws.hpp"

namespace petune::internal {

void MeasurementAtSensorInstant(const Simulator::Impl& s, int i, FollowerHeld& h) {
  // h.noise stays zero (and nothing is drawn) when the noise is off.
  if (s.problem.simulation.measurement_noise > 0.0) DrawNoise(s, i, h);
  h.psi_sent = h.psi - h.noise;
  h.ym_sent = h.ym + h.noise;
}

void CheckPetmB(const Simulator::Impl& s, SimulationContext::Buffers& c, int i, double t,
                const RunOptions& options, SimulationResult& r, bool psi_ready,
                const double* lane_distance) {
  // The follower's own data (FollowerData, FollowerHeld, its queue) is read
  // only when it fires, is noisy or has messages in flight; a sensor that
  // does not fire reads the packed TriggerParams alone (a large network's
  // instants then touch little memory).
  const TriggerParams& params = s.triggers[i];
  const FollowerData& f = s.followers[i];
  FollowerHeld& h = c.held[i];
  const bool output_b = s.problem.simulation.petm_b_signal == PetmBSignal::kOutput;
  // ω_i, e_i, y_mi are those of the last step: PETM-A changed only v̄_i.
  if (!psi_ready) f.kernel->Psi(c.y.data(), h);
  const double thr_b =
      Threshold(params.iota_psi, Decay(s, c, params.decay_psi, t), params.iota_psi_bar);
  // The sensor compares what it measures (y_mi + n, so ψ_i − n; n = 0 when
  // the noise is off) with what it last sent.
  if (s.problem.simulation.measurement_noise > 0.0) DrawNoise(s, i, h);
  const double dist_b = lane_distance != nullptr ? *lane_distance
                        : output_b               ? Norm(h.ym + h.noise - h.ym_sent)
                                                 : Norm(h.psi - h.noise - h.psi_sent);
  InFlight& q = c.flight_b[i];
  if (dist_b > thr_b) {
    const double noise = output_b ? kRoundOffUlps * kEps * (Norm(h.ym) + Norm(h.ym_sent))
                                  : kRoundOffUlps * kEps * (Norm(h.psi) + Norm(h.psi_sent));
    CheckRoundOff(r, Channel::kB, i, t, thr_b, noise, h);
    h.psi_sent = h.psi - h.noise;
    h.ym_sent = h.ym + h.noise;
    RecordEvent(r, Channel::kB, i, t, options, h);
    ++r.messages;
    // A lost message: the observer keeps the value it holds.
    if (Lost(s.problem.simulation, Channel::kB, i, h.loss_draws[static_cast<int>(Channel::kB)])) {
      RecordLost(r, Channel::kB, i, t, options);
    } else if (q.capacity == 0) {
      h.psi_held = h.psi_sent;
      h.ym_held = h.ym_sent;
      return;
    } else {
      const int k = Push(q, t, Delay(s, Channel::kB, i, q));
      q.value[k] = h.psi_sent;
      q.value2[k] = h.ym_sent;
    }
  }
  // Delayed messages arrived by t reach the observer (before its correction).
  if (!params.delayed_b) return;
  if (const int k = Arrived(q, t, s.instant_tol); k >= 0) {
    h.psi_held = q.value[k];
    h.ym_held = q.value2[k];
  }
}

}  // namespace petune::internal
