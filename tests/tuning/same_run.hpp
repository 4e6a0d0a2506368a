// Private to tests/tuning: two tune runs are the same point for point
// (evaluated x, fitness), with the same best and status.
#pragma once

#include <gtest/gtest.h>

#include "petune/tuning/tuner.hpp"

namespace petune::tuning::testing {

inline void ExpectSameRun(const TuneSummary& a, const TuneSummary& b) {
  ASSERT_EQ(a.optimize.history.size(), b.optimize.history.size());
  for (std::size_t k = 0; k < a.optimize.history.size(); ++k) {
    EXPECT_EQ(a.optimize.history[k].x, b.optimize.history[k].x) << k;
    EXPECT_EQ(a.optimize.history[k].detail.fitness, b.optimize.history[k].detail.fitness) << k;
  }
  EXPECT_EQ(a.optimize.best_index, b.optimize.best_index);
  EXPECT_EQ(a.best_fitness, b.best_fitness);
  EXPECT_EQ(a.status, b.status);
}

}  // namespace petune::tuning::testing
