// Least-squares tuning with Ceres: the residuals of a TuningProblem (ISE-type
// tracking residuals over time) minimised by Levenberg–Marquardt with
// central-difference Jacobians. The 2n perturbed points of one Jacobian are
// one batch, so they run in parallel on the thread pool.
#include <ceres/ceres.h>

#include <algorithm>

#include "registry.hpp"
#include "petune/core/errors.hpp"
#include "petune/search/optimizer.hpp"

namespace petune::tuning {
namespace {

class BatchResidual final : public ceres::CostFunction {
 public:
  BatchResidual(EvaluationLog& log, Vector lb, Vector ub, double step)
      : log_(log), lb_(std::move(lb)), ub_(std::move(ub)), step_(step) {
    set_num_residuals(static_cast<int>(log.problem().residual_count()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(lb_.size()));
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const std::size_t n = lb_.size();
    const Vector x(parameters[0], parameters[0] + n);
    std::vector<Vector> xs = {x};
    std::vector<double> h(n, 0.0);
    const bool jac = jacobians != nullptr && jacobians[0] != nullptr;
    if (jac) {
      for (std::size_t k = 0; k < n; ++k) {
        h[k] = step_ * (ub_[k] - lb_[k]);
        Vector xp = x, xm = x;
        xp[k] = std::min(x[k] + h[k], ub_[k]);
        xm[k] = std::max(x[k] - h[k], lb_[k]);
        xs.push_back(std::move(xp));
        xs.push_back(std::move(xm));
      }
    }
    const std::vector<const EvaluationRecord*> r = log_.Evaluate(xs);
    if (r.size() < xs.size()) return false;  // out of budget / stopped
    const std::size_t m = static_cast<std::size_t>(num_residuals());
    std::copy(r[0]->detail.residuals.begin(), r[0]->detail.residuals.begin() + m, residuals);
    if (jac) {
      for (std::size_t k = 0; k < n; ++k) {
        const double dx = xs[1 + 2 * k][k] - xs[2 + 2 * k][k];
        for (std::size_t i = 0; i < m; ++i)
          jacobians[0][i * n + k] =
              dx > 0 ? (r[1 + 2 * k]->detail.residuals[i] - r[2 + 2 * k]->detail.residuals[i]) / dx
                     : 0.0;
      }
    }
    return true;
  }

 private:
  EvaluationLog& log_;
  Vector lb_, ub_;
  double step_;
};

class StopWhenExhausted final : public ceres::IterationCallback {
 public:
  explicit StopWhenExhausted(const EvaluationLog& log) : log_(log) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return log_.Exhausted() ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  const EvaluationLog& log_;
};

}  // namespace

Vector RunCeres(EvaluationLog& log, const MethodSpec& method, const Vector& x0,
                std::string* message);

namespace internal {

std::string RunCeresMethod(MethodRun& run) {
  if (!run.log.problem().has_residuals())
    throw InputError("method.name", "ceres needs a least-squares problem (residuals)");
  std::string message;
  RunCeres(run.log, run.method, run.x0, &message);
  return message;
}

}  // namespace internal

Vector RunCeres(EvaluationLog& log, const MethodSpec& method, const Vector& x0,
                std::string* message) {
  const auto [lb, ub] = log.problem().get_bounds();
  Vector x = x0;
  ceres::Problem problem;
  // Steps well above the simulator's event-induced roughness.
  problem.AddResidualBlock(new BatchResidual(log, lb, ub, 0.1 * method.initial_step), nullptr,
                           x.data());
  for (std::size_t k = 0; k < x.size(); ++k) {
    problem.SetParameterLowerBound(x.data(), static_cast<int>(k), lb[k]);
    problem.SetParameterUpperBound(x.data(), static_cast<int>(k), ub[k]);
  }
  ceres::Solver::Options options;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  options.max_num_iterations = 1000;
  options.num_threads = 1;
  options.function_tolerance = std::max(method.ftol_rel, 1e-10);
  options.parameter_tolerance = std::max(method.xtol_rel, 1e-12);
  StopWhenExhausted stop(log);
  options.callbacks.push_back(&stop);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  *message = summary.message;
  return x;
}

}  // namespace petune::tuning
