// PETM-A (eq:26, eq:9, eq:10-3): at t_k = kT every agent decides on the
// pre-event states, the agents that fired broadcast Ŝ_i(t̄_i), v̂_i(t̄_i),
// and the observers' slopes Ŝ_i' (eq:5-1-1) follow the broadcasts held;
// with loss_a or delay_a each link's delivery on its own (network_model.hpp).
#include <Eigen/Core>
#include <algorithm>

#include "trigger/channel_checks.hpp"
#include "trigger/event_record.hpp"
#include "trigger/network_model.hpp"

namespace petune::internal {
namespace {

using Eigen::Map;
using Eigen::MatrixXd;
using Eigen::VectorXd;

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

// Ŝ_i' of follower i from the broadcasts held: Ŝ_i' = μ1 Σ_j a_ij
// (Ŝ_j(t̄_j) − Ŝ_i(t̄_i)) with Ŝ_0 = S (eq:5-1-1).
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

// Ŝ_i' of the followers that the broadcasts of the agents in c.fired_a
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
  for (int i : c.fired_a) {
    mark(i);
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
  // The thresholds of follower i (eq:9, eq:10-3, with the floors ῑ_S, ῑ_v: 0
  // unless set, x + 0.0 == x) and its decision.
  const auto decide = [&](int i, bool& fire_S, bool& fire_v, double& thr_S, double& thr_v) {
    const TriggerParams& q = s.triggers[i];
    thr_S = Threshold(q.iota_S, Decay(s, c, q.decay_S, t), q.iota_S_bar);
    thr_v = Threshold(q.iota_v, Decay(s, c, q.decay_v, t), q.iota_v_bar);
    fire_S = c.distance_S[i] > thr_S;
    fire_v = c.distance_v[i] > thr_v;
    return and_rule ? (fire_S && fire_v) : (fire_S || fire_v);
  };
  // Every agent decides first, on the pre-event states: a lane group four at
  // a time (its copies of Ŝ_i(t̄_i) are current, broadcasts come after), the
  // distances kept for the agents that fire, listed in c.fired_a.
  c.fired_a.clear();
  for (size_t k = 0; k < s.groups.size(); ++k) {
    const LaneGroup& g = s.groups[k];
    const LaneInstant& in = c.lane_instant[k];
    for (int l = 0; in.fire_a != 0 && l < kLanes; ++l) {
      if (!((in.fire_a >> l) & 1)) continue;
      const int i = g.members[l];
      c.fired_a.push_back(i);
      c.distance_S[i] = in.dS[l];
      c.distance_v[i] = in.dv[l];
    }
  }
  for (int i : s.solo) {
    s.followers[i].kernel->PetmADistances(y, c.held[i], c.distance_S[i], c.distance_v[i]);
    bool fire_S, fire_v;
    double thr_S, thr_v;
    if (decide(i, fire_S, fire_v, thr_S, thr_v)) c.fired_a.push_back(i);
  }
  const bool any = !c.fired_a.empty();
  if (!any && !s.links_a) return;
  // In follower order (the warnings' order).
  std::sort(c.fired_a.begin(), c.fired_a.end());
  // The agents that fire: a threshold under round-off is reported (the test
  // that fired; the same thresholds and decisions as above).
  for (int i : c.fired_a) {
    bool fire_S, fire_v;
    double thr_S, thr_v;
    decide(i, fire_S, fire_v, thr_S, thr_v);
    const FollowerData& f = s.followers[i];
    FollowerHeld& h = c.held[i];
    const internal::FollowerLayout& lay = f.layout;
    const auto Sh = StateBlock(c.y, lay.off_Sh, nv, nv, lay.stride);
    const auto vh = States(c.y, lay.off_vh, nv, lay.stride);
    const auto vb = States(c.y, lay.off_vb, nv, lay.stride);
    const double noise_S = kRoundOffUlps * kEps * (Sh.norm() + h.S_b.norm());
    const double noise_v = kRoundOffUlps * kEps * (Norm(vh) + Norm(vb));
    if (fire_S && thr_S < noise_S) {
      CheckRoundOff(r, Channel::kA, i, t, thr_S, noise_S, h);
    } else if (fire_v && thr_v < noise_v) {
      CheckRoundOff(r, Channel::kA, i, t, thr_v, noise_v, h);
    }
  }
  for (int i : c.fired_a) {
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

}  // namespace petune::internal
