#include "channel_checks.hpp"

#include <Eigen/Core>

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

}  // namespace

// Ŝ_i' = μ1 Σ_j a_ij (Ŝ_j(t̄_j) − Ŝ_i(t̄_i)) with Ŝ_0 = S (eq:5-1-1).
void UpdateObserverSlopes(const Simulator::Impl& s, SimulationContext::Buffers& c) {
  const MatrixXd& S = s.problem.system.leader.S;
  for (size_t i = 0; i < s.followers.size(); ++i) {
    const FollowerData& f = s.followers[i];
    FollowerHeld& h = c.held[i];
    h.dS = (-f.degree) * h.S_b;
    if (f.a_i0 != 0.0) h.dS += S;
    for (int j : f.in_neighbors) h.dS += c.held[j].S_b;
    h.dS *= s.problem.design.mu1;
  }
}

void CheckPetmA(const Simulator::Impl& s, SimulationContext::Buffers& c, double t,
                const RunOptions& options, SimulationResult& r) {
  const Index nv = s.nv;
  const double* y = c.y.data();
  const bool and_rule = s.problem.simulation.trigger_rule == TriggerRule::kAnd;
  const int N = static_cast<int>(s.followers.size());
  bool any = false;
  for (int i = 0; i < N; ++i) {
    const FollowerData& f = s.followers[i];
    FollowerHeld& h = c.held[i];
    const double thr_S = Threshold(f.design.iota_S, Decay(s, c, f.decay_S, t), 0.0);
    const double thr_v = Threshold(f.design.iota_v, Decay(s, c, f.decay_v, t), 0.0);
    double dS = 0, dv = 0;
    f.kernel->PetmADistances(y, h, dS, dv);
    const bool fire_S = dS > thr_S;
    const bool fire_v = dv > thr_v;
    const bool fire = and_rule ? (fire_S && fire_v) : (fire_S || fire_v);
    c.fire_a[i] = fire;
    if (!fire) continue;
    any = true;
    Map<const MatrixXd> Sh(y + f.layout.off_Sh, nv, nv);
    const auto vh = c.y.segment(f.layout.off_vh, nv);
    const auto vb = c.y.segment(f.layout.off_vb, nv);
    const double noise_S = kRoundOffUlps * kEps * (Sh.norm() + h.S_b.norm());
    const double noise_v = kRoundOffUlps * kEps * (Norm(vh) + Norm(vb));
    // The test that fired with a threshold under round-off.
    if (fire_S && thr_S < noise_S) {
      CheckRoundOff(r, Channel::kA, i, t, thr_S, noise_S, h);
    } else if (fire_v && thr_v < noise_v) {
      CheckRoundOff(r, Channel::kA, i, t, thr_v, noise_v, h);
    }
  }
  if (!any) return;
  for (int i = 0; i < N; ++i) {
    if (!c.fire_a[i]) continue;
    const FollowerData& f = s.followers[i];
    FollowerHeld& h = c.held[i];
    h.S_b = Map<const MatrixXd>(y + f.layout.off_Sh, nv, nv);
    c.y.segment(f.layout.off_vb, nv) = c.y.segment(f.layout.off_vh, nv);
    RecordEvent(r, Channel::kA, i, t, options, h);
    r.messages += f.out_degree;
  }
  UpdateObserverSlopes(s, c);
}

void CheckPetmB(const Simulator::Impl& s, SimulationContext::Buffers& c, int i, double t,
                const RunOptions& options, SimulationResult& r) {
  const FollowerData& f = s.followers[i];
  FollowerHeld& h = c.held[i];
  const bool output_b = s.problem.simulation.petm_b_signal == PetmBSignal::kOutput;
  // ω_i, e_i, y_mi are those of the last step: PETM-A changed only v̄_i.
  f.kernel->Psi(c.y.data(), h);
  const double thr_b =
      Threshold(f.design.iota_psi, Decay(s, c, f.decay_psi, t), f.design.iota_psi_bar);
  const double dist_b = output_b ? Norm(h.ym - h.ym_held) : Norm(h.psi - h.psi_held);
  if (!(dist_b > thr_b)) return;
  const double noise = output_b ? kRoundOffUlps * kEps * (Norm(h.ym) + Norm(h.ym_held))
                                : kRoundOffUlps * kEps * (Norm(h.psi) + Norm(h.psi_held));
  CheckRoundOff(r, Channel::kB, i, t, thr_b, noise, h);
  h.psi_held = h.psi;
  h.ym_held = h.ym;
  RecordEvent(r, Channel::kB, i, t, options, h);
  ++r.messages;
}

void CorrectObserver(const Simulator::Impl& s, SimulationContext::Buffers& c, int i) {
  const bool petm_c = s.problem.design.petm_c;
  const bool observer_omega = s.problem.simulation.observer_input == ObserverInput::kOmega;
  FollowerHeld& h = c.held[i];
  // The applied input is the left limit: PETM-C has not decided yet.
  const VectorXd& u_obs = petm_c && !observer_omega ? h.u_held : h.omega;
  s.followers[i].kernel->Correction(c.y.data(), u_obs, h);
}

void CheckPetmC(const Simulator::Impl& s, SimulationContext::Buffers& c, int i, double t,
                const RunOptions& options, SimulationResult& r) {
  const FollowerData& f = s.followers[i];
  FollowerHeld& h = c.held[i];
  const double thr_c =
      Threshold(f.design.iota_omega, Decay(s, c, f.decay_omega, t), f.design.iota_omega_bar);
  if (!(Norm(h.omega - h.u_held) > thr_c)) return;
  CheckRoundOff(r, Channel::kC, i, t, thr_c,
                kRoundOffUlps * kEps * (Norm(h.omega) + Norm(h.u_held)), h);
  h.u_held = h.omega;
  RecordEvent(r, Channel::kC, i, t, options, h);
  ++r.messages;
  // The metrics see the new input (‖u_i‖², and e_i, y_mi through D_i, Dm_i).
  f.kernel->Outputs(c.y.data(), h.u_held, h);
}

}  // namespace petune::internal
