#include "trigger/network_model.hpp"

#include <stdexcept>

#include "trigger/random_draws.hpp"

namespace petune::internal {

bool Lost(const SimulationOptions& o, Channel ch, int index, std::uint64_t& draws) {
  const double p = LossProbability(ch, o);
  return p > 0.0 && Uniform01(o.loss_seed, DrawStream(ch, index), draws++) < p;
}

double Delay(const Simulator::Impl& s, Channel ch, int index, InFlight& q) {
  const SimulationOptions& o = s.problem.simulation;
  const double bound = DelayBound(ch, o);
  if (!(bound > 0.0) || o.delay_distribution == DelayDistribution::kConstant) return bound;
  return bound * Uniform01(o.delay_seed, DrawStream(ch, index), q.delay_draws++);
}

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

}  // namespace petune::internal
