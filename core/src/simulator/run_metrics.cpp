#include "simulator/run_metrics.hpp"

#include <algorithm>

namespace petune::internal {

RunMetrics::RunMetrics(const Simulator::Impl& s, const RunOptions& options, SimulationResult& r)
    : s_(s),
      options_(options),
      r_(r),
      n_followers_(static_cast<int>(s.followers.size())),
      nv_(s.nv),
      petm_c_(s.problem.design.petm_c),
      tol_(s.problem.simulation.convergence_tol),
      final_from_(s.problem.simulation.horizon - s.problem.simulation.final_window - 1e-12) {}

void RunMetrics::Sample(const SimulationContext::Buffers& c, double t) {
  const Eigen::VectorXd& y = c.y;
  const Index nv = nv_;
  Trajectories& tr = r_.trajectories;
  double max_e = 0, sum_e = 0, sum_e2 = 0, sum_u2 = 0;
  for (int i = 0; i < n_followers_; ++i) {
    const FollowerHeld& h = c.held[i];
    const Eigen::VectorXd& u = petm_c_ ? h.u_held : h.omega;
    const double en = *c.e_norm_of[i];
    max_e = std::max(max_e, en);
    sum_e += en;
    sum_e2 += en * en;
    sum_u2 += *c.u_squared_norm_of[i];
    if (options_.record_trajectories) {
      const Index k = static_cast<Index>(tr.t.size());
      tr.y[i].col(k) = h.ym;
      tr.e[i].col(k) = h.e;
      tr.u[i].col(k) = u;
      tr.e_norm[i](k) = en;
      tr.r[i].col(k).noalias() =
          s_.problem.system.followers[i].F.lazyProduct(y.head(nv));  // r_i = −F_i v
      tr.r[i].col(k) *= -1.0;
    }
  }
  if (options_.record_trajectories) {
    tr.v.col(static_cast<Index>(tr.t.size())) = y.segment(0, nv);
    tr.t.push_back(t);  // capacity reserved
  }
  r_.max_error = std::max(r_.max_error, max_e);
  if (t >= final_from_) r_.final_error = std::max(r_.final_error, max_e);
  if (first_sample_) {
    if (max_e < tol_) conv_candidate_ = 0.0;
  } else {
    const double dt = t - t_prev_sample_;
    r_.iae += 0.5 * dt * (sum_e + prev_sum_e_);
    r_.ise += 0.5 * dt * (sum_e2 + prev_sum_e2_);
    r_.control_effort += 0.5 * dt * (sum_u2 + prev_sum_u2_);
    // Convergence time: the last downward crossing of tol by max_i ‖e_i‖,
    // linearly interpolated between samples (first-order independent of
    // the step size).
    if (max_e >= tol_) {
      conv_candidate_ = kNaN;
    } else if (prev_max_e_ >= tol_) {
      conv_candidate_ = t_prev_sample_ + dt * (prev_max_e_ - tol_) / (prev_max_e_ - max_e);
    }
  }
  if (max_e >= tol_ && t > options_.convergence_deadline && !r_.scope_exit.out())
    r_.scope_exit = {ScopeExitReason::kConvergence, t, r_.messages, max_e, kNaN};
  first_sample_ = false;
  prev_sum_e_ = sum_e, prev_sum_e2_ = sum_e2, prev_sum_u2_ = sum_u2, prev_max_e_ = max_e;
  t_prev_sample_ = t;
}

}  // namespace petune::internal
