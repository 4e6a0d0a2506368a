// The PET multi-agent simulator: classical RK4 on the stacked state between
// the instants of the merged sampling grid; the event logic of PETM-A/B/C at
// those instants (docs/design.md §1; semantics documented in simulator.hpp).
// Above 500 lines because the constructor (the precomputed model) and
// Simulate() (the loop over instants, which reads top to bottom as the
// algorithm) belong together; each channel's decision is in
// channel_checks.cpp, the work limits and step hints in work_limits.cpp.
#include "petune/core/simulator.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "trigger/channel_checks.hpp"
#include "kernels/follower_kernel.hpp"
#include "petune/core/errors.hpp"
#include "simulator/simulator_impl.hpp"

namespace petune {

using internal::FollowerData;
using internal::FollowerHeld;
using internal::kNaN;
using internal::StageKind;
using internal::StageStep;
using Eigen::Index;
using Eigen::Map;
using Eigen::MatrixXd;
using Eigen::VectorXd;

SimulationContext::SimulationContext(std::unique_ptr<Buffers> buffers)
    : buffers_(std::move(buffers)) {}
SimulationContext::~SimulationContext() = default;
SimulationContext::SimulationContext(SimulationContext&&) noexcept = default;
SimulationContext& SimulationContext::operator=(SimulationContext&&) noexcept = default;

namespace {

int DecayIndex(std::vector<double>& rates, double gamma) {
  const auto it = std::find(rates.begin(), rates.end(), gamma);
  if (it != rates.end()) return static_cast<int>(it - rates.begin());
  rates.push_back(gamma);
  return static_cast<int>(rates.size()) - 1;
}

// The merged grid of all sampling instants: PETM-A at kT, follower i's sensor
// (PETM-B/C) at p·𝒯^i. Instants are computed as k·period (no accumulation).
// Followers of equal periods share one counter: an instant costs the number
// of distinct periods, not of followers.
class SamplingGrid {
 public:
  SamplingGrid(const Problem& p) : T_(p.design.T), horizon_(p.simulation.horizon) {
    double smallest = T_;
    for (const auto& fd : p.design.followers) {
      const auto it = std::find(Ts_.begin(), Ts_.end(), fd.Ts);
      period_of_.push_back(static_cast<int>(it - Ts_.begin()));
      if (it == Ts_.end()) Ts_.push_back(fd.Ts);
      smallest = std::min(smallest, fd.Ts);
    }
    p_.assign(Ts_.size(), 0);
    on_.assign(Ts_.size(), 0);
    merge_tol_ = 1e-9 * smallest;
  }
  // Advances to the next instant after the current one; false past the horizon.
  bool Next() {
    double next = static_cast<double>(k_ + 1) * T_;
    for (size_t i = 0; i < Ts_.size(); ++i) next = std::min(next, (p_[i] + 1) * Ts_[i]);
    if (next > horizon_ + merge_tol_) return false;
    on_a_ = std::abs((k_ + 1) * T_ - next) <= merge_tol_;
    if (on_a_) ++k_;
    for (size_t i = 0; i < Ts_.size(); ++i) {
      if (std::abs((p_[i] + 1) * Ts_[i] - next) <= merge_tol_) ++p_[i];
      on_[i] = std::abs(p_[i] * Ts_[i] - next) <= merge_tol_;
    }
    now_ = next;
    return true;
  }
  double now() const { return now_; }
  bool on_a() const { return on_a_; }
  // True when the current instant is on follower i's sensor grid.
  bool on_sensor(size_t i) const { return on_[period_of_[i]]; }

 private:
  double T_, horizon_, merge_tol_ = 0;
  std::vector<double> Ts_;      // the distinct sensor periods
  std::vector<int> period_of_;  // per follower: its index in Ts_
  long k_ = 0;
  std::vector<long> p_;
  std::vector<char> on_;
  double now_ = 0;
  bool on_a_ = false;
};

// The leader's part of an RK4 stage: eq:1, v' = S v, and the stage update
// written out as in FollowerKernel::Stage. Plain loops, with a compile-time
// trip count for kNV > 0: nv is tiny and Eigen's dynamic-size product
// dispatch would cost more than the arithmetic.
template <StageKind kKind, int kNV>
void LinearStage(const double* s, Index nv_dynamic, const double* in, double* out, double* y,
                 double* acc, const StageStep& step) {
  const Index nv = kNV > 0 ? kNV : nv_dynamic;  // s: nv x nv, column-major
  for (Index r = 0; r < nv; ++r) {
    double k = 0.0;
    for (Index j = 0; j < nv; ++j) k += s[j * nv + r] * in[j];
    if constexpr (kKind == StageKind::kFirst) {
      acc[r] = k;
      out[r] = y[r] + step.a * k;
    } else if constexpr (kKind == StageKind::kMiddle) {
      acc[r] = acc[r] + 2.0 * k;
      out[r] = y[r] + step.a * k;
    } else {
      y[r] = y[r] + step.h6 * (acc[r] + k);
    }
  }
}

// x' = M x for the nv states at `off` of the stacked vectors: the leader
// (M = S, off = 0) and, with PETM-A links, each link's predicted v̄_j
// (M = Ŝ_j(t̄_j) of the message, eq:7-2-1).
template <StageKind kKind>
void LinearStageAt(const double* M, Index nv, Index off, const double* in, double* out, double* y,
                   double* acc, const StageStep& step) {
  in += off, y += off, acc += off;
  if (out != nullptr) out += off;
  switch (nv) {
    case 1:
      LinearStage<kKind, 1>(M, nv, in, out, y, acc, step);
      break;
    case 2:
      LinearStage<kKind, 2>(M, nv, in, out, y, acc, step);
      break;
    case 3:
      LinearStage<kKind, 3>(M, nv, in, out, y, acc, step);
      break;
    default:
      LinearStage<kKind, 0>(M, nv, in, out, y, acc, step);
      break;
  }
}

// Whether every entry of y is finite and at most `limit` in size, in one
// pass (a NaN fails the comparison).
bool WithinLimit(const VectorXd& y, double limit) {
  // Two entries at a time (GCC's vector extension: the compiler leaves the
  // scalar loop a compare and a branch per entry): |x| as x without its sign
  // bit, and a comparison's lanes are −1 when true.
  typedef double Pair __attribute__((vector_size(16)));
  typedef long long Mask __attribute__((vector_size(16)));
  constexpr long long kNoSign = 0x7fffffffffffffffLL;
  const double* p = y.data();
  const Index n = y.size();
  const Pair bound = {limit, limit};
  const auto within = [&](Index at) -> Mask {
    Pair x;
    std::memcpy(&x, p + at, sizeof x);
    return reinterpret_cast<Mask>(
        reinterpret_cast<Pair>(reinterpret_cast<Mask>(x) & Mask{kNoSign, kNoSign}) <= bound);
  };
  // Four chains of & (one would wait for the last entry's at every entry).
  Mask w0 = {-1, -1}, w1 = w0, w2 = w0, w3 = w0;
  Index i = 0;
  for (; i + 8 <= n; i += 8) {
    w0 &= within(i);
    w1 &= within(i + 2);
    w2 &= within(i + 4);
    w3 &= within(i + 6);
  }
  for (; i + 2 <= n; i += 2) w0 &= within(i);
  const Mask w = w0 & w1 & w2 & w3;
  bool all = w[0] != 0 && w[1] != 0;
  for (; i < n; ++i) all = all && std::abs(p[i]) <= limit;
  return all;
}

}  // namespace

template <StageKind kKind>
void Simulator::Impl::Stage(SimulationContext::Buffers& c, const double* in, double* out,
                            const StageStep& step) const {
  double* y = c.y.data();
  double* acc = c.acc.data();
  LinearStageAt<kKind>(problem.system.leader.S.data(), nv, 0, in, out, y, acc, step);
  for (size_t k = 0; k < groups.size(); ++k) {
    groups[k].kernel->stage[static_cast<int>(kKind)](c.lane_args[k], in, out, y, acc, step,
                                                     &c.lane_followers[k]);
  }
  for (int i : solo) followers[i].kernel->Stage(in, out, y, acc, step, c.held[i]);
  if (!links_a) return;
  // The receivers' copies and the messages in flight (their slots are
  // active for the whole interval or not at all).
  for (size_t e = 0; e < links.size(); ++e) {
    const internal::InFlight& q = c.flight_a[e];
    LinearStageAt<kKind>(q.held.data(), nv, links[e].off_copy, in, out, y, acc, step);
    for (int k = 0; k < q.capacity; ++k) {
      if (!q.active[k]) continue;
      LinearStageAt<kKind>(q.value[k].data(), nv, links[e].off_slots + k * nv, in, out, y, acc,
                           step);
    }
  }
}

const char* SimulationStatusName(SimulationStatus status) {
  switch (status) {
    case SimulationStatus::kNotRun: return "not run";
    case SimulationStatus::kCompleted: return "completed";
    case SimulationStatus::kDiverged: return "diverged";
    case SimulationStatus::kStopped: return "stopped (out of scope)";
    case SimulationStatus::kCancelled:
      return "cancelled";
    case SimulationStatus::kTimeLimit:
      return "time limit";
  }
  return "?";
}

std::string RoundOffWarning::Message() const {
  std::ostringstream os;
  os << ChannelName(channel) << " follower " << follower << ": from t = " << time
     << " s the threshold (" << threshold << ") is below the round-off level (" << noise
     << "); its triggers from then on are numerical noise (add a floor, e.g. "
     << Info(channel).floor_hint
     << ")";
  return os.str();
}

int ChannelEvents::total() const {
  int sum = 0;
  for (int c : counts) sum += c;
  return sum;
}

std::string SimulationResult::BriefReport() const {
  std::ostringstream os;
  os << "status " << SimulationStatusName(status) << ", events";
  for (const ChannelInfo& info : Channels())
    os << (info.channel == Channel::kA ? " " : "/") << info.name.substr(info.name.size() - 1);
  for (const ChannelInfo& info : Channels())
    os << (info.channel == Channel::kA ? " " : "/") << channel(info.channel).total();
  os << ", messages " << messages << ", convergence ";
  if (converged()) {
    os << convergence_time << " s";
  } else {
    os << "none";
  }
  os << ", final error " << final_error;
  return os.str();
}

namespace {

// The dimensions of follower f (and v).
internal::LaneDims DimsOf(const FollowerData& f, Index nv) {
  return {static_cast<int>(f.n), static_cast<int>(f.m), static_cast<int>(f.ne),
          static_cast<int>(f.ny), static_cast<int>(nv)};
}

// Lane groups of four followers of equal dimensions, in index order (the
// rest keep their own kernel), or none for the per-follower paths.
void FormLaneGroups(Simulator::Impl& s, KernelPath kernels) {
  const int N = static_cast<int>(s.followers.size());
  std::vector<std::vector<int>> pending;  // followers waiting for a group, by dimensions
  std::vector<internal::LaneDims> pending_dims;
  std::vector<char> grouped(static_cast<std::size_t>(N), 0);
  const bool lanes = kernels == KernelPath::kFastest || kernels == KernelPath::kGenericLanes ||
                     kernels == KernelPath::kAvx2Lanes;
  for (int i = 0; i < N && lanes; ++i) {
    const FollowerData& f = s.followers[i];
    const internal::LaneDims d = DimsOf(f, s.nv);
    const internal::LaneKernel* kernel =
        kernels == KernelPath::kGenericLanes ? internal::FindLaneKernelGeneric(d)
        : kernels == KernelPath::kAvx2Lanes  ? internal::FindLaneKernelAvx2(d)
                                             : internal::FindLaneKernel(d);
    if (kernel == nullptr) continue;
    std::size_t k = 0;
    while (k < pending.size() && !(pending_dims[k].n == d.n && pending_dims[k].m == d.m &&
                                   pending_dims[k].ne == d.ne && pending_dims[k].ny == d.ny)) {
      ++k;
    }
    if (k == pending.size()) {
      pending.emplace_back();
      pending_dims.push_back(d);
    }
    pending[k].push_back(i);
    if (static_cast<int>(pending[k].size()) < internal::kLanes) continue;
    internal::LaneGroup g;
    g.dims = d;
    g.kernel = kernel;
    for (int l = 0; l < internal::kLanes; ++l) {
      g.members[l] = pending[k][l];
      grouped[pending[k][l]] = 1;
      s.followers[pending[k][l]].group = static_cast<int>(s.groups.size());
    }
    pending[k].clear();
    s.groups.push_back(std::move(g));
  }
  for (int i = 0; i < N; ++i) {
    if (!grouped[i]) s.solo.push_back(i);
  }
}

// Follower f's layout from `offset` on, in the order of its segment
// (internal::StateLayoutOf, which the lane kernels read too): a segment of its
// own (stride 1), or lane l of a group's interleaved block (stride kLanes).
void AssignLayout(FollowerData& f, Index nv, Index offset, Index stride) {
  const internal::LaneStateLayout o = internal::StateLayoutOf(DimsOf(f, nv));
  internal::FollowerLayout& lay = f.layout;
  lay.stride = stride;
  lay.off_x = offset + o.x * stride;
  lay.off_xh = offset + o.xh * stride;
  lay.off_vh = offset + o.vh * stride;
  lay.off_vb = offset + o.vb * stride;
  lay.off_Z = offset + o.Z * stride;
  lay.off_Sh = offset + o.Sh * stride;
  lay.end = offset + o.size * stride;
}

// A lane group's constants (LaneConstLayout) and the arguments of its
// kernel, once the layout and the followers' kernel inputs are known.
void PrepareLaneGroup(const Simulator::Impl& s, internal::LaneGroup& g,
                      const std::vector<internal::KernelInputs>& inputs) {
  using internal::kLanes;
  const internal::LaneConstLayout o = internal::ConstLayoutOf(g.dims);
  g.consts.assign(static_cast<std::size_t>(kLanes * o.size), 0.0);
  // Entries from `at` on: matrix M of lane l, column-major.
  const auto put = [&g](int at, int l, const MatrixXd& M) {
    for (Index c = 0; c < M.cols(); ++c)
      for (Index r = 0; r < M.rows(); ++r) g.consts[kLanes * (at + c * M.rows() + r) + l] = M(r, c);
  };
  internal::LaneTerms terms{false, false, false, false, false};
  int slots = 0;
  for (int l = 0; l < kLanes; ++l)
    slots = std::max(slots, static_cast<int>(inputs[g.members[l]].neighbour_vb_offsets.size()));
  g.neighbour_index.assign(static_cast<std::size_t>(kLanes * s.nv * slots), s.zero_entry);
  for (int l = 0; l < kLanes; ++l) {
    const internal::KernelInputs& in = inputs[g.members[l]];
    const FollowerModel& f = *in.model;
    const MatrixXd& A_plant = f.A_plant.size() > 0 ? f.A_plant : f.A;
    const MatrixXd& B_plant = f.B_plant.size() > 0 ? f.B_plant : f.B;
    put(o.A, l, f.A);
    put(o.B, l, f.B);
    put(o.A_plant, l, A_plant);
    put(o.B_plant, l, B_plant);
    put(o.C, l, f.C);
    put(o.D, l, f.D);
    put(o.E, l, f.E);
    put(o.F, l, f.F);
    put(o.Cm, l, f.Cm);
    put(o.Dm, l, f.Dm);
    put(o.Fm, l, f.Fm);
    put(o.K, l, in.design->K);
    put(o.L, l, in.design->L);
    g.consts[kLanes * o.sigma + l] = in.design->sigma;
    g.consts[kLanes * o.rho + l] = in.design->rho;
    g.consts[kLanes * o.neg_degree + l] = -in.degree;
    g.consts[kLanes * o.a_i0 + l] = in.a_i0;
    terms.E = terms.E || !f.E.isZero(0.0);
    terms.D = terms.D || !f.D.isZero(0.0);
    terms.F = terms.F || !f.F.isZero(0.0);
    terms.Dm = terms.Dm || !f.Dm.isZero(0.0);
    terms.Fm = terms.Fm || !f.Fm.isZero(0.0);
    for (std::size_t k = 0; k < in.neighbour_vb_offsets.size(); ++k) {
      for (Index r = 0; r < s.nv; ++r) {
        g.neighbour_index[kLanes * (s.nv * k + r) + l] =
            in.neighbour_vb_offsets[k] + r * in.neighbour_vb_strides[k];
      }
    }
  }
  g.args.neighbour_slots = slots;
  g.args.consts = g.consts.data();
  // The plants' A and B from the models' when all four are the models.
  bool plant_is_model = true;
  for (int l = 0; l < kLanes; ++l) {
    const FollowerModel& f = *inputs[g.members[l]].model;
    plant_is_model = plant_is_model && f.A_plant.size() == 0 && f.B_plant.size() == 0;
  }
  g.args.A_plant = plant_is_model ? o.A : o.A_plant;
  g.args.B_plant = plant_is_model ? o.B : o.B_plant;
  g.args.block = s.followers[g.members[0]].layout.off_x;
  g.args.neighbour_index = g.neighbour_index.data();
  g.args.mu2 = inputs[g.members[0]].settings.mu2;
  g.args.kappa = inputs[g.members[0]].settings.kappa;
  g.args.petm_c = inputs[g.members[0]].settings.petm_c;
  g.args.observer_omega = inputs[g.members[0]].settings.observer_omega;
  g.args.terms = terms;
}

}  // namespace

Simulator::Simulator(Problem problem, KernelPath kernels) : impl_(std::make_unique<Impl>()) {
  const std::vector<ValidationIssue> issues = Validate(problem);
  if (!issues.empty()) throw InputError(issues.front().path, issues.front().message);
  CheckWorkLimit(problem);
  Impl& s = *impl_;
  s.problem = std::move(problem);
  const System& sys = s.problem.system;
  s.nv = sys.nv();
  const Index nv = s.nv;
  const int N = sys.N();
  // The graph as lists (W = [a_ij] is sparse; a dense W is N² for large N).
  const VectorXd a0 = LeaderAdjacency(sys);
  std::vector<std::vector<int>> senders(static_cast<std::size_t>(N));
  std::vector<int> out_degree(static_cast<std::size_t>(N), 0);
  std::vector<std::vector<int>> receivers(static_cast<std::size_t>(N));
  for (const auto& [j, i] : sys.graph.edges) {
    senders[i - 1].push_back(j - 1);
    ++out_degree[j - 1];
    receivers[j - 1].push_back(i - 1);
  }
  Index offset = nv;
  s.followers.resize(N);
  for (int i = 0; i < N; ++i) {
    const FollowerModel& fm = sys.followers[i];
    FollowerData& f = s.followers[i];
    f.n = fm.n();
    f.m = fm.m();
    f.ne = fm.ne();
    f.ny = fm.ny();
    f.design = s.problem.design.followers[i];
    f.in_neighbors = senders[i];
    std::sort(f.in_neighbors.begin(), f.in_neighbors.end());  // as a scan of W's row
    f.a_i0 = a0(i);
    f.degree = static_cast<double>(f.in_neighbors.size()) + a0(i);
    f.out_degree = out_degree[i];
    f.out_neighbors = receivers[i];
    f.decay_S = DecayIndex(s.decay_rates, f.design.gamma_S);
    f.decay_v = DecayIndex(s.decay_rates, f.design.gamma_v);
    f.decay_psi = DecayIndex(s.decay_rates, f.design.gamma_psi);
    f.decay_omega = DecayIndex(s.decay_rates, f.design.gamma_omega);
    if (static_cast<int>(s.problem.simulation.initial.size()) == N) {
      f.initial = s.problem.simulation.initial[i];
    }
  }
  // The stacked state: v, the lane groups' blocks, the other followers'
  // segments, then the PETM-A links' states.
  FormLaneGroups(s, kernels);
  for (const internal::LaneGroup& g : s.groups) {
    for (int l = 0; l < internal::kLanes; ++l)
      AssignLayout(s.followers[g.members[l]], nv, offset + l, internal::kLanes);
    offset += internal::kLanes * internal::StateLayoutOf(g.dims).size;
  }
  for (int i : s.solo) {
    AssignLayout(s.followers[i], nv, offset, 1);
    offset = s.followers[i].layout.end;
  }
  // Message losses and delays (docs/robustness.md): the slots in flight per
  // link, ceil(bound / period) + 1, and PETM-A's per-link copies.
  const SimulationOptions& so = s.problem.simulation;
  const auto capacity = [](double bound, double period) {
    return bound > 0.0 ? static_cast<int>(std::ceil(bound / period)) + 1 : 0;
  };
  double smallest_period = s.problem.design.T;
  for (int i = 0; i < N; ++i) {
    const double Ts = s.problem.design.followers[i].Ts;
    smallest_period = std::min(smallest_period, Ts);
    s.capacity_b.push_back(capacity(so.delay_b, Ts));
    s.capacity_c.push_back(capacity(so.delay_c, Ts));
  }
  s.instant_tol = 1e-9 * smallest_period;  // SamplingGrid's merge tolerance
  s.links_a = so.loss_a > 0.0 || so.delay_a > 0.0;
  if (s.links_a) {
    // ceil(0) + 1 = 1 without a delay: a message is sent and delivered at once.
    s.capacity_a = std::max(capacity(so.delay_a, s.problem.design.T), 1);
    for (int i = 0; i < N; ++i) {
      FollowerData& f = s.followers[i];
      f.first_in_link = static_cast<int>(s.links.size());
      for (int j : f.in_neighbors) {
        s.followers[j].out_links.push_back(static_cast<int>(s.links.size()));
        s.links.push_back({j, i, offset, offset + nv});
        offset += nv * (1 + s.capacity_a);
      }
    }
  }
  // One entry that stays zero (nothing integrates it): what lanes with fewer
  // in-neighbours than their group's others read (LaneGroupArgs).
  s.zero_entry = offset;
  s.state_size = offset + 1;
  // Kernels last: they need every follower's layout for the coupling terms.
  const internal::KernelSettings settings{
      s.problem.design.mu2, s.problem.design.kappa, s.problem.design.petm_c,
      s.problem.simulation.observer_input == ObserverInput::kOmega};
  for (int i = 0; i < N; ++i) {
    const FollowerData& f = s.followers[i];
    s.triggers.push_back({f.design.iota_S, f.design.iota_v, f.design.iota_psi,
                          f.design.iota_psi_bar, f.decay_S, f.decay_v, f.decay_psi,
                          s.capacity_b[i] > 0});
  }
  std::vector<internal::KernelInputs> inputs;
  for (int i = 0; i < N; ++i) {
    FollowerData& f = s.followers[i];
    internal::KernelInputs in{&sys.followers[i], &f.design, nv, f.layout, {}, {}, f.a_i0,
                              f.degree,          settings};
    // The v̄_j this follower uses: the sender's own, or its copy of it.
    for (size_t k = 0; k < f.in_neighbors.size(); ++k) {
      const internal::FollowerLayout& from = s.followers[f.in_neighbors[k]].layout;
      in.neighbour_vb_offsets.push_back(s.links_a ? s.links[f.first_in_link + k].off_copy
                                                  : from.off_vb);
      in.neighbour_vb_strides.push_back(s.links_a ? 1 : from.stride);
    }
    // Lane groups' followers keep a kernel of their own too: the channel
    // checks' per-follower arithmetic (ψ_i, the correction, PETM-A's distances).
    f.kernel = kernels == KernelPath::kDynamic ? internal::MakeDynamicFollowerKernel(in)
                                               : internal::MakeFollowerKernel(in);
    inputs.push_back(std::move(in));
  }
  for (internal::LaneGroup& g : s.groups) PrepareLaneGroup(s, g, inputs);
}

Simulator::~Simulator() = default;
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;

const Problem& Simulator::problem() const { return impl_->problem; }

KernelInfo Simulator::kernel_info() const {
  KernelInfo info;
  info.lane_groups = static_cast<int>(impl_->groups.size());
  info.own_kernels = static_cast<int>(impl_->solo.size());
  if (!impl_->groups.empty()) info.lane_instruction_set = impl_->groups[0].kernel->instruction_set;
  return info;
}

std::unique_ptr<SimulationContext> Simulator::CreateContext() const {
  const Impl& s = *impl_;
  auto c = std::make_unique<SimulationContext::Buffers>();
  c->owner = &s;
  c->y.resize(s.state_size);
  c->acc.setZero(s.state_size);
  c->stage_a.setZero(s.state_size);  // zero_entry stays 0 in every buffer
  c->stage_b.setZero(s.state_size);
  c->fire_a.assign(s.followers.size(), 0);
  c->slope_marked.assign(s.followers.size(), 0);
  c->slope_followers.reserve(s.followers.size());
  c->lane_slopes_stale.assign(s.groups.size(), 1);
  c->distance_S.assign(s.followers.size(), 0.0);
  c->distance_v.assign(s.followers.size(), 0.0);
  c->decay.assign(s.decay_rates.size(), 0.0);
  c->decay_time.assign(s.decay_rates.size(), kNaN);
  c->held.resize(s.followers.size());
  // One value after the other for all followers (not follower after
  // follower): a lane group's four followers then have each value in one or
  // two cache lines, and the groups of a large network read them in order.
  const auto each = [&](auto&& size) {
    for (size_t i = 0; i < s.followers.size(); ++i) size(s.followers[i], c->held[i]);
  };
  each([](const FollowerData& f, FollowerHeld& h) { h.omega.resize(f.m); });
  each([](const FollowerData& f, FollowerHeld& h) { h.e.resize(f.ne); });
  each([](const FollowerData& f, FollowerHeld& h) { h.ym.resize(f.ny); });
  each([](const FollowerData& f, FollowerHeld& h) { h.psi.resize(f.ny); });
  each([](const FollowerData& f, FollowerHeld& h) { h.psi_sent.resize(f.ny); });
  each([](const FollowerData& f, FollowerHeld& h) { h.ym_sent.resize(f.ny); });
  each([](const FollowerData& f, FollowerHeld& h) { h.psi_held.resize(f.ny); });
  each([](const FollowerData& f, FollowerHeld& h) { h.ym_held.resize(f.ny); });
  each([](const FollowerData& f, FollowerHeld& h) { h.corr.resize(f.n); });
  each([](const FollowerData& f, FollowerHeld& h) { h.u_held.resize(f.m); });
  each([](const FollowerData& f, FollowerHeld& h) { h.u_sent.resize(f.m); });
  each([](const FollowerData& f, FollowerHeld& h) { h.noise.setZero(f.ny); });
  each([&s](const FollowerData&, FollowerHeld& h) { h.S_b.resize(s.nv, s.nv); });
  each([&s](const FollowerData&, FollowerHeld& h) { h.dS.resize(s.nv, s.nv); });
  each([](const FollowerData& f, FollowerHeld& h) { h.scratch.resize(f.kernel->ScratchSize()); });
  for (const internal::LaneGroup& g : s.groups) {
    c->lane_held.emplace_back(
        static_cast<std::size_t>(internal::kLanes * internal::HeldLayoutOf(g.dims).size), 0.0);
    internal::LaneGroupArgs args = g.args;
    args.held = c->lane_held.back().data();
    c->lane_args.push_back(args);
    internal::LaneFollowerHeld out{};
    for (int l = 0; l < internal::kLanes; ++l) {
      FollowerHeld& h = c->held[g.members[l]];
      out.omega[l] = h.omega.data();
      out.e[l] = h.e.data();
      out.ym[l] = h.ym.data();
      out.psi[l] = h.psi.data();
      out.psi_sent[l] = h.psi_sent.data();
      out.ym_sent[l] = h.ym_sent.data();
      out.psi_held[l] = h.psi_held.data();
      out.u_sent[l] = h.u_sent.data();
      out.corr[l] = h.corr.data();
      out.e_norm[l] = &h.e_norm;
      out.u_squared_norm[l] = &h.u_squared_norm;
    }
    c->lane_followers.push_back(out);
  }
  c->lane_corr_stale.assign(s.groups.size(), 1);
  const auto pool = [](int capacity, Index size, Index size2) {
    internal::InFlight q;
    q.capacity = capacity;
    q.active.assign(capacity, 0);
    q.sent.assign(capacity, 0.0);
    q.arrive.assign(capacity, 0.0);
    q.value.assign(capacity, VectorXd::Zero(size));
    q.value2.assign(capacity, VectorXd::Zero(size2));
    return q;
  };
  for (size_t e = 0; e < s.links.size(); ++e) {
    c->flight_a.push_back(pool(s.capacity_a, s.nv * s.nv, 0));
    c->flight_a.back().held.setZero(s.nv * s.nv);
  }
  for (size_t i = 0; i < s.followers.size(); ++i) {
    const FollowerData& f = s.followers[i];
    c->flight_b.push_back(pool(s.capacity_b[i], f.ny, f.ny));
    c->flight_c.push_back(pool(s.capacity_c[i], f.m, 0));
  }
  return std::make_unique<SimulationContext>(std::move(c));
}

SimulationResult Simulator::Simulate(const RunOptions& options) const {
  auto context = CreateContext();
  return Simulate(*context, options);
}

SimulationResult Simulator::Simulate(SimulationContext& context, const RunOptions& options) const {
  const Impl& s = *impl_;
  SimulationContext::Buffers& c = context.buffers();
  if (c.owner != &s) {
    throw std::invalid_argument(
        "Simulator::Simulate: the context was created by another Simulator (use this one's "
        "CreateContext)");
  }
  const Problem& p = s.problem;
  const Index nv = s.nv;
  const int N = static_cast<int>(s.followers.size());
  const bool petm_c = p.design.petm_c;
  const double horizon = p.simulation.horizon;
  const double max_step = p.simulation.max_step;
  const double tol = p.simulation.convergence_tol;
  const double final_from = horizon - p.simulation.final_window - 1e-12;
  const bool stop_at_exit = options.stop_out_of_scope;

  // --- Result buffers, sized up front so the loop never allocates.
  SimulationResult r;
  const SamplingGrid grid0(p);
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
    // One sample at t = 0 and one per RK4 step: walk the grid once to count.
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

  // --- Initial state (estimators default to zero, docs/design.md §1).
  VectorXd& y = c.y;
  y.setZero();
  y.segment(0, nv) = p.system.leader.v0;
  for (int i = 0; i < N; ++i) {
    const FollowerData& f = s.followers[i];
    const InitialEstimates& init = f.initial;
    const internal::FollowerLayout& lay = f.layout;
    internal::States(y, lay.off_x, f.n, lay.stride) = p.system.followers[i].x0;
    if (init.x_hat.size() > 0) internal::States(y, lay.off_xh, f.n, lay.stride) = init.x_hat;
    if (init.v_hat.size() > 0) internal::States(y, lay.off_vh, nv, lay.stride) = init.v_hat;
    auto Z = internal::StateBlock(y, lay.off_Z, f.n + f.m, nv, lay.stride);
    if (init.X_hat.size() > 0) Z.topRows(f.n) = init.X_hat;
    if (init.U_hat.size() > 0) Z.bottomRows(f.m) = init.U_hat;
    if (init.S_hat.size() > 0) internal::StateBlock(y, lay.off_Sh, nv, nv, lay.stride) = init.S_hat;
    FollowerHeld& h = c.held[i];
    std::fill(std::begin(h.last_event), std::end(h.last_event), 0.0);
    std::fill(std::begin(h.warned), std::end(h.warned), false);
    h.noise_draws = 0;
    std::fill(std::begin(h.loss_draws), std::end(h.loss_draws), std::uint64_t{0});
  }
  std::fill(c.decay_time.begin(), c.decay_time.end(), kNaN);

  // t = 0 is an event of every channel (not counted).
  for (int i = 0; i < N; ++i) {
    const FollowerData& f = s.followers[i];
    FollowerHeld& h = c.held[i];
    const internal::FollowerLayout& lay = f.layout;
    h.S_b = internal::StateBlock(y, lay.off_Sh, nv, nv, lay.stride);
    internal::States(y, lay.off_vb, nv, lay.stride) =
        internal::States(y, lay.off_vh, nv, lay.stride);  // v̄_i(0) = v̂_i(0)
  }
  // t = 0's broadcasts are delivered on every link; nothing is in flight.
  for (size_t e = 0; e < s.links.size(); ++e) {
    internal::InFlight& q = c.flight_a[e];
    const FollowerData& from = s.followers[s.links[e].from];
    q.held = Map<const VectorXd>(c.held[s.links[e].from].S_b.data(), nv * nv);
    y.segment(s.links[e].off_copy, nv) =
        internal::States(y, from.layout.off_vb, nv, from.layout.stride);
  }
  for (auto* flights : {&c.flight_a, &c.flight_b, &c.flight_c}) {
    for (internal::InFlight& q : *flights) {
      std::fill(q.active.begin(), q.active.end(), 0);
      q.held_sent = 0.0;
      q.loss_draws = q.delay_draws = 0;
    }
  }
  internal::UpdateObserverSlopes(s, c);
  for (int i = 0; i < N; ++i) {
    const FollowerData& f = s.followers[i];
    FollowerHeld& h = c.held[i];
    f.kernel->Omega(y.data(), h);
    h.u_held = h.omega;  // PETM-C event at 0: u_i(0) = ω_i(0)
    h.u_sent = h.u_held;
    f.kernel->Outputs(y.data(), h.omega, h);
    f.kernel->Psi(y.data(), h);
    // The sensor's reading at 0 is noisy too (delivered: t = 0's events are).
    internal::MeasurementAtSensorInstant(s, i, h);
    h.psi_held = h.psi_sent;
    h.ym_held = h.ym_sent;
    f.kernel->Correction(y.data(), h.omega, h);
  }

  // Metrics bookkeeping on the step grid.
  double conv_candidate = kNaN;
  double prev_sum_e = 0, prev_sum_e2 = 0, prev_sum_u2 = 0;
  double t_prev_sample = 0, prev_max_e = 0;
  bool first_sample = true;
  // ω_i, e_i and y_mi at the current y for the applied input, after every
  // RK4 step: the sampling instant's checks and the metrics share them.
  // (The lane groups' last RK4 stage evaluates theirs: `groups` false.)
  auto evaluate_outputs = [&](bool groups) {
    for (size_t k = 0; groups && k < s.groups.size(); ++k)
      s.groups[k].kernel->evaluate_outputs(c.lane_args[k], y.data(), c.lane_followers[k]);
    for (int i : s.solo) s.followers[i].kernel->EvaluateOutputs(y.data(), c.held[i]);
  };
  // Metrics of the outputs of evaluate_outputs().
  auto sample = [&](double t) {
    double max_e = 0, sum_e = 0, sum_e2 = 0, sum_u2 = 0;
    for (int i = 0; i < N; ++i) {
      FollowerHeld& h = c.held[i];
      const VectorXd& u = petm_c ? h.u_held : h.omega;
      const double en = h.e_norm;
      max_e = std::max(max_e, en);
      sum_e += en;
      sum_e2 += en * en;
      sum_u2 += h.u_squared_norm;
      if (options.record_trajectories) {
        const Index k = static_cast<Index>(tr.t.size());
        tr.y[i].col(k) = h.ym;
        tr.e[i].col(k) = h.e;
        tr.u[i].col(k) = u;
        tr.e_norm[i](k) = en;
        tr.r[i].col(k).noalias() = p.system.followers[i].F.lazyProduct(y.head(nv));
        tr.r[i].col(k) *= -1.0;
      }
    }
    if (options.record_trajectories) {
      tr.v.col(static_cast<Index>(tr.t.size())) = y.segment(0, nv);
      tr.t.push_back(t);
    }
    r.max_error = std::max(r.max_error, max_e);
    if (t >= final_from) r.final_error = std::max(r.final_error, max_e);
    if (first_sample) {
      if (max_e < tol) conv_candidate = 0.0;
    } else {
      const double dt = t - t_prev_sample;
      r.iae += 0.5 * dt * (sum_e + prev_sum_e);
      r.ise += 0.5 * dt * (sum_e2 + prev_sum_e2);
      r.control_effort += 0.5 * dt * (sum_u2 + prev_sum_u2);
      // Convergence time: the last downward crossing of tol by max_i ‖e_i‖,
      // linearly interpolated between samples (first-order independent of
      // the step size).
      if (max_e >= tol) {
        conv_candidate = kNaN;
      } else if (prev_max_e >= tol) {
        conv_candidate = t_prev_sample + dt * (prev_max_e - tol) / (prev_max_e - max_e);
      }
    }
    if (max_e >= tol && t > options.convergence_deadline && !r.scope_exit.out())
      r.scope_exit = {ScopeExitReason::kConvergence, t, r.messages, max_e, kNaN};
    first_sample = false;
    prev_sum_e = sum_e, prev_sum_e2 = sum_e2, prev_sum_u2 = sum_u2, prev_max_e = max_e;
    t_prev_sample = t;
  };
  std::fill(c.lane_corr_stale.begin(), c.lane_corr_stale.end(), 1);
  internal::RefreshLaneHeld(s, c);
  evaluate_outputs(true);
  sample(0.0);

  // --- Main loop over the merged sampling grid.
  SamplingGrid grid = grid0;
  double t = 0.0;
  r.status = SimulationStatus::kCompleted;
  // Steps until the next look at options.cancel (0: look before the first).
  std::int64_t until_cancel_check = 0;
  const bool watched = options.cancel != nullptr ||
                       options.deadline != std::chrono::steady_clock::time_point::max();
  while (grid.Next()) {
    // The held values changed at the last instant's checks (or at t = 0).
    internal::RefreshLaneHeld(s, c);
    const double t_next = grid.now();
    const Index steps = StepsPerInterval(t_next - t, max_step);
    // (One step is the common case: no division on the way to the first stage.)
    const double h_step = steps == 1 ? t_next - t : (t_next - t) / static_cast<double>(steps);
    const StageStep stage1{StageKind::kFirst, 0.5 * h_step, 0.0, 0.0};
    const StageStep stage2{StageKind::kMiddle, 0.5 * h_step, 0.0, stage1.a};
    const StageStep stage3{StageKind::kMiddle, h_step, 0.0, stage2.a};
    const StageStep stage4{StageKind::kLast, 0.0, h_step / 6.0, stage3.a};
    double* const point_a = c.stage_a.data();
    double* const point_b = c.stage_b.data();
    for (Index k = 0; k < steps; ++k) {
      if (watched && --until_cancel_check < 0) {
        until_cancel_check = kCancelCheckSteps - 1;
        const bool cancelled =
            options.cancel != nullptr && options.cancel->load(std::memory_order_relaxed);
        if (cancelled || std::chrono::steady_clock::now() > options.deadline) {
          r.status = cancelled ? SimulationStatus::kCancelled : SimulationStatus::kTimeLimit;
          r.end_time = t + static_cast<double>(k) * h_step;
          r.message = std::string(cancelled ? "cancelled" : "time limit reached") + " at t = " +
                      std::to_string(r.end_time) + " s";
          break;
        }
      }
      // Classical RK4, y ← y + h/6 (k1 + 2 k2 + 2 k3 + k4); held quantities
      // are constant on the whole interval.
      s.Stage<StageKind::kFirst>(c, y.data(), point_a, stage1);  // k1 at y
      s.Stage<StageKind::kMiddle>(c, point_a, point_b, stage2);  // k2 at y + (h/2) k1
      s.Stage<StageKind::kMiddle>(c, point_b, point_a, stage3);  // k3 at y + (h/2) k2
      s.Stage<StageKind::kLast>(c, point_a, nullptr, stage4);    // k4 at y + h k3
      const double t_step = (k + 1 == steps) ? t_next : t + (k + 1) * h_step;
      if (!WithinLimit(y, options.divergence_limit)) {
        r.status = SimulationStatus::kDiverged;
        r.end_time = t_step;
        // Off the hot path: the run is over.
        r.message = "state exceeded " + std::to_string(options.divergence_limit) +
                    " (or became non-finite) at t = " + std::to_string(t_step) + " s" +
                    internal::StepHint(p, h_step);
        break;
      }
      evaluate_outputs(false);
      if (k + 1 < steps) {
        sample(t_step);
        if (stop_at_exit && r.scope_exit.out()) break;
      }
    }
    if (r.status != SimulationStatus::kCompleted) break;  // diverged, cancelled, time limit
    if (stop_at_exit && r.scope_exit.out()) {
      r.status = SimulationStatus::kStopped;
      r.end_time = r.scope_exit.time;
      break;
    }
    t = t_next;

    // The channels at t, in the order of the channel table: PETM-A of all
    // agents, then per follower on its sensor grid PETM-B, the observer
    // correction and PETM-C (channel_checks.hpp).
    if (grid.on_a()) internal::CheckPetmA(s, c, t, options, r);
    // A lane group with all four followers on their grids does its
    // followers' part four at a time (the followers are independent here).
    const auto sensor_instant = [&](int i) {
      if (!grid.on_sensor(i)) return;
      internal::CheckPetmB(s, c, i, t, options, r);
      internal::CorrectObserver(s, c, i);
      if (petm_c) internal::CheckPetmC(s, c, i, t, options, r);
    };
    for (size_t k = 0; k < s.groups.size(); ++k) {
      bool all = true;
      for (int i : s.groups[k].members) all = all && grid.on_sensor(i);
      if (all) {
        internal::SensorInstantOfGroup(s, c, static_cast<int>(k), t, options, r);
      } else {
        for (int i : s.groups[k].members) sensor_instant(i);
      }
    }
    for (int i : s.solo) sensor_instant(i);
    if (r.messages > options.message_limit && !r.scope_exit.out())
      r.scope_exit = {ScopeExitReason::kMessages, t, r.messages, prev_max_e, conv_candidate};
    sample(t);
    if (stop_at_exit && r.scope_exit.out()) {
      r.status = SimulationStatus::kStopped;
      r.end_time = r.scope_exit.time;
      break;
    }
  }
  r.final_v = y.head(nv);
  for (int i = 0; i < N; ++i) {
    const internal::FollowerLayout& lay = s.followers[i].layout;
    const Index n = s.followers[i].n, m = s.followers[i].m;
    const VectorXd& y_end = y;
    r.final_x.push_back(internal::States(y_end, lay.off_x, n, lay.stride));
    InitialEstimates est;
    est.S_hat = internal::StateBlock(y_end, lay.off_Sh, nv, nv, lay.stride);
    est.v_hat = internal::States(y_end, lay.off_vh, nv, lay.stride);
    const auto Z = internal::StateBlock(y_end, lay.off_Z, n + m, nv, lay.stride);
    est.X_hat = Z.topRows(n);
    est.U_hat = Z.bottomRows(m);
    est.x_hat = internal::States(y_end, lay.off_xh, n, lay.stride);
    r.final_estimates.push_back(std::move(est));
  }
  if (r.status == SimulationStatus::kCompleted) {
    r.end_time = t;
    r.convergence_time = conv_candidate;
  } else if (r.status == SimulationStatus::kDiverged) {
    r.convergence_time = kNaN;
    r.final_error = std::numeric_limits<double>::infinity();
  } else {
    r.convergence_time = kNaN;  // stopped: unknown, beyond the deadline
  }
  return r;
}

SimulationResult Simulate(const Problem& problem, const RunOptions& options) {
  return Simulator(problem).Simulate(options);
}

}  // namespace petune
