// Simulator::Simulate(): the run of a PET multi-agent system, in the order
// of the algorithm (docs/design.md §1): the result's buffers, the initial
// state, the events at t = 0, then over the merged sampling grid classical
// RK4 between instants and the channels' decisions at each instant, the
// metrics after every RK4 step, and the final state. Each step is a function
// below; the channels' decisions are in trigger/, the right-hand sides in
// kernels/.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>

#include "petune/core/channels.hpp"
#include "petune/core/simulator.hpp"
#include "simulator/run_metrics.hpp"
#include "simulator/sampling_grid.hpp"
#include "simulator/simulator_impl.hpp"
#include "simulator/stacked_stage.hpp"
#include "trigger/channel_checks.hpp"

namespace petune {
namespace internal {
namespace {

// A number for a message as people write it: "1e+08", "3.14" (std::to_string
// gave "100000000.000000", issue 27 item 6).
std::string Decimal(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", x);
  return text;
}

using Eigen::Map;
using Eigen::VectorXd;

// The result's buffers, sized up front so that the loop never allocates:
// the event records of every channel and follower (times when recorded) and
// the trajectories (one sample at t = 0 and one per RK4 step).
void SizeResult(const Simulator::Impl& s, const RunOptions& options, const SamplingGrid& grid0,
                SimulationResult& r) {
  const Problem& p = s.problem;
  const Index nv = s.nv;
  const int N = static_cast<int>(s.followers.size());
  const double horizon = p.simulation.horizon;
  const double max_step = p.simulation.max_step;
  for (const ChannelInfo& info : Channels()) {
    ChannelEvents& ev = r.events[static_cast<int>(info.channel)];
    ev.counts.assign(N, 0);
    ev.lost.assign(N, 0);
    ev.times.resize(N);
    ev.lost_times.resize(N);
    if (options.record_event_times) {
      for (int i = 0; i < N; ++i) {
        const double period = ChannelPeriod(info.channel, p.design, i);
        const size_t most = static_cast<size_t>(horizon / period) + 2;
        ev.times[i].reserve(most);
        const bool lossy = LossProbability(info.channel, p.simulation) > 0;
        const size_t receivers =
            info.channel == Channel::kA ? std::max(s.followers[i].out_degree, 1) : 1;
        if (lossy) ev.lost_times[i].reserve(most * receivers);
      }
    }
  }
  r.warnings.reserve(static_cast<size_t>(kChannelCount) * N);
  Trajectories& tr = r.trajectories;
  if (options.record_trajectories) {
    // Walk the grid once to count the steps.
    size_t samples = 1;
    SamplingGrid g = grid0;
    double t_prev = 0;
    while (g.Next()) {
      samples += StepsPerInterval(g.now() - t_prev, max_step);
      t_prev = g.now();
    }
    r.has_trajectories = true;
    tr.t.reserve(samples);
    tr.v.resize(nv, samples);
    for (int i = 0; i < N; ++i) {
      const FollowerData& f = s.followers[i];
      tr.r.emplace_back(f.ne, samples);
      tr.y.emplace_back(f.ny, samples);
      tr.e.emplace_back(f.ne, samples);
      tr.u.emplace_back(f.m, samples);
      tr.e_norm.emplace_back(samples);
    }
  }
}

// The state at t = 0: v(0) = v0 (eq:1), x_i(0) = x0_i, the estimators their
// initial values (zero by default, docs/design.md §1), and the per-run
// bookkeeping of the held values reset.
void SetInitialState(const Simulator::Impl& s, SimulationContext::Buffers& c) {
  const Problem& p = s.problem;
  const Index nv = s.nv;
  VectorXd& y = c.y;
  y.setZero();
  y.segment(0, nv) = p.system.leader.v0;
  for (size_t i = 0; i < s.followers.size(); ++i) {
    const FollowerData& f = s.followers[i];
    const InitialEstimates& init = f.initial;
    const FollowerLayout& lay = f.layout;
    States(y, lay.off_x, f.n, lay.stride) = p.system.followers[i].x0;
    if (init.x_hat.size() > 0) States(y, lay.off_xh, f.n, lay.stride) = init.x_hat;
    if (init.v_hat.size() > 0) States(y, lay.off_vh, nv, lay.stride) = init.v_hat;
    auto Z = StateBlock(y, lay.off_Z, f.n + f.m, nv, lay.stride);
    if (init.X_hat.size() > 0) Z.topRows(f.n) = init.X_hat;
    if (init.U_hat.size() > 0) Z.bottomRows(f.m) = init.U_hat;
    if (init.S_hat.size() > 0) StateBlock(y, lay.off_Sh, nv, nv, lay.stride) = init.S_hat;
    FollowerHeld& h = c.held[i];
    std::fill(std::begin(h.last_event), std::end(h.last_event), 0.0);
    std::fill(std::begin(h.warned), std::end(h.warned), false);
    h.noise_draws = 0;
    std::fill(std::begin(h.loss_draws), std::end(h.loss_draws), std::uint64_t{0});
  }
  std::fill(c.decay_time.begin(), c.decay_time.end(), kNaN);
}

// The lane groups' copies of their followers' held values (LaneHeldLayout),
// before an interval of the sampling grid.
void RefreshLaneHeld(const Simulator::Impl& s, SimulationContext::Buffers& c) {
  // Ŝ_i(t̄_i) and Ŝ_i' change with PETM-A events only, u_i's held and sent
  // values with PETM-C only (the observer's correction is written to the
  // lanes where it is made: CorrectObserver and the lane kernels).
  const bool inputs = s.problem.design.petm_c;
  for (size_t k = 0; k < s.groups.size(); ++k) {
    const LaneGroup& g = s.groups[k];
    const bool slopes = c.lane_slopes_stale[k];
    c.lane_slopes_stale[k] = 0;
    if (!slopes && !inputs) continue;
    const LaneHeldLayout o = HeldLayoutOf(g.dims);
    double* const held = c.lane_held[k].data();
    for (int l = 0; l < kLanes; ++l) {
      const FollowerHeld& h = c.held[g.members[l]];
      const auto put = [&](int at, const auto& values) {
        for (Index j = 0; j < values.size(); ++j) held[kLanes * (at + j) + l] = values.data()[j];
      };
      if (slopes) {
        put(o.S_b, h.S_b);
        put(o.dS, h.dS);
      }
      if (inputs) {
        put(o.u_held, h.u_held);
        put(o.u_sent, h.u_sent);
      }
    }
  }
}

// t = 0 is an event of every channel (not counted): PETM-A's broadcasts
// Ŝ_i(t̄_i) = Ŝ_i(0), v̄_i(0) = v̂_i(0) delivered on every link, the
// observers' slopes (eq:5-1-1), PETM-C's u_i(0) = ω_i(0), PETM-B's ψ_i(0)
// (y_mi(0)) sent and held, and the observer correction (eq:11) on the first
// sensor interval.
void EventsAtZero(const Simulator::Impl& s, SimulationContext::Buffers& c) {
  const Index nv = s.nv;
  const int N = static_cast<int>(s.followers.size());
  VectorXd& y = c.y;
  for (int i = 0; i < N; ++i) {
    const FollowerData& f = s.followers[i];
    FollowerHeld& h = c.held[i];
    const FollowerLayout& lay = f.layout;
    h.S_b = StateBlock(y, lay.off_Sh, nv, nv, lay.stride);
    // v̄_i(0) = v̂_i(0)
    States(y, lay.off_vb, nv, lay.stride) = States(y, lay.off_vh, nv, lay.stride);
  }
  // t = 0's broadcasts are delivered on every link; nothing is in flight.
  for (size_t e = 0; e < s.links.size(); ++e) {
    InFlight& q = c.flight_a[e];
    const FollowerData& from = s.followers[s.links[e].from];
    q.held = Map<const VectorXd>(c.held[s.links[e].from].S_b.data(), nv * nv);
    y.segment(s.links[e].off_copy, nv) = States(y, from.layout.off_vb, nv, from.layout.stride);
  }
  for (auto* flights : {&c.flight_a, &c.flight_b, &c.flight_c}) {
    for (InFlight& q : *flights) {
      std::fill(q.active.begin(), q.active.end(), 0);
      q.held_sent = 0.0;
      q.loss_draws = q.delay_draws = 0;
    }
  }
  UpdateObserverSlopes(s, c);
  for (int i = 0; i < N; ++i) {
    const FollowerData& f = s.followers[i];
    FollowerHeld& h = c.held[i];
    f.kernel->Omega(y.data(), h);
    h.u_held = h.omega;  // PETM-C event at 0: u_i(0) = ω_i(0)
    h.u_sent = h.u_held;
    f.kernel->Outputs(y.data(), h.omega, h);
    f.kernel->Psi(y.data(), h);
    // The sensor's reading at 0 is noisy too (delivered: t = 0's events are).
    MeasurementAtSensorInstant(s, i, h);
    h.psi_held = h.psi_sent;
    h.ym_held = h.ym_sent;
    CorrectObserver(s, c, i);  // u_sent = ω_i(0): the observer input either way
  }
  RefreshLaneHeld(s, c);
}

// ω_i, e_i and y_mi at the current y for the applied input, after every RK4
// step: the sampling instant's checks and the metrics share them. (The lane
// groups' last RK4 stage evaluates theirs: `groups` false.)
void EvaluateOutputs(const Simulator::Impl& s, SimulationContext::Buffers& c, bool groups) {
  for (size_t k = 0; groups && k < s.groups.size(); ++k)
    s.groups[k].kernel->evaluate_outputs(c.lane_args[k], c.y.data(), c.lane_followers[k]);
  for (int i : s.solo) s.followers[i].kernel->EvaluateOutputs(c.y.data(), c.held[i]);
}

// The metrics' sample at t; a recorded one reads the lane groups' outputs
// from their followers' FollowerHeld.
void Sample(const Simulator::Impl& s, SimulationContext::Buffers& c, const RunOptions& options,
            RunMetrics& metrics, double t) {
  if (options.record_trajectories) {
    for (size_t k = 0; k < s.groups.size(); ++k) SyncLaneOutputs(s, c, k);
  }
  metrics.Sample(c, t);
}

// RunOptions::cancel and deadline, looked at every kCancelCheckSteps RK4
// steps (and before the first).
class CancelWatch {
 public:
  explicit CancelWatch(const RunOptions& options)
      : options_(options),
        watched_(options.cancel != nullptr ||
                 options.deadline != std::chrono::steady_clock::time_point::max()) {}
  // True, with r's status, end_time and message, when the run ends before
  // step k of the interval from t (steps of h).
  bool Ends(double t, Index k, double h, SimulationResult& r) {
    if (!watched_ || --until_check_ >= 0) return false;
    until_check_ = kCancelCheckSteps - 1;
    const bool cancelled =
        options_.cancel != nullptr && options_.cancel->load(std::memory_order_relaxed);
    if (!cancelled && !(std::chrono::steady_clock::now() > options_.deadline)) return false;
    r.status = cancelled ? SimulationStatus::kCancelled : SimulationStatus::kTimeLimit;
    r.end_time = t + static_cast<double>(k) * h;
    r.message = std::string(cancelled ? "cancelled" : "time limit reached") +
                " at t = " + Decimal(r.end_time) + " s";
    return true;
  }

 private:
  const RunOptions& options_;
  const bool watched_;
  std::int64_t until_check_ = 0;  // steps until the next look (0: look before the first)
};

// With RunOptions::stop_out_of_scope, a run that left its scope stops there.
bool StopsOutOfScope(const RunOptions& options, SimulationResult& r) {
  if (!options.stop_out_of_scope || !r.scope_exit.out()) return false;
  r.status = SimulationStatus::kStopped;
  r.end_time = r.scope_exit.time;
  return true;
}

// What the lane groups' last RK4 stage evaluates after a step
// (LaneInstant): the divergence check and, on the step that reaches the
// instant t, the decisions of the channels that can be decided on the new
// states alone: PETM-A on its grid; PETM-B, the observer corrections and
// PETM-C of a group whose four followers are all on their sensor grids
// (LaneGroup::decides_b, corrects, decides_c say which; a sensor that does
// not fire then does nothing else). The run's constants once per run:
void InitLaneInstants(const Simulator::Impl& s, SimulationContext::Buffers& c,
                      const RunOptions& options) {
  const SimulationOptions& so = s.problem.simulation;
  for (size_t k = 0; k < s.groups.size(); ++k) {
    LaneInstant& in = c.lane_instant[k];
    in.limit = options.divergence_limit;
    in.and_rule = so.trigger_rule == TriggerRule::kAnd;
    in.output_b = so.petm_b_signal == PetmBSignal::kOutput;
    in.from_omega = !(s.problem.design.petm_c && so.observer_input != ObserverInput::kOmega);
    in.held_corr = c.lane_held[k].data() + kLanes * HeldLayoutOf(s.groups[k].dims).corr;
  }
}
// and per step: at t (`grid` non-null: the step reaches the instant) or
// nothing but the divergence check.
void PrepareInstants(const Simulator::Impl& s, SimulationContext::Buffers& c,
                     const SamplingGrid* grid, double t) {
  if (grid != nullptr && grid->on_a()) {
    for (int k : s.rates_a) Decay(s, c, k, t);
  }
  for (size_t k = 0; k < s.groups.size(); ++k) {
    const LaneGroup& g = s.groups[k];
    LaneInstant& in = c.lane_instant[k];
    in.decay = nullptr;
    if (grid == nullptr) continue;
    in.decay = c.decay.data();
    in.petm_a = grid->on_a();
    bool sensor = true;
    for (int i : g.members) sensor = sensor && grid->on_sensor(i);
    in.petm_b = sensor && g.decides_b;
    in.correction = sensor && g.corrects;
    in.petm_c = sensor && g.decides_c;
    for (int l = 0; l < kLanes; ++l) {
      if (in.petm_b) Decay(s, c, g.args.decay_psi[l], t);
      if (in.petm_c) Decay(s, c, g.args.decay_omega[l], t);
    }
  }
}

// Whether every state is finite and within `limit`: the lane groups'
// blocks as their last stage found them, the rest here.
bool StatesWithinLimit(const Simulator::Impl& s, const SimulationContext::Buffers& c,
                       double limit) {
  for (const LaneInstant& in : c.lane_instant) {
    if (!in.within) return false;
  }
  const double* y = c.y.data();
  return WithinLimit(y, s.nv, limit) &&
         WithinLimit(y + s.lanes_end, s.state_size - s.lanes_end, limit);
}

// Classical RK4 from t to the next instant t_next in equal steps of at most
// max_step, y ← y + h/6 (k1 + 2 k2 + 2 k3 + k4) (eq:1, eq:2-1 and the
// estimators), the held values constant on the interval; the metrics after
// each step before t_next (the instant's own sample follows its checks).
// False when the run ends on the way: diverged, cancelled, time limit, or
// stopped out of scope. Inlined: the call would cost more than the paper
// example's interval.
[[gnu::always_inline]] inline bool IntegrateInterval(const Simulator::Impl& s,
                                                     SimulationContext::Buffers& c,
                                                     const SamplingGrid& grid, double t,
                                                     double t_next, const RunOptions& options,
                                                     CancelWatch& watch, RunMetrics& metrics,
                                                     SimulationResult& r) {
  // The held values changed at the last instant's checks (or at t = 0).
  RefreshLaneHeld(s, c);
  // StepsPerInterval's common case without the call: one step.
  const double max_step = s.problem.simulation.max_step;
  const Index steps =
      (t_next - t) / max_step - 1e-9 <= 1.0 ? 1 : StepsPerInterval(t_next - t, max_step);
  // (One step is the common case: no division on the way to the first stage.)
  const double h_step = steps == 1 ? t_next - t : (t_next - t) / static_cast<double>(steps);
  // Built in place (copies of them read back in whole what was just stored
  // in halves, which stalls).
  const double half = 0.5 * h_step;
  const StageStep stages[4] = {{StageKind::kFirst, half, 0.0, 0.0},
                               {StageKind::kMiddle, half, 0.0, half},
                               {StageKind::kMiddle, h_step, 0.0, half},
                               {StageKind::kLast, 0.0, h_step / 6.0, h_step}};
  double* const y = c.y.data();
  double* const point_a = c.stage_a.data();
  double* const point_b = c.stage_b.data();
  for (Index k = 0; k < steps; ++k) {
    if (watch.Ends(t, k, h_step, r)) break;
    // The lanes decide at t_next after its step (no decisions inside).
    if (k == 0 || k + 1 == steps) PrepareInstants(s, c, k + 1 == steps ? &grid : nullptr, t_next);
    if (s.one_group) {
      // The same four stages in one call.
      s.groups[0].kernel->step(c.lane_args[0], y, c.acc.data(), point_a, point_b, stages,
                               &c.lane_followers[0], &c.lane_instant[0]);
    } else {
      s.Stage<StageKind::kFirst>(c, y, point_a, stages[0]);         // k1 at y
      s.Stage<StageKind::kMiddle>(c, point_a, point_b, stages[1]);  // k2 at y + (h/2) k1
      s.Stage<StageKind::kMiddle>(c, point_b, point_a, stages[2]);  // k3 at y + (h/2) k2
      s.Stage<StageKind::kLast>(c, point_a, nullptr, stages[3]);    // k4 at y + h k3
    }
    const double t_step = (k + 1 == steps) ? t_next : t + (k + 1) * h_step;
    if (!StatesWithinLimit(s, c, options.divergence_limit)) {
      r.status = SimulationStatus::kDiverged;
      r.end_time = t_step;
      // Off the hot path: the run is over.
      r.message = "state exceeded " + Decimal(options.divergence_limit) +
                  " (or became non-finite) at t = " + Decimal(t_step) + " s" +
                  StepHint(s.problem, h_step);
      break;
    }
    EvaluateOutputs(s, c, false);
    if (k + 1 < steps) {
      Sample(s, c, options, metrics, t_step);
      if (options.stop_out_of_scope && r.scope_exit.out()) break;
    }
  }
  if (r.status != SimulationStatus::kCompleted) return false;
  return !StopsOutOfScope(options, r);
}

// The channels' decisions at instant t, in the order of the channel table
// (trigger/channel_checks.hpp): PETM-A of all agents (eq:26), then per
// follower on its sensor grid PETM-B (eq:26-1-1), the observer correction
// (eq:11) and PETM-C (eq:26-1-1-1).
void ChannelsAtInstant(const Simulator::Impl& s, SimulationContext::Buffers& c,
                       const SamplingGrid& grid, double t, const RunOptions& options,
                       SimulationResult& r) {
  // The lane groups decided what they could in their last stage.
  if (grid.on_a()) CheckPetmA(s, c, t, options, r);
  const bool petm_c = s.problem.design.petm_c;
  const auto sensor_instant = [&](int i) {
    if (!grid.on_sensor(i)) return;
    CheckPetmB(s, c, i, t, options, r);
    CorrectObserver(s, c, i);
    if (petm_c) CheckPetmC(s, c, i, t, options, r);
  };
  // A lane group with all four followers on their grids does its
  // followers' part four at a time (the followers are independent here).
  // Its outputs are copied to its followers unless its last stage decided
  // everything and none of them fired.
  for (size_t k = 0; k < s.groups.size(); ++k) {
    bool all = true, any = false;
    for (int i : s.groups[k].members) {
      all = all && grid.on_sensor(i);
      any = any || grid.on_sensor(i);
    }
    const LaneInstant& in = c.lane_instant[k];
    const bool quiet = all && in.petm_b && in.fire_b == 0 && in.correction &&
                       (!petm_c || (in.petm_c && in.fire_c == 0));
    if (any && !quiet) SyncLaneOutputs(s, c, k);
    if (all) {
      SensorInstantOfGroup(s, c, static_cast<int>(k), t, options, r, c.lane_instant[k]);
    } else {
      for (int i : s.groups[k].members) sensor_instant(i);
    }
  }
  for (int i : s.solo) sensor_instant(i);
}

// The states at the end of the run: the leader's v, the plants' x_i and the
// estimators (Ŝ_i, v̂_i, X̂_i, Û_i, x̂_i).
void RecordFinalState(const Simulator::Impl& s, const SimulationContext::Buffers& c,
                      SimulationResult& r) {
  const Index nv = s.nv;
  const VectorXd& y = c.y;
  r.final_v = y.head(nv);
  for (const FollowerData& f : s.followers) {
    const FollowerLayout& lay = f.layout;
    r.final_x.push_back(States(y, lay.off_x, f.n, lay.stride));
    InitialEstimates est;
    est.S_hat = StateBlock(y, lay.off_Sh, nv, nv, lay.stride);
    est.v_hat = States(y, lay.off_vh, nv, lay.stride);
    const auto Z = StateBlock(y, lay.off_Z, f.n + f.m, nv, lay.stride);
    est.X_hat = Z.topRows(f.n);
    est.U_hat = Z.bottomRows(f.m);
    est.x_hat = States(y, lay.off_xh, f.n, lay.stride);
    r.final_estimates.push_back(std::move(est));
  }
}

// end_time and the convergence time by how the run ended (t: the last
// instant reached).
void Conclude(double t, double convergence_time, SimulationResult& r) {
  if (r.status == SimulationStatus::kCompleted) {
    r.end_time = t;
    r.convergence_time = convergence_time;
  } else if (r.status == SimulationStatus::kDiverged) {
    r.convergence_time = kNaN;
    r.final_error = std::numeric_limits<double>::infinity();
  } else {
    r.convergence_time = kNaN;  // stopped: unknown, beyond the deadline
  }
}

}  // namespace
}  // namespace internal

SimulationResult Simulator::Simulate(SimulationContext& context, const RunOptions& options) const {
  const Impl& s = *impl_;
  SimulationContext::Buffers& c = context.buffers();
  if (c.owner != &s) {
    throw std::invalid_argument(
        "Simulator::Simulate: the context was created by another Simulator (use this one's "
        "CreateContext)");
  }
  // What this run records must fit too (the constructor checked a run that
  // records nothing).
  if (options.record_trajectories || options.record_event_times)
    CheckMemoryLimit(s.problem, options);
  SimulationResult r;
  const internal::SamplingGrid grid0(s.problem);
  internal::SizeResult(s, options, grid0, r);
  internal::SetInitialState(s, c);
  internal::InitLaneInstants(s, c, options);
  internal::EventsAtZero(s, c);
  internal::RunMetrics metrics(s, options, r);
  internal::EvaluateOutputs(s, c, true);
  internal::Sample(s, c, options, metrics, 0.0);

  // The loop over the merged sampling grid: RK4 to the next instant, the
  // channels' decisions there, then the instant's sample of the metrics.
  internal::SamplingGrid grid = grid0;
  internal::CancelWatch watch(options);
  double t = 0.0;
  r.status = SimulationStatus::kCompleted;
  while (grid.Next()) {
    const double t_next = grid.now();
    if (!internal::IntegrateInterval(s, c, grid, t, t_next, options, watch, metrics, r)) break;
    t = t_next;
    internal::ChannelsAtInstant(s, c, grid, t, options, r);
    if (r.messages > options.message_limit && !r.scope_exit.out()) {
      r.scope_exit = {ScopeExitReason::kMessages, t, r.messages, metrics.last_max_error(),
                      metrics.convergence_time()};
    }
    internal::Sample(s, c, options, metrics, t);
    if (internal::StopsOutOfScope(options, r)) break;
  }
  internal::RecordFinalState(s, c, r);
  internal::Conclude(t, metrics.convergence_time(), r);
  return r;
}

SimulationResult Simulator::Simulate(const RunOptions& options) const {
  auto context = CreateContext();
  return Simulate(*context, options);
}

SimulationResult Simulate(const Problem& problem, const RunOptions& options) {
  return Simulator(problem).Simulate(options);
}

}  // namespace petune
