// Private to petune::core: the network model beyond the paper
// (docs/robustness.md; off by default): a message lost with the channel's
// probability, or delayed by its bound (constant, or uniform in [0, bound]),
// and the fixed pools of messages in flight (InFlight) that the delays need.
// Inline: the checks call Arrived at every instant of a delayed channel.
#pragma once

#include <cstdint>
#include <stdexcept>

#include "simulator/simulator_impl.hpp"
#include "trigger/random_draws.hpp"

namespace petune::internal {

// Whether the message on channel ch's stream `index` (a follower for PETM-B
// and PETM-C, a link for PETM-A) is lost: one draw per message, counted in
// `draws`, when the channel's loss probability is positive.
inline bool Lost(const SimulationOptions& o, Channel ch, int index, std::uint64_t& draws) {
  const double p = LossProbability(ch, o);
  return p > 0.0 && Uniform01(o.loss_seed, DrawStream(ch, index), draws++) < p;
}

// The delay of the next message on a link of channel ch (SimulationOptions::
// delay_*): the bound, or bound · U(0, 1) drawn from (delay_seed, link, count).
inline double Delay(const Simulator::Impl& s, Channel ch, int index, InFlight& q) {
  const SimulationOptions& o = s.problem.simulation;
  const double bound = DelayBound(ch, o);
  if (!(bound > 0.0) || o.delay_distribution == DelayDistribution::kConstant) return bound;
  return bound * Uniform01(o.delay_seed, DrawStream(ch, index), q.delay_draws++);
}

// A free slot of q for a message sent at t arriving at t + d. The pool holds
// InFlightSlots: at an instant, before its deliveries, the messages in
// flight were sent at most ceil(bound / period) instants earlier, and no
// more than the horizon's instants were sent.
inline int Push(InFlight& q, double t, double d) {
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
inline int Arrived(InFlight& q, double t, double tol) {
  int newest = -1;
  for (int k = 0; k < q.capacity; ++k) {
    if (!q.active[k] || q.arrive[k] > t + tol) continue;
    q.active[k] = 0;
    if (q.sent[k] > q.held_sent && (newest < 0 || q.sent[k] > q.sent[newest])) newest = k;
  }
  if (newest >= 0) q.held_sent = q.sent[newest];
  return newest;
}

}  // namespace petune::internal
