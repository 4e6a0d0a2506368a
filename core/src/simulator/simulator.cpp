// The PET multi-agent simulator's precomputed model: Simulator's constructor
// (the followers' data, the lane groups, the stacked state's layout, the
// kernels), CreateContext (a run's buffers) and the result's reports
// (semantics documented in simulator.hpp). The run itself is simulate.cpp.
#include "petune/core/simulator.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "kernels/follower_kernel.hpp"
#include "petune/core/errors.hpp"
#include "simulator/simulator_impl.hpp"

namespace petune {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using internal::FollowerData;
using internal::FollowerHeld;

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

}  // namespace

const char* SimulationStatusName(SimulationStatus status) {
  switch (status) {
    case SimulationStatus::kNotRun:
      return "not run";
    case SimulationStatus::kCompleted:
      return "completed";
    case SimulationStatus::kDiverged:
      return "diverged";
    case SimulationStatus::kStopped:
      return "stopped (out of scope)";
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
     << Info(channel).floor_hint << ")";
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
                     kernels == KernelPath::kAvx2Lanes || kernels == KernelPath::kDenseLanes;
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
                      const std::vector<internal::KernelInputs>& inputs, KernelPath kernels) {
  using internal::kLanes;
  const internal::LaneConstLayout o = internal::ConstLayoutOf(g.dims);
  g.consts.assign(static_cast<std::size_t>(kLanes * o.size), 0.0);
  // Entries from `at` on: matrix M of lane l, column-major.
  const auto put = [&g](int at, int l, const MatrixXd& M) {
    for (Index c = 0; c < M.cols(); ++c)
      for (Index r = 0; r < M.rows(); ++r) g.consts[kLanes * (at + c * M.rows() + r) + l] = M(r, c);
  };
  internal::LaneTerms terms{false, false, false, false, false};
  bool delayed_b = false, delayed_c = false;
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
    const FollowerDesign& d = *in.design;
    g.consts[kLanes * o.iota_S + l] = d.iota_S;
    g.consts[kLanes * o.iota_S_bar + l] = d.iota_S_bar;
    g.consts[kLanes * o.iota_v + l] = d.iota_v;
    g.consts[kLanes * o.iota_v_bar + l] = d.iota_v_bar;
    g.consts[kLanes * o.iota_psi + l] = d.iota_psi;
    g.consts[kLanes * o.iota_psi_bar + l] = d.iota_psi_bar;
    g.consts[kLanes * o.iota_omega + l] = d.iota_omega;
    g.consts[kLanes * o.iota_omega_bar + l] = d.iota_omega_bar;
    const FollowerData& fd = s.followers[g.members[l]];
    g.args.decay_S[l] = fd.decay_S;
    g.args.decay_v[l] = fd.decay_v;
    g.args.decay_psi[l] = fd.decay_psi;
    g.args.decay_omega[l] = fd.decay_omega;
    delayed_b = delayed_b || s.capacity_b[g.members[l]] > 0;
    delayed_c = delayed_c || s.capacity_c[g.members[l]] > 0;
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
  const SimulationOptions& so = s.problem.simulation;
  g.decides_b = !(so.measurement_noise > 0.0) && !delayed_b;
  g.corrects = g.decides_b && !(so.loss_b > 0.0);
  g.decides_c = s.problem.design.petm_c && !delayed_c;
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
  // The kernel that skips what the constants' structure makes zero.
  if (kernels != KernelPath::kDenseLanes) g.kernel = g.kernel->structured(g.args);
}

}  // namespace

Simulator::Simulator(Problem problem, KernelPath kernels) : impl_(std::make_unique<Impl>()) {
  const std::vector<ValidationIssue> issues = Validate(problem);
  if (!issues.empty()) throw InputError(issues.front().path, issues.front().message);
  CheckWorkLimit(problem);
  RunOptions records_nothing;
  records_nothing.record_trajectories = false;
  records_nothing.record_event_times = false;
  CheckMemoryLimit(problem, records_nothing);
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
    for (int k : {f.decay_S, f.decay_v}) {
      if (std::find(s.rates_a.begin(), s.rates_a.end(), k) == s.rates_a.end())
        s.rates_a.push_back(k);
    }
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
  s.lanes_end = offset;
  for (int i : s.solo) {
    AssignLayout(s.followers[i], nv, offset, 1);
    offset = s.followers[i].layout.end;
  }
  // Message losses and delays (docs/robustness.md): the slots in flight per
  // link (InFlightSlots: ceil(bound / period) + 1, at most the messages the
  // horizon sends + 1; CheckMemoryLimit made sure an int counts them), and
  // PETM-A's per-link copies.
  const SimulationOptions& so = s.problem.simulation;
  const auto capacity = [&so](double bound, double period) {
    return static_cast<int>(internal::InFlightSlots(bound, period, so.horizon));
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
                          f.design.iota_psi_bar, f.design.iota_S_bar, f.design.iota_v_bar,
                          f.decay_S, f.decay_v, f.decay_psi, s.capacity_b[i] > 0});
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
  for (internal::LaneGroup& g : s.groups) PrepareLaneGroup(s, g, inputs, kernels);
  if (!s.groups.empty()) s.groups[0].args.leader_S = s.problem.system.leader.S.data();
  s.one_group = s.groups.size() == 1 && s.solo.empty() && !s.links_a;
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
  for (const internal::LaneGroup& g : impl_->groups)
    info.structured_groups += std::string(g.kernel->structure) != "dense" ? 1 : 0;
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
  c->fired_a.reserve(s.followers.size());
  c->slope_marked.assign(s.followers.size(), 0);
  c->slope_followers.reserve(s.followers.size());
  c->lane_slopes_stale.assign(s.groups.size(), 1);
  c->distance_S.assign(s.followers.size(), 0.0);
  c->distance_v.assign(s.followers.size(), 0.0);
  c->decay.assign(s.decay_rates.size(), 0.0);
  c->decay_time.assign(s.decay_rates.size(), internal::kNaN);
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
  for (size_t i = 0; i < s.followers.size(); ++i) {
    c->e_norm_of.push_back(&c->held[i].e_norm);
    c->u_squared_norm_of.push_back(&c->held[i].u_squared_norm);
  }
  for (const internal::LaneGroup& g : s.groups) {
    c->lane_held.emplace_back(
        static_cast<std::size_t>(internal::kLanes * internal::HeldLayoutOf(g.dims).size), 0.0);
    internal::LaneGroupArgs args = g.args;
    args.held = c->lane_held.back().data();
    c->lane_args.push_back(args);
    const internal::LaneOutLayout o = internal::OutLayoutOf(g.dims);
    c->lane_out.emplace_back(static_cast<std::size_t>(internal::kLanes * o.size), 0.0);
    internal::LaneFollowerHeld out{};
    out.out = c->lane_out.back().data();
    for (int l = 0; l < internal::kLanes; ++l) {
      FollowerHeld& h = c->held[g.members[l]];
      out.psi[l] = h.psi.data();
      out.psi_sent[l] = h.psi_sent.data();
      out.ym_sent[l] = h.ym_sent.data();
      out.psi_held[l] = h.psi_held.data();
      out.u_sent[l] = h.u_sent.data();
      c->e_norm_of[g.members[l]] = out.out + internal::kLanes * o.e_norm + l;
      c->u_squared_norm_of[g.members[l]] = out.out + internal::kLanes * o.u_squared_norm + l;
    }
    c->lane_followers.push_back(out);
    c->lane_instant.emplace_back();
  }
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

}  // namespace petune
