#include "petune/objectives/decay_fit.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "petune/core/metric_table.hpp"

namespace petune::objectives {
namespace {

// r = log(a e^{−λ t} + b) − log y, automatic (exact) derivatives. The log
// weighs the tail like the transient, so b measures the ultimate bound
// instead of being swamped by the early, large errors.
struct DecayResidual {
  DecayResidual(double t, double y) : t_(t), log_y_(std::log(std::max(y, kFloor))) {}
  template <typename T>
  bool operator()(const T* const p, T* r) const {
    r[0] = log(p[0] * exp(-p[1] * T(t_)) + p[2]) - T(log_y_);
    return true;
  }
  static constexpr double kFloor = 1e-12;
  double t_, log_y_;
};

}  // namespace

bool DecayFitOptions::IsValid(std::string* error) const {
  if (!(std::isfinite(t_start) && t_start >= 0)) {
    *error = "t_start must be finite and >= 0";
    return false;
  }
  if (max_iterations < 1) {
    *error = "max_iterations must be >= 1";
    return false;
  }
  return true;
}

std::string DecayFitSummary::BriefReport() const {
  char b[160];
  std::snprintf(b, sizeof b, "decay fit %s: a = %.4g, rate = %.4g 1/s, bound = %.4g (cost %.3g)",
                status.c_str(), amplitude, decay_rate, ultimate_bound, cost);
  return b;
}

DecayFitSummary FitDecay(const std::vector<double>& t, const std::vector<double>& error,
                         const DecayFitOptions& options) {
  DecayFitSummary s;
  std::vector<std::pair<double, double>> samples;
  for (std::size_t k = 0; k < std::min(t.size(), error.size()); ++k)
    if (t[k] >= options.t_start && std::isfinite(error[k])) samples.emplace_back(t[k], error[k]);
  // From the largest error on: the decay, not the initial transient's rise.
  const auto peak =
      std::max_element(samples.begin(), samples.end(),
                       [](const auto& a, const auto& b) { return a.second < b.second; });
  if (peak != samples.end()) samples.erase(samples.begin(), peak);
  if (samples.size() < 4) {
    s.status = "too few samples";
    return s;
  }
  // Start: a = first value, b = the tail's minimum, λ from the time to 1/e.
  const double y0 = samples.front().second;
  double tail = samples.back().second;
  for (std::size_t k = samples.size() * 9 / 10; k < samples.size(); ++k)
    tail = std::min(tail, samples[k].second);
  double p[3] = {std::max(y0 - tail, 1e-6), 1.0, std::max(tail, DecayResidual::kFloor)};
  const double target = tail + (y0 - tail) / M_E;
  for (const auto& [tk, yk] : samples)
    if (yk <= target && tk > samples.front().first) {
      p[1] = 1.0 / (tk - samples.front().first);
      break;
    }
  ceres::Problem problem;
  for (const auto& [tk, yk] : samples)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DecayResidual, 1, 3>(
                                 new DecayResidual(tk - samples.front().first, yk)),
                             nullptr, p);
  problem.SetParameterLowerBound(p, 0, DecayResidual::kFloor);
  problem.SetParameterLowerBound(p, 1, 0.0);
  problem.SetParameterLowerBound(p, 2, DecayResidual::kFloor);
  ceres::Solver::Options so;
  so.max_num_iterations = options.max_iterations;
  so.logging_type = ceres::SILENT;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  s.status = summary.termination_type == ceres::CONVERGENCE ? "converged" : "no convergence";
  s.amplitude = p[0];
  s.decay_rate = p[1];
  s.ultimate_bound = p[2];
  s.cost = summary.final_cost;
  s.iterations = static_cast<int>(summary.iterations.size());
  return s;
}

void AddDecayMetrics(const SimulationResult& result, MetricValues* metrics) {
  if (!result.has_trajectories) return;
  const Trajectories& tr = result.trajectories;
  std::vector<double> y(tr.t.size(), 0.0);
  for (const Eigen::VectorXd& en : tr.e_norm)
    for (std::size_t k = 0; k < y.size() && k < static_cast<std::size_t>(en.size()); ++k)
      y[k] = std::max(y[k], en[static_cast<Eigen::Index>(k)]);
  const DecayFitSummary fit = FitDecay(tr.t, y);
  (*metrics)[MetricKey(MetricId::kDecayRate)] = fit.decay_rate;
  (*metrics)[MetricKey(MetricId::kUltimateBound)] = fit.ultimate_bound;
}

}  // namespace petune::objectives
