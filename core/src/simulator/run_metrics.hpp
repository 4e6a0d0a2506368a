// Private to petune::core: the run's metrics on the RK4 step grid, the
// accumulator that Simulate() feeds after every step (docs/design.md §1).
#pragma once

#include "simulator/simulator_impl.hpp"

namespace petune::internal {

// Accumulates SimulationResult's max_error, final_error, iae, ise,
// control_effort and convergence time from the outputs at every sample (the
// trajectories too, when recorded), and opens the convergence scope exit
// (RunOptions::convergence_deadline). Integrals by the trapezoidal rule on
// the step grid.
class RunMetrics {
 public:
  RunMetrics(const Simulator::Impl& s, const RunOptions& options, SimulationResult& r);

  // The sample at t of the outputs just evaluated: ‖e_i‖, ‖u_i‖² where
  // c.e_norm_of, c.u_squared_norm_of say; recorded trajectories read ω_i,
  // e_i, y_mi of c.held (the caller copies a lane group's there first:
  // SyncLaneOutputs).
  void Sample(const SimulationContext::Buffers& c, double t);

  // The last downward crossing of tol by max_i ‖e_i‖ so far, NaN while above.
  double convergence_time() const { return conv_candidate_; }
  // max_i ‖e_i‖ at the last sample.
  double last_max_error() const { return prev_max_e_; }

 private:
  const Simulator::Impl& s_;
  const RunOptions& options_;
  SimulationResult& r_;
  const int n_followers_;
  const Index nv_;
  const bool petm_c_;
  const double tol_, final_from_;
  double conv_candidate_ = kNaN;
  double prev_sum_e_ = 0, prev_sum_e2_ = 0, prev_sum_u2_ = 0;
  double t_prev_sample_ = 0, prev_max_e_ = 0;
  bool first_sample_ = true;
};

}  // namespace petune::internal
