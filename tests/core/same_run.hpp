// ExpectSameRun: two simulations agree bit for bit in every output (counts,
// event and loss times, metrics, final states and estimates, the recorded
// u and e when present). Shared by the simulator's noise, loss and delay tests.
#pragma once

#include <gtest/gtest.h>

#include <cstddef>

#include "petune/core/simulator.hpp"

namespace petune {

inline void ExpectSameRun(const SimulationResult& a, const SimulationResult& b) {
  EXPECT_EQ(a.messages, b.messages);
  for (int k = 0; k < kChannelCount; ++k) {
    EXPECT_EQ(a.events[k].counts, b.events[k].counts);
    EXPECT_EQ(a.events[k].times, b.events[k].times);
    EXPECT_EQ(a.events[k].lost, b.events[k].lost);
  }
  EXPECT_EQ(a.convergence_time, b.convergence_time);
  EXPECT_EQ(a.final_error, b.final_error);
  EXPECT_EQ(a.max_error, b.max_error);
  EXPECT_EQ(a.iae, b.iae);
  EXPECT_EQ(a.ise, b.ise);
  EXPECT_EQ(a.control_effort, b.control_effort);
  EXPECT_EQ(a.final_x, b.final_x);
  EXPECT_EQ(a.final_v, b.final_v);
  ASSERT_EQ(a.final_estimates.size(), b.final_estimates.size());
  for (size_t i = 0; i < a.final_estimates.size(); ++i) {
    EXPECT_EQ(a.final_estimates[i].S_hat, b.final_estimates[i].S_hat);
    EXPECT_EQ(a.final_estimates[i].v_hat, b.final_estimates[i].v_hat);
    EXPECT_EQ(a.final_estimates[i].x_hat, b.final_estimates[i].x_hat);
  }
  ASSERT_EQ(a.trajectories.u.size(), b.trajectories.u.size());
  for (size_t i = 0; i < a.trajectories.u.size(); ++i) {
    EXPECT_EQ(a.trajectories.u[i], b.trajectories.u[i]);
    EXPECT_EQ(a.trajectories.e[i], b.trajectories.e[i]);
  }
}

}  // namespace petune
