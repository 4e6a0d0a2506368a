// The Pareto archive of a multi-objective search (petune pareto,
// docs/pareto.md): the non-dominated set over every point added, its exact
// hypervolume and its knee.
#pragma once

#include <cstdint>
#include <vector>

#include "petune/search/problem.hpp"

namespace petune::tuning {

// a dominates b (minimisation): a ≤ b everywhere and a < b somewhere.
bool Dominates(const Vector& a, const Vector& b);

struct ParetoPoint {
  std::int64_t id = 0;  // the evaluation index (history position)
  Vector objectives;
  Vector x;  // internal coordinates
};

// The non-dominated set of every point added. A point equal in every
// objective to one already in the archive does not enter (the earlier id is
// kept), so the archive is independent of thread count and deterministic.
class ParetoArchive {
 public:
  ParetoArchive() = default;
  explicit ParetoArchive(std::size_t nobj) : nobj_(nobj) {}
  // True when the point entered the front (dominated points it removes).
  bool Add(std::int64_t id, const Vector& objectives, const Vector& x = {});
  // Sorted by the first objective, then the second, ..., then id.
  std::vector<ParetoPoint> Front() const;
  std::size_t size() const { return points_.size(); }
  std::size_t nobj() const { return nobj_; }
  // pagmo2's exact hypervolume of the points that strictly dominate
  // `reference` (0 when none does).
  double Hypervolume(const Vector& reference) const;
  // Index into Front() of the knee (docs/pareto.md): among the points that
  // strictly dominate `reference` (the hypervolume's region; all points when
  // none does or `reference` is empty), each objective scaled to [0, 1] over
  // them, the point closest (Euclidean) to the ideal (0, ..., 0); ties go to
  // the earlier position. -1 when empty.
  std::int64_t Knee(const Vector& reference = {}) const;

 private:
  std::size_t nobj_ = 0;
  std::vector<ParetoPoint> points_;
};

}  // namespace petune::tuning
