#include "trigger/channel_checks.hpp"

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>

namespace petune::internal {
namespace {

using Eigen::Map;
using Eigen::MatrixXd;
using Eigen::VectorXd;

void RecordEvent(SimulationResult& r, Channel ch, int i, double t, const RunOptions& options,
                 FollowerHeld& h) {
  const int k = static_cast<int>(ch);
  ChannelEvents& ev = r.events[k];
  ++ev.counts[i];
  if (options.record_event_times) ev.times[i].push_back(t);  // capacity reserved
  const double gap = t - h.last_event[k];
  if (!(ev.min_inter_event <= gap)) ev.min_inter_event = gap;
  h.last_event[k] = t;
}

// Reports the first trigger whose threshold is below the round-off level.
void CheckRoundOff(SimulationResult& r, Channel ch, int i, double t, double threshold, double noise,
                   FollowerHeld& h) {
  const int k = static_cast<int>(ch);
  if (h.warned[k] || threshold >= noise) return;
  h.warned[k] = true;
  r.warnings.push_back(RoundOffWarning{ch, i + 1, t, threshold, noise});
}

// splitmix64's finaliser (Steele, Lea, Flood 2014): a draw is a hash of
// (seed, stream, count), so it depends on them alone, not on the order in
// which followers or runs draw.
std::uint64_t Mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Uniform on (0, 1), 53 bits.
double Uniform01(double seed, std::uint64_t stream, std::uint64_t count) {
  const std::uint64_t z = Mix(Mix(Mix(static_cast<std::uint64_t>(seed)) ^ stream) ^ count);
  return (static_cast<double>(z >> 11) + 0.5) * 0x1.0p-53;
}

// The noise of follower i's current sensor instant into h.noise (per
// component: N(0, σ²) by Box–Muller, or U(−σ, σ)).
void DrawNoise(const Simulator::Impl& s, int i, FollowerHeld& h) {
  const SimulationOptions& o = s.problem.simulation;
  const double sigma = o.measurement_noise;
  const std::uint64_t stream = static_cast<std::uint64_t>(i);
  for (Index k = 0; k < h.noise.size(); ++k) {
    const double u1 = Uniform01(o.noise_seed, stream, h.noise_draws++);
    if (o.noise_distribution == NoiseDistribution::kUniform) {
      h.noise[k] = sigma * (2.0 * u1 - 1.0);
    } else {
      const double u2 = Uniform01(o.noise_seed, stream, h.noise_draws++);
      h.noise[k] = sigma * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
    }
  }
}

// The draws' stream of channel ch on link or follower `index`.
std::uint64_t Stream(Channel ch, int index) {
  return (static_cast<std::uint64_t>(static_cast<int>(ch) + 1) << 32) |
         static_cast<std::uint32_t>(index);
}

// Whether the message on channel ch's stream `index` (a follower for PETM-B
// and PETM-C, a link for PETM-A) is lost: one draw per message, counted in
// `draws`, when the channel's loss probability is positive.
bool Lost(const SimulationOptions& o, Channel ch, int index, std::uint64_t& draws) {
  const double p = LossProbability(ch, o);
  return p > 0.0 && Uniform01(o.loss_seed, Stream(ch, index), draws++) < p;
}

void RecordLost(SimulationResult& r, Channel ch, int i, double t, const RunOptions& options) {
  ChannelEvents& ev = r.events[static_cast<int>(ch)];
  ++ev.lost[i];
  if (options.record_event_times) ev.lost_times[i].push_back(t);  // capacity reserved
}

// The delay of the next message on a link of channel ch (SimulationOptions::
// delay_*): the bound, or bound · U(0, 1) drawn from (delay_seed, link, count).
double Delay(const Simulator::Impl& s, Channel ch, int index, InFlight& q) {
  const SimulationOptions& o = s.problem.simulation;
  const double bound = DelayBound(ch, o);
  if (!(bound > 0.0) || o.delay_distribution == DelayDistribution::kConstant) return bound;
  return bound * Uniform01(o.delay_seed, Stream(ch, index), q.delay_draws++);
}

// A free slot of q for a message sent at t arriving at t + d. The pool holds
// ceil(bound / period) + 1 slots: at an instant, before its deliveries, the
// messages in flight were sent at most ceil(bound / period) instants earlier.
int Push(InFlight& q, double t, double d) {
  for (int k = 0; k < q.capacity; ++k) {
    if (q.active[k]) continue;
    q.active[k] = 1;
    q.sent[k] = t;
    q.arrive[k] = t + d;
    return k;
  }
  throw std::logic_error("simulator: more messages in flight than the link's capacity");
}

// The messages of q arrived by t (at t + d >= t − tol) leave the link; the
// newest sent among them, if newer than what the receiver holds, is the
// slot returned (its values are still in the slot), else −1.
int Arrived(InFlight& q, double t, double tol) {
  int newest = -1;
  for (int k = 0; k < q.capacity; ++k) {
    if (!q.active[k] || q.arrive[k] > t + tol) continue;
    q.active[k] = 0;
    if (q.sent[k] > q.held_sent && (newest < 0 || q.sent[k] > q.sent[newest])) newest = k;
  }
  if (newest >= 0) q.held_sent = q.sent[newest];
  return newest;
}

// Follower i's PETM-A broadcast at t on each of its links: one loss draw per
// delivery, then the message (Ŝ_i(t̄_i), v̂_i(t̄_i), the latter integrated
// in flight as v̄_i) waits for its arrival.
void SendOnLinks(const Simulator::Impl& s, SimulationContext::Buffers& c, int i, double t,
                 const RunOptions& options, SimulationResult& r) {
  const FollowerData& f = s.followers[i];
  const Index nv = s.nv;
  for (int e : f.out_links) {
    InFlight& q = c.flight_a[e];
    if (Lost(s.problem.simulation, Channel::kA, e, q.loss_draws)) {
      RecordLost(r, Channel::kA, i, t, options);
      continue;
    }
    const int k = Push(q, t, Delay(s, Channel::kA, e, q));
    q.value[k] = Map<const VectorXd>(c.held[i].S_b.data(), nv * nv);
    c.y.segment(s.links[e].off_slots + k * nv, nv) =
        States(c.y, f.layout.off_vh, nv, f.layout.stride);
  }
}

// The PETM-A messages that have arrived by t replace their receivers'
// copies; true when a copy changed.
bool DeliverOnLinks(const Simulator::Impl& s, SimulationContext::Buffers& c, double t) {
  const Index nv = s.nv;
  bool changed = false;
  for (size_t e = 0; e < s.links.size(); ++e) {
    InFlight& q = c.flight_a[e];
    const int k = Arrived(q, t, s.instant_tol);
    if (k < 0) continue;
    q.held = q.value[k];
    c.y.segment(s.links[e].off_copy, nv) = c.y.segment(s.links[e].off_slots + k * nv, nv);
    changed = true;
  }
  return changed;
}

}  // namespace

void MeasurementAtSensorInstant(const Simulator::Impl& s, int i, FollowerHeld& h) {
  // h.noise stays zero (and nothing is drawn) when the noise is off.
  if (s.problem.simulation.measurement_noise > 0.0) DrawNoise(s, i, h);
  h.psi_sent = h.psi - h.noise;
  h.ym_sent = h.ym + h.noise;
}

// Ŝ_i' = μ1 Σ_j a_ij (Ŝ_j(t̄_j) − Ŝ_i(t̄_i)) with Ŝ_0 = S (eq:5-1-1).
namespace {

// Ŝ_i' of follower i (eq:5-1-1) from the broadcasts held.
void UpdateObserverSlope(const Simulator::Impl& s, SimulationContext::Buffers& c, int i) {
  const FollowerData& f = s.followers[i];
  FollowerHeld& h = c.held[i];
  h.dS = (-f.degree) * h.S_b;
  if (f.a_i0 != 0.0) h.dS += s.problem.system.leader.S;
  if (s.links_a) {
    // Each receiver's own copy of Ŝ_j(t̄_j) (loss_a, delay_a).
    for (size_t k = 0; k < f.in_neighbors.size(); ++k)
      h.dS += Map<const MatrixXd>(c.flight_a[f.first_in_link + k].held.data(), s.nv, s.nv);
  } else {
    for (int j : f.in_neighbors) h.dS += c.held[j].S_b;
  }
  h.dS *= s.problem.design.mu1;
  if (f.group >= 0) c.lane_slopes_stale[f.group] = 1;
}

// Ŝ_i' of the followers that the broadcasts of the agents with c.fire_a set
// change: the agents themselves and their receivers (without per-link
// copies, whose deliveries come later, UpdateObserverSlopes). Each from
// scratch, as UpdateObserverSlopes computes it.
void UpdateObserverSlopesAfterBroadcasts(const Simulator::Impl& s, SimulationContext::Buffers& c) {
  c.slope_followers.clear();
  const auto mark = [&c](int i) {
    if (c.slope_marked[i]) return;
    c.slope_marked[i] = 1;
    c.slope_followers.push_back(i);
  };
  for (size_t i = 0; i < s.followers.size(); ++i) {
    if (!c.fire_a[i]) continue;
    mark(static_cast<int>(i));
    for (int j : s.followers[i].out_neighbors) mark(j);
  }
  for (int i : c.slope_followers) {
    UpdateObserverSlope(s, c, i);
    c.slope_marked[i] = 0;
  }
}

}  // namespace

void UpdateObserverSlopes(const Simulator::Impl& s, SimulationContext::Buffers& c) {
  for (size_t i = 0; i < s.followers.size(); ++i) UpdateObserverSlope(s, c, static_cast<int>(i));
}

void CheckPetmA(const Simulator::Impl& s, SimulationContext::Buffers& c, double t,
                const RunOptions& options, SimulationResult& r) {
  const Index nv = s.nv;
  const double* y = c.y.data();
  const bool and_rule = s.problem.simulation.trigger_rule == TriggerRule::kAnd;
  const int N = static_cast<int>(s.followers.size());
  // Every agent's distances first (four at a time in lane groups: their
  // copies of Ŝ_i(t̄_i) are current, broadcasts come after).
  for (size_t k = 0; k < s.groups.size(); ++k) {
    double dS[kLanes], dv[kLanes];
    s.groups[k].kernel->petm_a_distances(c.lane_args[k], y, dS, dv);
    for (int l = 0; l < kLanes; ++l) {
      c.distance_S[s.groups[k].members[l]] = dS[l];
      c.distance_v[s.groups[k].members[l]] = dv[l];
    }
  }
  for (int i : s.solo) {
    s.followers[i].kernel->PetmADistances(y, c.held[i], c.distance_S[i], c.distance_v[i]);
  }
  bool any = false;
  for (int i = 0; i < N; ++i) {
    const TriggerParams& q = s.triggers[i];
    const double thr_S = Threshold(q.iota_S, Decay(s, c, q.decay_S, t), 0.0);
    const double thr_v = Threshold(q.iota_v, Decay(s, c, q.decay_v, t), 0.0);
    const double dS = c.distance_S[i], dv = c.distance_v[i];
    const bool fire_S = dS > thr_S;
    const bool fire_v = dv > thr_v;
    const bool fire = and_rule ? (fire_S && fire_v) : (fire_S || fire_v);
    c.fire_a[i] = fire;
    if (!fire) continue;
    any = true;
    const FollowerData& f = s.followers[i];
    FollowerHeld& h = c.held[i];
    const internal::FollowerLayout& lay = f.layout;
    const auto Sh = StateBlock(c.y, lay.off_Sh, nv, nv, lay.stride);
    const auto vh = States(c.y, lay.off_vh, nv, lay.stride);
    const auto vb = States(c.y, lay.off_vb, nv, lay.stride);
    const double noise_S = kRoundOffUlps * kEps * (Sh.norm() + h.S_b.norm());
    const double noise_v = kRoundOffUlps * kEps * (Norm(vh) + Norm(vb));
    // The test that fired with a threshold under round-off.
    if (fire_S && thr_S < noise_S) {
      CheckRoundOff(r, Channel::kA, i, t, thr_S, noise_S, h);
    } else if (fire_v && thr_v < noise_v) {
      CheckRoundOff(r, Channel::kA, i, t, thr_v, noise_v, h);
    }
  }
  if (!any && !s.links_a) return;
  for (int i = 0; i < N; ++i) {
    if (!c.fire_a[i]) continue;
    const FollowerData& f = s.followers[i];
    FollowerHeld& h = c.held[i];
    const internal::FollowerLayout& lay = f.layout;
    h.S_b = StateBlock(c.y, lay.off_Sh, nv, nv, lay.stride);
    States(c.y, lay.off_vb, nv, lay.stride) = States(c.y, lay.off_vh, nv, lay.stride);
    RecordEvent(r, Channel::kA, i, t, options, h);
    r.messages += f.out_degree;  // lost or not (Table 1's count)
    if (s.links_a) SendOnLinks(s, c, i, t, options, r);
  }
  // Then every message arrived by t takes effect (those just sent, too,
  // when their delay is 0).
  const bool delivered = s.links_a && DeliverOnLinks(s, c, t);
  if (s.links_a) {
    if (any || delivered) UpdateObserverSlopes(s, c);
  } else if (any) {
    UpdateObserverSlopesAfterBroadcasts(s, c);
  }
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

void CorrectObserver(const Simulator::Impl& s, SimulationContext::Buffers& c, int i) {
  const bool petm_c = s.problem.design.petm_c;
  const bool observer_omega = s.problem.simulation.observer_input == ObserverInput::kOmega;
  FollowerHeld& h = c.held[i];
  // The input the controller last sent (the applied one unless a PETM-C
  // message was lost); the left limit: PETM-C has not decided yet.
  const VectorXd& u_obs = petm_c && !observer_omega ? h.u_sent : h.omega;
  s.followers[i].kernel->Correction(c.y.data(), u_obs, h);
  if (s.followers[i].group >= 0) c.lane_corr_stale[s.followers[i].group] = 1;
}

void SensorInstantOfGroup(const Simulator::Impl& s, SimulationContext::Buffers& c, int k, double t,
                          const RunOptions& options, SimulationResult& r) {
  const LaneGroup& g = s.groups[k];
  const bool petm_c = s.problem.design.petm_c;
  const bool observer_omega = s.problem.simulation.observer_input == ObserverInput::kOmega;
  const bool output_b = s.problem.simulation.petm_b_signal == PetmBSignal::kOutput;
  double distance[kLanes];
  g.kernel->psi(c.lane_args[k], c.y.data(), output_b, c.lane_followers[k], distance);
  // With measurement noise the distance needs the instant's draw: CheckPetmB
  // computes it itself.
  const bool noise = s.problem.simulation.measurement_noise > 0.0;
  for (int l = 0; l < kLanes; ++l)
    CheckPetmB(s, c, g.members[l], t, options, r, true, noise ? nullptr : &distance[l]);
  double* const held_corr = c.lane_held[k].data() + kLanes * HeldLayoutOf(g.dims).corr;
  g.kernel->correction(c.lane_args[k], c.y.data(), !(petm_c && !observer_omega),
                       c.lane_followers[k], held_corr);
  if (petm_c) {
    for (int i : g.members) CheckPetmC(s, c, i, t, options, r);
  }
}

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
  }
}

}  // namespace petune::internal
