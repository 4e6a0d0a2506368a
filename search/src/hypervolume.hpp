// Private to petune::search: the exact hypervolume of the Pareto archive,
// pagmo2's (hypervolume_pagmo.cpp) or, without it, by slicing
// (hypervolume_sliced.cpp).
#pragma once

#include <vector>

#include "petune/search/problem.hpp"

namespace petune::tuning::internal {

// The volume dominated by `points` (every one strictly inside the box) up to
// `reference` in the first `nobj` objectives; `points` is not empty.
double ExactHypervolume(std::vector<Vector> points, const Vector& reference, std::size_t nobj);

}  // namespace petune::tuning::internal
