// Private to petune::core: the merged grid of all sampling instants that
// Simulate() walks (docs/design.md §1.2).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "petune/core/model.hpp"

namespace petune::internal {

// The merged grid of all sampling instants: PETM-A at kT, follower i's sensor
// (PETM-B/C) at p·𝒯^i. Instants are computed as k·period (no accumulation).
// Followers of equal periods share one counter: an instant costs the number
// of distinct periods, not of followers.
class SamplingGrid {
 public:
  explicit SamplingGrid(const Problem& p) : T_(p.design.T), horizon_(p.simulation.horizon) {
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
    one_period_ = Ts_.size() == 1 && Ts_[0] == T_;
  }
  // Advances to the next instant after the current one; false past the horizon.
  bool Next() {
    if (one_period_) {
      // T = 𝒯^i for all i: every instant is on every grid (what the loop
      // below finds, without it).
      const double next = static_cast<double>(k_ + 1) * T_;
      if (next > horizon_ + merge_tol_) return false;
      ++k_;
      ++p_[0];
      on_a_ = true;
      on_[0] = 1;
      now_ = next;
      return true;
    }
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
  bool one_period_ = false;
};

}  // namespace petune::internal
