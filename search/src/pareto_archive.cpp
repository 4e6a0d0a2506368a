// The Pareto archive of petune pareto (docs/pareto.md): the non-dominated
// set over every feasible evaluation, its exact hypervolume
// (hypervolume_pagmo.cpp or hypervolume_sliced.cpp), the knee.
#include <algorithm>
#include <cmath>
#include <limits>

#include "petune/core/errors.hpp"
#include "hypervolume.hpp"
#include "petune/search/pareto_archive.hpp"

namespace petune::tuning {

bool Dominates(const Vector& a, const Vector& b) {
  bool strictly = false;
  for (std::size_t k = 0; k < a.size() && k < b.size(); ++k) {
    if (a[k] > b[k]) return false;
    if (a[k] < b[k]) strictly = true;
  }
  return strictly;
}

bool ParetoArchive::Add(std::int64_t id, const Vector& objectives, const Vector& x) {
  if (objectives.size() != nobj_) throw Error("ParetoArchive: wrong objective count");
  for (const ParetoPoint& p : points_)
    if (Dominates(p.objectives, objectives) || p.objectives == objectives) return false;
  points_.erase(
      std::remove_if(points_.begin(), points_.end(),
                     [&](const ParetoPoint& p) { return Dominates(objectives, p.objectives); }),
      points_.end());
  points_.push_back({id, objectives, x});
  return true;
}

std::vector<ParetoPoint> ParetoArchive::Front() const {
  std::vector<ParetoPoint> out = points_;
  std::sort(out.begin(), out.end(), [](const ParetoPoint& a, const ParetoPoint& b) {
    if (a.objectives != b.objectives) return a.objectives < b.objectives;
    return a.id < b.id;
  });
  return out;
}

double ParetoArchive::Hypervolume(const Vector& reference) const {
  std::vector<Vector> pts;
  for (const ParetoPoint& p : points_) {
    bool inside = true;
    for (std::size_t k = 0; k < nobj_; ++k)
      if (!(p.objectives[k] < reference[k])) inside = false;
    if (inside) pts.push_back(p.objectives);
  }
  if (pts.empty()) return 0.0;
  return internal::ExactHypervolume(std::move(pts), reference, nobj_);
}

std::int64_t ParetoArchive::Knee(const Vector& reference) const {
  const std::vector<ParetoPoint> front = Front();
  if (front.empty()) return -1;
  // The candidates: the points inside the reference box when there are any.
  std::vector<std::size_t> candidates;
  for (std::size_t i = 0; i < front.size(); ++i) {
    bool inside = reference.size() == nobj_;
    for (std::size_t k = 0; inside && k < nobj_; ++k)
      inside = front[i].objectives[k] < reference[k];
    if (inside) candidates.push_back(i);
  }
  if (candidates.empty())
    for (std::size_t i = 0; i < front.size(); ++i) candidates.push_back(i);
  Vector lo(nobj_, std::numeric_limits<double>::infinity()), hi(nobj_, -lo[0]);
  for (std::size_t i : candidates)
    for (std::size_t k = 0; k < nobj_; ++k) {
      lo[k] = std::min(lo[k], front[i].objectives[k]);
      hi[k] = std::max(hi[k], front[i].objectives[k]);
    }
  std::int64_t best = static_cast<std::int64_t>(candidates.front());
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i : candidates) {
    double d = 0.0;
    for (std::size_t k = 0; k < nobj_; ++k) {
      const double span = hi[k] - lo[k];
      const double z = span > 0 ? (front[i].objectives[k] - lo[k]) / span : 0.0;
      d += z * z;
    }
    if (d < best_d) {
      best_d = d;
      best = static_cast<std::int64_t>(i);
    }
  }
  return best;
}

}  // namespace petune::tuning
