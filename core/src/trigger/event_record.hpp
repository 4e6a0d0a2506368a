// Private to petune::core: what the channel checks record in the result (an
// event, a lost message, a threshold under round-off), shared by PETM-A/B/C.
#pragma once

#include "simulator/simulator_impl.hpp"

namespace petune::internal {

// An event of channel ch of follower i at t: its count, time (when recorded)
// and the smallest inter-event time.
inline void RecordEvent(SimulationResult& r, Channel ch, int i, double t, const RunOptions& options,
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
inline void CheckRoundOff(SimulationResult& r, Channel ch, int i, double t, double threshold,
                          double noise, FollowerHeld& h) {
  const int k = static_cast<int>(ch);
  if (h.warned[k] || threshold >= noise) return;
  h.warned[k] = true;
  r.warnings.push_back(RoundOffWarning{ch, i + 1, t, threshold, noise});
}

// A message of channel ch sent by follower i at t that is lost.
inline void RecordLost(SimulationResult& r, Channel ch, int i, double t,
                       const RunOptions& options) {
  ChannelEvents& ev = r.events[static_cast<int>(ch)];
  ++ev.lost[i];
  if (options.record_event_times) ev.lost_times[i].push_back(t);  // capacity reserved
}

}  // namespace petune::internal
