// The archive's exact hypervolume without pagmo2 (PETUNE_WITH_PAGMO=OFF).
#include <algorithm>
#include <utility>
#include <vector>

#include "hypervolume.hpp"

namespace petune::tuning::internal {
namespace {

// Exact hypervolume of points inside the reference box by slicing along the
// last of the first `d` objectives (without pagmo2's algorithms).
double SlicedHypervolume(std::vector<Vector> points, const Vector& reference, std::size_t d) {
  if (points.empty()) return 0.0;
  if (d == 1) {
    double lowest = reference[0];
    for (const Vector& p : points) lowest = std::min(lowest, p[0]);
    return reference[0] - lowest;
  }
  std::sort(points.begin(), points.end(),
            [d](const Vector& a, const Vector& b) { return a[d - 1] < b[d - 1]; });
  double volume = 0.0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const double next = k + 1 < points.size() ? points[k + 1][d - 1] : reference[d - 1];
    if (next > points[k][d - 1])
      volume += (next - points[k][d - 1]) *
                SlicedHypervolume({points.begin(), points.begin() + static_cast<long>(k) + 1},
                                  reference, d - 1);
  }
  return volume;
}

}  // namespace

double ExactHypervolume(std::vector<Vector> points, const Vector& reference, std::size_t nobj) {
  return SlicedHypervolume(std::move(points), reference, nobj);
}

}  // namespace petune::tuning::internal
