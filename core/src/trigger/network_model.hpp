// Private to petune::core: the network model beyond the paper
// (docs/robustness.md; off by default): a message lost with the channel's
// probability, or delayed by its bound (constant, or uniform in [0, bound]),
// and the fixed pools of messages in flight (InFlight) that the delays need.
#pragma once

#include <cstdint>

#include "simulator/simulator_impl.hpp"

namespace petune::internal {

// Whether the message on channel ch's stream `index` (a follower for PETM-B
// and PETM-C, a link for PETM-A) is lost: one draw per message, counted in
// `draws`, when the channel's loss probability is positive.
bool Lost(const SimulationOptions& o, Channel ch, int index, std::uint64_t& draws);

// The delay of the next message on a link of channel ch (SimulationOptions::
// delay_*): the bound, or bound · U(0, 1) drawn from (delay_seed, link, count).
double Delay(const Simulator::Impl& s, Channel ch, int index, InFlight& q);

// A free slot of q for a message sent at t arriving at t + d. The pool holds
// ceil(bound / period) + 1 slots: at an instant, before its deliveries, the
// messages in flight were sent at most ceil(bound / period) instants earlier.
int Push(InFlight& q, double t, double d);

// The messages of q arrived by t (at t + d >= t − tol) leave the link; the
// newest sent among them, if newer than what the receiver holds, is the
// slot returned (its values are still in the slot), else −1.
int Arrived(InFlight& q, double t, double tol);

}  // namespace petune::internal
