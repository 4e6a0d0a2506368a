// The archive's exact hypervolume with pagmo2 (PETUNE_WITH_PAGMO).
#include <pagmo/utils/hypervolume.hpp>

#include "hypervolume.hpp"

namespace petune::tuning::internal {

double ExactHypervolume(std::vector<Vector> points, const Vector& reference, std::size_t nobj) {
  (void)nobj;  // pagmo reads it from the points
  const pagmo::hypervolume hv(points, true);
  return hv.compute(reference);
}

}  // namespace petune::tuning::internal
