// Work limits and step diagnostics of a simulation: the RK4 steps a problem
// needs (checked against simulation.step_limit before a run), the memory it
// needs (checked against simulation.memory_limit), the fastest mode of the
// closed loop and the divergence hint built from it.
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iterator>
#include <limits>
#include <sstream>

#include "petune/core/errors.hpp"
#include "petune/core/internal/eigen_solvers.hpp"
#include "simulator/simulator_impl.hpp"

namespace petune {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

static_assert(sizeof(Index) == sizeof(std::int64_t));  // StepsPerInterval counts steps

// x rounded down to two significant digits (a suggested setting that is on
// the safe side of the bound it comes from).
double FloorTwoDigits(double x) {
  const double scale = std::pow(10.0, std::floor(std::log10(x)) - 1.0);
  const double floored = std::floor(x / scale) * scale;
  return floored > 0 ? floored : x;
}

// A size in bytes for a message, 3 digits in decimal units ("17.2 GB").
std::string FormatBytes(double bytes) {
  if (!std::isfinite(bytes)) return "more than " + FormatWorkCount(bytes) + " bytes";
  static const char* const kUnits[] = {"bytes", "kB", "MB", "GB", "TB", "PB", "EB"};
  int unit = 0;
  while (bytes >= 1000.0 && unit + 1 < static_cast<int>(std::size(kUnits))) {
    bytes /= 1000.0;
    ++unit;
  }
  std::ostringstream os;
  os << std::setprecision(3) << bytes << ' ' << kUnits[unit];
  return os.str();
}

// What the heap takes for an allocation of `bytes` (Eigen's aligned
// allocation and malloc's header and rounding: at most 64 bytes more);
// nothing for an empty Eigen vector.
double Heap(double bytes) { return bytes > 0 ? bytes + 64.0 : 0.0; }

// sizeof(Eigen::VectorXd) (pointer and size), and a slot's flag and times.
constexpr double kVectorBytes = 16.0;
constexpr double kSlotBookkeeping = 1.0 + 8.0 + 8.0;

// Instants of a grid of `period` in (0, horizon] (SamplingGrid's merge
// tolerance is at most 1e-9 periods).
double InstantsOf(double horizon, double period) { return std::floor(horizon / period + 1e-9); }

}  // namespace

namespace internal {

double InFlightSlots(double bound, double period, double horizon) {
  if (!(bound > 0.0)) return 0.0;
  return std::min(std::ceil(bound / period), InstantsOf(horizon, period) + 1.0) + 1.0;
}

}  // namespace internal

// A count for a message: exact below a million, else 3 digits ("1.5e+301");
// an overflowed ratio is "more than 1.8e+308".
std::string FormatWorkCount(double count) {
  std::ostringstream os;
  os << std::setprecision(3);
  if (count < 1e6) {
    os << static_cast<long long>(count);
  } else if (std::isfinite(count)) {
    os << count;
  } else {
    os << "more than " << std::numeric_limits<double>::max();
  }
  return os.str();
}

namespace internal {

// The divergence hint: "" unless the step h is outside RK4's stability
// region for the fastest mode (then, likely, the step and not the design
// diverged).
std::string StepHint(const Problem& problem, double h) {
  const FastestMode mode = FindFastestMode(problem);
  if (!std::isfinite(mode.rate) || !(h * mode.rate > kRK4StableRadius)) return "";
  const double suggestion = FloorTwoDigits(kRK4SafeRadius / mode.rate);
  std::ostringstream os;
  os << std::setprecision(3) << "; the RK4 step " << h
     << " s is too large for the fastest mode (|lambda| = " << mode.rate << " 1/s, " << mode.source
     << "; RK4 needs h |lambda| < " << kRK4StableRadius << ", here " << h * mode.rate
     << "): set max_step <= " << std::setprecision(2) << suggestion
     << " s (--set max_step=" << suggestion << ")";
  return os.str();
}

}  // namespace internal

std::string StepSizeWarning(const Problem& problem) {
  double h = std::min(problem.simulation.max_step, problem.design.T);
  for (const FollowerDesign& follower : problem.design.followers) h = std::min(h, follower.Ts);
  const std::string hint = internal::StepHint(problem, h);
  return hint.rfind("; ", 0) == 0 ? hint.substr(2) : hint;
}

std::int64_t StepsPerInterval(double dt, double max_step) {
  const double q = dt / max_step - 1e-9;
  // The common case without std::ceil (a libm call on x86-64's baseline):
  // one step when the interval is at most max_step.
  if (q <= 1.0) return 1;
  const double steps = std::ceil(q);
  if (!(steps >= 1.0)) return 1;
  // 2^63, the first double that does not convert (a NaN does not either).
  constexpr double kTooMany = 9223372036854775808.0;
  if (!(steps < kTooMany)) return std::numeric_limits<std::int64_t>::max();
  return static_cast<std::int64_t>(steps);
}

SimulationWork EstimateWork(const Problem& problem) {
  double finest = problem.design.T;
  for (const FollowerDesign& follower : problem.design.followers) {
    finest = std::min(finest, follower.Ts);
  }
  const double horizon = problem.simulation.horizon;
  SimulationWork work;
  work.sampling_instants = std::floor(horizon / finest + 1e-9);
  // As a double (StepsPerInterval would saturate at 2^63): the message
  // reports the true count.
  work.rk4_steps =
      std::max(work.sampling_instants, std::ceil(horizon / problem.simulation.max_step - 1e-9));
  return work;
}

void CheckWorkLimit(const Problem& problem) {
  const SimulationWork work = EstimateWork(problem);
  const double limit = problem.simulation.step_limit;
  if (!(work.rk4_steps > limit)) return;
  // The settings that fix the step count: the periods and max_step.
  struct Setting {
    double value;
    std::string path, name;
  };
  std::vector<Setting> settings{{problem.design.T, "design.T", "T"}};
  for (std::size_t i = 0; i < problem.design.followers.size(); ++i) {
    settings.push_back({problem.design.followers[i].Ts,
                        "design.followers[" + std::to_string(i) + "].Ts",
                        "Ts." + std::to_string(i + 1)});
  }
  settings.push_back({problem.simulation.max_step, "simulation.max_step", "max_step"});
  const auto by_value = [](const Setting& a, const Setting& b) { return a.value < b.value; };
  const Setting& finest = *std::min_element(settings.begin(), settings.end(), by_value);
  const Setting& coarsest = *std::max_element(settings.begin(), settings.end(), by_value);
  const double horizon = problem.simulation.horizon;
  const bool steps_only = finest.name == "max_step";
  std::ostringstream os;
  os << std::setprecision(3) << "the run needs " << FormatWorkCount(work.rk4_steps)
     << (steps_only ? " RK4 steps" : " sampling instants and as many RK4 steps") << " (horizon "
     << horizon << " s / " << finest.name << " " << finest.value
     << " s), more than simulation.step_limit = " << FormatWorkCount(limit) << "; ";
  std::string path;
  // Too many steps even on the coarsest grid: the horizon is what is too long.
  if (horizon / coarsest.value > limit) {
    path = "simulation.horizon";
    os << "shorten the horizon";
  } else {
    path = finest.path;
    os << "use a larger " << finest.name << " or a shorter horizon";
  }
  os << ", or raise the limit (--set step_limit=N)";
  throw WorkLimitError(path, os.str());
}

double SimulationMemory::total() const {
  double sum = model + trajectories + event_times;
  for (const double bytes : in_flight) sum += bytes;
  return sum;
}

SimulationMemory EstimateMemory(const Problem& problem, const RunOptions& options) {
  const System& system = problem.system;
  const SimulationOptions& so = problem.simulation;
  const double horizon = so.horizon;
  const double nv = static_cast<double>(system.nv());
  const int N = system.N();
  // The four buffers of the stacked state (y, acc, two stage points).
  constexpr double kStateBuffers = 4.0 * 8.0;
  SimulationMemory memory;
  // The model: every follower's states (LaneStateLayout), held values and
  // kernel constants (generously: 16 matrices of its largest dimension
  // squared), and a few kB of bookkeeping; the leader; the PETM-A links'
  // copies; the three pools' own members.
  memory.model = 65536.0 + kStateBuffers * (nv + 1.0);
  for (int i = 0; i < N && i < static_cast<int>(problem.design.followers.size()); ++i) {
    const FollowerModel& f = system.followers[static_cast<std::size_t>(i)];
    const double n = static_cast<double>(f.n()), m = static_cast<double>(f.m());
    const double ny = static_cast<double>(f.ny()), ne = static_cast<double>(f.ne());
    const double states = 2.0 * n + 2.0 * nv + (n + m) * nv + nv * nv;
    const double largest = std::max({n + m, ny + ne, nv * nv, (n + m) * nv});
    memory.model += kStateBuffers * states + 8.0 * 16.0 * largest * largest + 4096.0;
  }
  const double links = static_cast<double>(system.graph.edges.size());
  memory.model += links * (kStateBuffers * nv + Heap(8.0 * nv * nv) + 512.0);
  // The messages in flight: per slot its flag, times, two vectors (PETM-A:
  // Ŝ_j(t̄_j), and v̄_j as nv states of the four buffers; PETM-B: ψ_i and
  // y_mi; PETM-C: ω_i).
  const bool links_a = so.loss_a > 0.0 || so.delay_a > 0.0;
  if (links_a) {
    const double slots =
        std::max(internal::InFlightSlots(so.delay_a, problem.design.T, horizon), 1.0);
    memory.slots[0] = so.delay_a > 0.0 ? slots : 0.0;
    memory.in_flight[0] =
        links * slots *
        (kSlotBookkeeping + 2.0 * kVectorBytes + Heap(8.0 * nv * nv) + kStateBuffers * nv);
  }
  for (int i = 0; i < N && i < static_cast<int>(problem.design.followers.size()); ++i) {
    const FollowerModel& f = system.followers[static_cast<std::size_t>(i)];
    const double Ts = problem.design.followers[static_cast<std::size_t>(i)].Ts;
    const double slots_b = internal::InFlightSlots(so.delay_b, Ts, horizon);
    const double slots_c = internal::InFlightSlots(so.delay_c, Ts, horizon);
    memory.slots[1] = std::max(memory.slots[1], slots_b);
    memory.slots[2] = std::max(memory.slots[2], slots_c);
    memory.in_flight[1] +=
        slots_b * (kSlotBookkeeping + 2.0 * kVectorBytes + 2.0 * Heap(8.0 * f.ny()));
    memory.in_flight[2] += slots_c * (kSlotBookkeeping + 2.0 * kVectorBytes + Heap(8.0 * f.m()));
  }
  // Trajectories: one sample at t = 0 and one per RK4 step. The merged grid
  // has at most the sum of its distinct periods' instants; with the finest
  // period no longer than max_step every interval is one step, else an
  // interval dt takes at most dt / max_step + 1.
  if (options.record_trajectories) {
    std::vector<double> periods{problem.design.T};
    for (const FollowerDesign& fd : problem.design.followers)
      if (std::find(periods.begin(), periods.end(), fd.Ts) == periods.end())
        periods.push_back(fd.Ts);
    double instants = 0.0;
    for (const double period : periods) instants += InstantsOf(horizon, period);
    const double finest = *std::min_element(periods.begin(), periods.end());
    const double steps =
        finest <= so.max_step * (1.0 + 1e-9) ? instants : instants + horizon / so.max_step;
    double per_sample = 8.0 * (1.0 + nv);  // t and v
    for (const FollowerModel& f : system.followers)
      per_sample += 8.0 * (2.0 * f.ne() + f.ny() + f.m() + 1.0);  // r, e, y, u, ‖e‖
    memory.trajectories = (steps + 1.0) * per_sample;
  }
  // Event records: room for an event at every instant of every channel
  // (and a lost message per delivery on a lossy channel), as reserved.
  if (options.record_event_times) {
    std::vector<double> out_degree(static_cast<std::size_t>(N), 0.0);
    for (const auto& edge : system.graph.edges)
      if (edge[0] >= 1 && edge[0] <= N) ++out_degree[static_cast<std::size_t>(edge[0] - 1)];
    for (const ChannelInfo& info : Channels()) {
      const double lossy = LossProbability(info.channel, so) > 0.0 ? 1.0 : 0.0;
      for (int i = 0; i < N && i < static_cast<int>(problem.design.followers.size()); ++i) {
        const double period = ChannelPeriod(info.channel, problem.design, i);
        const double receivers = info.channel == Channel::kA
                                     ? std::max(out_degree[static_cast<std::size_t>(i)], 1.0)
                                     : 1.0;
        memory.event_times +=
            8.0 * (std::floor(horizon / period) + 2.0) * (1.0 + lossy * receivers);
      }
    }
  }
  return memory;
}

void CheckMemoryLimit(const Problem& problem, const RunOptions& options) {
  const SimulationMemory memory = EstimateMemory(problem, options);
  const double limit = problem.simulation.memory_limit;
  // A pool's slots are counted by an int.
  constexpr double kMostSlots = 2147483646.0;
  const bool too_many_slots =
      *std::max_element(memory.slots.begin(), memory.slots.end()) > kMostSlots;
  const double total = memory.total();
  if (!(total > limit) && !too_many_slots) return;
  const SimulationOptions& so = problem.simulation;
  const double horizon = so.horizon;
  // The largest part is to blame (the pool with the most slots when one
  // has more than an int counts).
  enum class Part { kModel, kInFlight, kTrajectories, kEventTimes } part = Part::kModel;
  double largest = memory.model;
  int channel = 0;
  if (too_many_slots) {
    part = Part::kInFlight;
    channel = static_cast<int>(std::max_element(memory.slots.begin(), memory.slots.end()) -
                               memory.slots.begin());
    largest = memory.in_flight[channel];
  } else {
    for (int k = 0; k < kChannelCount; ++k) {
      if (memory.in_flight[k] > largest) {
        largest = memory.in_flight[k];
        part = Part::kInFlight;
        channel = k;
      }
    }
    if (memory.trajectories > largest) {
      largest = memory.trajectories;
      part = Part::kTrajectories;
    }
    if (memory.event_times > largest) {
      largest = memory.event_times;
      part = Part::kEventTimes;
    }
  }
  std::ostringstream os;
  os << std::setprecision(3) << "the run needs about " << FormatBytes(total)
     << " of memory, more than simulation.memory_limit = ";
  // The limit as written when it is a whole number of bytes (4294967296).
  if (limit == std::floor(limit) && limit < 1e15) {
    os << static_cast<long long>(limit);
  } else {
    os << limit;
  }
  os << " bytes (" << FormatBytes(limit) << "): ";
  std::string path;
  switch (part) {
    case Part::kInFlight: {
      const ChannelInfo& info = Channels()[static_cast<std::size_t>(channel)];
      const double bound = DelayBound(info.channel, so);
      const std::string delay = "delay_" + std::string(info.key);
      const std::string period = info.sampled_at_T ? "T" : "Ts";
      const double value = info.sampled_at_T ? problem.design.T : [&] {
        double smallest = std::numeric_limits<double>::infinity();
        for (const FollowerDesign& fd : problem.design.followers)
          smallest = std::min(smallest, fd.Ts);
        return smallest;
      }();
      const bool delay_limits = bound < horizon;
      os << "the " << info.name << " messages in flight take " << FormatBytes(largest) << " ("
         << FormatWorkCount(memory.slots[channel]) << " slots per "
         << (info.channel == Channel::kA ? "link" : "follower") << ", ";
      if (delay_limits) {
        os << delay << " " << bound << " s / " << period << " " << value << " s";
      } else {
        os << "horizon " << horizon << " s / " << period << " " << value << " s: " << delay << " "
           << bound << " s is longer than the horizon, so every message stays in flight";
      }
      os << (too_many_slots ? ", more than a pool holds" : "") << "); ";
      if (delay_limits) {
        path = "simulation." + delay;
        os << "use a smaller " << delay << ", a larger " << period << " or a shorter horizon";
      } else {
        path = "simulation.horizon";
        os << "shorten the horizon or use a larger " << period;
      }
      break;
    }
    case Part::kTrajectories:
      path = "simulation.horizon";
      os << "the trajectories take " << FormatBytes(largest)
         << " (a sample per RK4 step); shorten the horizon, use a larger max_step, T or Ts, or "
            "record no trajectories";
      break;
    case Part::kEventTimes:
      path = "simulation.horizon";
      os << "the event records take " << FormatBytes(largest)
         << " (room for an event at every instant of every channel); shorten the horizon, use "
            "larger periods, or record no event times";
      break;
    case Part::kModel:
      path = "system.followers";
      os << "the model's states and buffers take " << FormatBytes(largest) << " ("
         << problem.system.N() << " followers); use a smaller network";
      break;
  }
  os << ", or raise the limit (--set memory_limit=N, in bytes)";
  throw WorkLimitError(path, os.str());
}

FastestMode FindFastestMode(const Problem& problem) {
  FastestMode fastest;
  const auto consider = [&](const MatrixXd& matrix, std::string source) {
    if (matrix.size() == 0 || !matrix.allFinite()) return;
    const double rate =
        Eigen::EigenSolver<MatrixXd>(matrix, false).eigenvalues().cwiseAbs().maxCoeff();
    if (rate > fastest.rate) fastest = {rate, std::move(source)};
  };
  const System& system = problem.system;
  const MatrixXd& S = system.leader.S;
  consider(S, "the leader's S");
  const Index nv = S.rows();
  const bool x_hat_sees_omega =
      !problem.design.petm_c || problem.simulation.observer_input == ObserverInput::kOmega;
  for (std::size_t i = 0; i < system.followers.size() && i < problem.design.followers.size(); ++i) {
    const FollowerModel& f = system.followers[i];
    const std::string follower = " of follower " + std::to_string(i + 1);
    consider(f.A, "A" + follower);
    if (x_hat_sees_omega) consider(f.A + f.B * problem.design.followers[i].K, "A + B K" + follower);
    // Ξ = Sᵀ ⊗ J − I ⊗ M (eq:5 as χ̂' = −κ Ξᵀ (Ξ χ̂ − vec W)), M = [A B; C D].
    const Index rows = f.n() + f.ne(), cols = f.n() + f.m();
    MatrixXd M(rows, cols);
    M << f.A, f.B, f.C, f.D;
    MatrixXd J = MatrixXd::Zero(rows, cols);
    J.topLeftCorner(f.n(), f.n()).setIdentity();
    MatrixXd Xi = MatrixXd::Zero(rows * nv, cols * nv);
    for (Index a = 0; a < nv; ++a) {
      for (Index b = 0; b < nv; ++b) Xi.block(a * rows, b * cols, rows, cols) = S(b, a) * J;
      Xi.block(a * rows, a * cols, rows, cols) -= M;
    }
    if (!Xi.allFinite()) continue;
    const double sigma = Eigen::JacobiSVD<MatrixXd>(Xi).singularValues()(0);
    const double rate = problem.design.kappa * sigma * sigma;
    if (rate > fastest.rate) {
      fastest = {rate, "the regulator-solution estimator (kappa sigma_max(Xi)^2)" + follower};
    }
  }
  return fastest;
}

}  // namespace petune
