// Private to petune::tuning (built with pagmo2): the tied space of petune
// pareto's first stage.
#pragma once

#include "petune/search/internal/pagmo_udp.hpp"
#include "petune/tuning/space.hpp"

namespace petune::tuning::internal {

// Every per-follower parameter of `full` that covers all followers with one
// width becomes one shared variable (block); the others stay as they are.
TiedMap TieFollowers(const ParameterSpace& full);

}  // namespace petune::tuning::internal
