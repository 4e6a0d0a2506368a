// The PET multi-agent simulator (docs/design.md §1).
//
// Drake-style split: a Simulator is built once from a validated Problem and
// is immutable; every run uses its own SimulationContext (all buffers), so
// one Simulator drives many simultaneous runs on many threads. Nothing is
// allocated on the heap inside the integration loop.
//
// Semantics the paper leaves open (docs/design.md §1):
//  * t = 0 is an event of every channel; counts are triggers at 0 < t <= horizon.
//  * At an instant on several grids: PETM-A decisions of all agents first (on
//    the pre-event states), then sensor sampling, PETM-B, PETM-C.
//  * Periods T and 𝒯^i need not be commensurate: the merged grid of all
//    sampling instants is simulated; instants closer than 1e-9·period merge.
//  * Signals sampled at an instant (y_mi, ψ_i, ω_i) are left limits: the held
//    actuator value that PETM-C may replace at that instant is still applied.
//  * A delayed message (SimulationOptions::delay_*) sent at t takes effect at
//    the receiver's first instant of its channel's grid at or after t + d.
#pragma once

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "petune/core/channels.hpp"
#include "petune/core/model.hpp"

namespace petune {

enum class SimulationStatus {
  kNotRun,     // Summary not filled yet
  kCompleted,  // reached the horizon
  kDiverged,   // a state became non-finite or exceeded the divergence limit
  kStopped,    // ended early: out of the caller's scope (RunOptions::stop_out_of_scope)
  kCancelled,  // ended early: RunOptions::cancel was set; the metrics cover [0, end_time] only
  kTimeLimit,  // ended early: RunOptions::deadline passed (wall clock); partial like kCancelled
};
const char* SimulationStatusName(SimulationStatus status);

// A threshold ι e^{−γt} (+ ῑ) below the floating-point resolution of the
// quantity it is compared with: triggers from then on fire on round-off.
struct RoundOffWarning {
  Channel channel;
  int follower;      // 1-based
  double time;       // first trigger with the threshold below round-off
  double threshold;  // threshold at that time
  double noise;      // round-off level of the compared quantity
  std::string Message() const;
};

struct ChannelEvents {
  // Trigger instants t > 0 per follower (t = 0 is an event but not a trigger).
  std::vector<std::vector<double>> times;
  std::vector<int> counts;  // per follower, counts[i] == times[i].size() when recorded
  // The messages lost on their link (SimulationOptions::loss_a, loss_b,
  // loss_c), per sending follower. PETM-B and PETM-C: of the counts, so
  // counts − lost were delivered; PETM-A: of the deliveries (a broadcast is
  // out-degree messages), so its messages − lost were delivered.
  std::vector<int> lost;
  // The send times of the lost messages per sender, when event times are
  // recorded (a PETM-A broadcast appears once per lost delivery).
  std::vector<std::vector<double>> lost_times;
  int total() const;
  // Smallest interval between consecutive events including t = 0; NaN when
  // no follower triggered.
  double min_inter_event = std::numeric_limits<double>::quiet_NaN();
};

// Sampled trajectories, one column per grid instant (merged grid).
struct Trajectories {
  std::vector<double> t;
  Eigen::MatrixXd v;                  // nv x samples, leader state
  std::vector<Eigen::MatrixXd> r;     // per follower: reference −F_i v (ne x samples)
  std::vector<Eigen::MatrixXd> y;     // per follower: y_mi (ny x samples)
  std::vector<Eigen::MatrixXd> e;     // per follower: e_i (ne x samples)
  std::vector<Eigen::MatrixXd> u;     // per follower: u_i applied (m x samples)
  std::vector<Eigen::VectorXd> e_norm;  // per follower: ‖e_i‖ (samples)
};

// The first instant at which a run left the caller's scope (RunOptions).
enum class ScopeExitReason { kNone, kMessages, kConvergence };
struct ScopeExit {
  ScopeExitReason reason = ScopeExitReason::kNone;
  double time = std::numeric_limits<double>::quiet_NaN();  // s
  // The run at that instant (what a pruned run still knows): messages so
  // far, max_i ‖e_i‖ at the latest step, and the convergence time it would
  // have if the error stayed below tol from then on (NaN when it is not
  // below tol).
  int messages = 0;
  double max_error = std::numeric_limits<double>::quiet_NaN();
  double convergence_so_far = std::numeric_limits<double>::quiet_NaN();
  bool out() const { return reason != ScopeExitReason::kNone; }
};

struct SimulationResult {
  SimulationStatus status = SimulationStatus::kNotRun;
  // Why it diverged (with a hint when the step is too large for the fastest
  // mode, see FastestMode) or where it was cancelled.
  std::string message;
  double end_time = 0.0;

  std::array<ChannelEvents, kChannelCount> events;  // indexed by Channel
  int messages = 0;  // PETM-A broadcasts x out-degree + PETM-B + PETM-C (Table 1)

  // Metrics on the RK4 step grid. NaN convergence_time = not converged.
  double convergence_time = std::numeric_limits<double>::quiet_NaN();
  double final_error = 0.0;     // max_i ‖e_i‖ over [horizon − final_window, horizon]
  double max_error = 0.0;       // max_i ‖e_i‖ over the whole run
  double iae = 0.0;             // Σ_i ∫ ‖e_i‖ dt
  double ise = 0.0;             // Σ_i ∫ ‖e_i‖² dt
  double control_effort = 0.0;  // Σ_i ∫ ‖u_i‖² dt

  // States at end_time: the leader, the plants and the estimators (Ŝ_i, v̂_i,
  // X̂_i, Û_i, x̂_i), e.g. to check convergence or to warm-start a run.
  Eigen::VectorXd final_v;
  std::vector<Eigen::VectorXd> final_x;
  std::vector<InitialEstimates> final_estimates;

  std::vector<RoundOffWarning> warnings;
  ScopeExit scope_exit;  // kNone unless RunOptions set a scope and the run left it
  bool has_trajectories = false;
  Trajectories trajectories;

  bool converged() const { return convergence_time == convergence_time; }
  const ChannelEvents& channel(Channel c) const { return events[static_cast<int>(c)]; }
  std::string BriefReport() const;
};

struct RunOptions {
  bool record_trajectories = true;  // false: summary-only mode (for tuning)
  bool record_event_times = true;   // false: counts and min inter-event only
  double divergence_limit = 1e8;    // any state beyond this: diverged
  // Scope (the pruning of tuning runs, docs/pareto.md). A run leaves it when
  // it has sent more than `message_limit` messages, or when max_i ‖e_i‖ >= tol
  // at a step after `convergence_deadline` (its convergence time, the last
  // downward crossing of tol, then exceeds the deadline). The first such
  // instant is SimulationResult::scope_exit; with `stop_out_of_scope` the
  // run ends there (status kStopped), otherwise it goes on to the horizon
  // with the same scope_exit. Both limits are off (infinite) by default.
  double message_limit = std::numeric_limits<double>::infinity();
  double convergence_deadline = std::numeric_limits<double>::infinity();
  bool stop_out_of_scope = false;
  // Cancellation from another thread or a signal handler: when *cancel
  // becomes true the run ends within kCancelCheckSteps RK4 steps (well
  // under a second for any problem within simulation.step_limit) with status
  // kCancelled. A cancelled result is partial, not a shorter run: its metrics
  // must not be reported or journaled as an evaluation. The flag is only
  // read (relaxed), never reset; one flag may serve many simultaneous runs.
  // nullptr: not cancellable.
  const std::atomic<bool>* cancel = nullptr;
  // A wall-clock limit (a tuning run's per-evaluation time limit): looked at
  // with `cancel`, every kCancelCheckSteps steps; past it the run ends with
  // status kTimeLimit. Depends on the machine's speed, unlike step_limit.
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
};

// How often a run looks at RunOptions::cancel: every this many RK4 steps
// (and before the first). A relaxed load, so the cost is nil either way;
// the interval only bounds the reaction time.
inline constexpr std::int64_t kCancelCheckSteps = 1024;

// The work a run of `problem` needs, known before it starts. Lower bounds:
// the merged grid of incommensurate periods has more instants, and an
// interval between instants that is not a multiple of max_step takes one
// more step.
struct SimulationWork {
  double sampling_instants = 0;  // horizon / min(T, Ts_i): the finest grid alone
  double rk4_steps = 0;          // max(sampling_instants, horizon / max_step)
};
SimulationWork EstimateWork(const Problem& problem);

// Throws WorkLimitError when EstimateWork(problem).rk4_steps exceeds
// problem.simulation.step_limit. The message names the parameter to blame
// (the horizon when even the coarsest of T, Ts_i and max_step gives too many
// steps, else the finest of them), the count, and the settings that lower
// the count or raise the limit. Simulator's constructor calls it.
void CheckWorkLimit(const Problem& problem);
// The memory a run of `problem` needs, in bytes, known before it starts:
// upper bounds of what the Simulator, one SimulationContext and the run's
// result allocate, part by part (docs/design.md §1). The pools of messages
// in flight hold, per link, min(ceil(delay / period), messages sent within
// the horizon) + 1 slots; the records are sized for the worst case (an
// event at every instant, a sample at every RK4 step), as the run reserves
// them before the loop (nothing is allocated inside it).
struct SimulationMemory {
  double model = 0;  // the stacked state's four buffers, held values, kernels, links
  // The messages in flight per channel (delay_a, delay_b, delay_c): the
  // pools' bytes (PETM-A's with the slots' states in the four buffers),
  // and the slots of its largest pool (0: the channel has no delay).
  std::array<double, kChannelCount> in_flight{};
  std::array<double, kChannelCount> slots{};
  double trajectories = 0;  // RunOptions::record_trajectories
  double event_times = 0;   // RunOptions::record_event_times
  double total() const;
};
// `options` says what the run records; the Simulator's constructor checks a
// run that records nothing (the least any run needs), Simulate its own.
SimulationMemory EstimateMemory(const Problem& problem, const RunOptions& options);

// Throws WorkLimitError when EstimateMemory(problem, options).total()
// exceeds problem.simulation.memory_limit (or a pool would need more slots
// than an int counts). The message names the parameter to blame (the delay
// of the channel whose messages in flight take the most, or the horizon
// when the delay is longer than the horizon or the records take the most),
// the bytes, and the settings that lower them or raise the limit.
void CheckMemoryLimit(const Problem& problem, const RunOptions& options);

// A work count for a message: exact below a million, else 3 digits
// ("1.5e+301"); an overflowed ratio is "more than 1.8e+308".
std::string FormatWorkCount(double count);

// The number of equal RK4 steps, none longer than max_step, that cover an
// interval of length dt > 0: ceil(dt / max_step) (less a 1e-9 round-off
// allowance), at least 1, and the largest std::int64_t when the ratio does
// not fit (never an overflowing conversion).
std::int64_t StepsPerInterval(double dt, double max_step);

// The fastest linear mode of the dynamics between sampling instants, for the
// divergence hint: the largest |λ| over the leader's S (v, v̂_i, v̄_i move with
// Ŝ_i → S), each plant's A (x_i under a held input), A_i + B_i K_i (x̂_i when
// driven by ω_i) and the regulator-solution estimator of eq:5, whose modes are
// −κ σ²(Ξ_i) with Ξ_i = Sᵀ ⊗ J − I ⊗ [A_i B_i; C_i D_i].
struct FastestMode {
  double rate = 0;     // |λ| in 1/s
  std::string source;  // e.g. "A of follower 2"
};
FastestMode FindFastestMode(const Problem& problem);

// RK4's stability region contains the half-disc |hλ| <= 2.6 of the left
// half-plane (its boundary is nearest there at about 120°): a step
// h <= 2.5 / |λ| is stable for every stable mode, and a divergence with
// h |λ|max above 2.6 may be the step's.
inline constexpr double kRK4StableRadius = 2.6;
inline constexpr double kRK4SafeRadius = 2.5;

// What `simulate` would say only after diverging, said before any run (for
// `check`): when the largest RK4 step the run takes (max_step, or a
// sampling period when that is shorter) is too large for the fastest mode
// (h |λ| > kRK4StableRadius), "the RK4 step … s is too large for the fastest
// mode (…): set max_step <= … s (--set max_step=…)"; empty when it is not.
std::string StepSizeWarning(const Problem& problem);

// Per-run state and buffers of one Simulator (opaque). Create it with
// Simulator::CreateContext(); one context per thread.
class SimulationContext {
 public:
  struct Buffers;
  explicit SimulationContext(std::unique_ptr<Buffers> buffers);
  ~SimulationContext();
  SimulationContext(SimulationContext&&) noexcept;
  SimulationContext& operator=(SimulationContext&&) noexcept;
  Buffers& buffers() { return *buffers_; }

 private:
  std::unique_ptr<Buffers> buffers_;
};

// The arithmetic the simulator integrates the followers with. All paths
// compute the same model; they differ in round-off only (the tests compare
// them: identical trigger instants, metrics to 1e-10).
enum class KernelPath {
  // Lane kernels for every 4 followers of equal dimensions (in index order),
  // in AVX-512VL or AVX2 code when the CPU has it; fixed-size kernels for the
  // others; Eigen::Dynamic ones for sizes without a fixed-size kernel.
  kFastest,
  // The same with the lane kernels' generic code, or their AVX2 code (generic
  // on CPUs without AVX2). Every instruction set computes the same numbers,
  // bit for bit.
  kGenericLanes,
  kAvx2Lanes,
  // kFastest's lane kernels without their specialisations for the structure
  // of a group's constants (exact zeros and ±1 skipped): the same numbers
  // (up to the sign of a zero).
  kDenseLanes,
  // No lane groups: a fixed-size (or Dynamic) kernel per follower.
  kPerFollower,
  // The Eigen::Dynamic kernel for every follower.
  kDynamic,
};

// How a Simulator integrates its followers (KernelPath).
struct KernelInfo {
  int lane_groups = 0;               // groups of four followers in SIMD lanes
  int own_kernels = 0;               // followers with a kernel of their own
  std::string lane_instruction_set;  // "avx512", "avx2" or "generic"; "" without groups
  int structured_groups = 0;         // lane groups whose kernel knows their constants' structure
};

class Simulator {
 public:
  // Validates the problem (throws InputError naming the first issue),
  // checks its work and memory limits (CheckWorkLimit, CheckMemoryLimit of
  // a run that records nothing; WorkLimitError) and precomputes everything
  // that does not change during a run.
  explicit Simulator(Problem problem) : Simulator(std::move(problem), KernelPath::kFastest) {}
  // Testing and benchmarking hook: the arithmetic to use (KernelPath).
  Simulator(Problem problem, KernelPath kernels);
  ~Simulator();
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;

  const Problem& problem() const;
  KernelInfo kernel_info() const;

  // A context sized for this simulator; reuse it for many runs.
  std::unique_ptr<SimulationContext> CreateContext() const;

  // Runs one simulation from the problem's initial state. `context` must
  // come from this simulator's CreateContext (std::invalid_argument if not:
  // it holds pointers into the simulator that made it). Throws
  // WorkLimitError before it starts when what `options` records would not
  // fit in simulation.memory_limit (CheckMemoryLimit).
  SimulationResult Simulate(SimulationContext& context, const RunOptions& options = {}) const;
  SimulationResult Simulate(const RunOptions& options = {}) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// Convenience: build, run once.
SimulationResult Simulate(const Problem& problem, const RunOptions& options = {});

}  // namespace petune
