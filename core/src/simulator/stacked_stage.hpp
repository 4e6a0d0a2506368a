// Private to petune::core, included by simulate.cpp only: one RK4 stage of
// the whole stacked state (Simulator::Impl::Stage: the leader, the lane
// groups, the followers of their own and the PETM-A links' states) and the
// divergence check after a step.
#pragma once

#include <cmath>
#include <cstring>

#include "simulator/simulator_impl.hpp"

namespace petune {
namespace internal {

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

// Whether the n entries from p are finite and at most `limit` in size, in
// one pass (a NaN fails the comparison).
inline bool WithinLimit(const double* p, Index n, double limit) {
  // Two entries at a time (GCC's vector extension: the compiler leaves the
  // scalar loop a compare and a branch per entry): |x| as x without its sign
  // bit, and a comparison's lanes are −1 when true.
  typedef double Pair __attribute__((vector_size(16)));
  typedef long long Mask __attribute__((vector_size(16)));
  constexpr long long kNoSign = 0x7fffffffffffffffLL;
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

}  // namespace internal

template <internal::StageKind kKind>
void Simulator::Impl::Stage(SimulationContext::Buffers& c, const double* in, double* out,
                            const internal::StageStep& step) const {
  double* y = c.y.data();
  double* acc = c.acc.data();
  // With lane groups the first one integrates the leader (LaneGroupArgs::leader_S).
  if (groups.empty())
    internal::LinearStageAt<kKind>(problem.system.leader.S.data(), nv, 0, in, out, y, acc, step);
  for (size_t k = 0; k < groups.size(); ++k) {
    groups[k].kernel->stage[static_cast<int>(kKind)](c.lane_args[k], in, out, y, acc, step,
                                                     &c.lane_followers[k], &c.lane_instant[k]);
  }
  for (int i : solo) followers[i].kernel->Stage(in, out, y, acc, step, c.held[i]);
  if (!links_a) return;
  // The receivers' copies and the messages in flight (their slots are
  // active for the whole interval or not at all).
  for (size_t e = 0; e < links.size(); ++e) {
    const internal::InFlight& q = c.flight_a[e];
    internal::LinearStageAt<kKind>(q.held.data(), nv, links[e].off_copy, in, out, y, acc, step);
    for (int k = 0; k < q.capacity; ++k) {
      if (!q.active[k]) continue;
      internal::LinearStageAt<kKind>(q.value[k].data(), nv, links[e].off_slots + k * nv, in, out, y,
                                     acc, step);
    }
  }
}

}  // namespace petune
