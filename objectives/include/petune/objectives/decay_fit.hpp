// The decay fit of an error trajectory (Ceres Solver; without it, every
// function here throws the unavailable InputError of core/internal/unavailable.hpp).
//
// DecayFit: ‖e(t)‖ ≈ a e^{−λ t} + b fitted to an error trajectory (max_i ‖e_i‖
// on the simulator's grid): λ is the observed exponential decay rate and b
// the observed ultimate bound, comparable with the theory's φ_i8 (eq:phi8)
// when PETM-C is on.
#pragma once

#include <string>
#include <vector>

#include "petune/core/simulator.hpp"
#include "petune/objectives/metrics.hpp"

namespace petune::objectives {

struct DecayFitOptions {
  double t_start = 0.0;      // fit only samples with t >= t_start
  int max_iterations = 100;  // Levenberg–Marquardt iterations
  bool IsValid(std::string* error) const;
};

struct DecayFitSummary {
  std::string status = "not run";  // "converged", "no convergence", "too few samples"
  double amplitude = 0.0;          // a
  double decay_rate = 0.0;         // λ (1/s)
  double ultimate_bound = 0.0;     // b
  double cost = 0.0;               // ½ Σ residual²
  int iterations = 0;
  std::string BriefReport() const;
};

DecayFitSummary FitDecay(const std::vector<double>& t, const std::vector<double>& error,
                         const DecayFitOptions& options = {});

// Decay fit of max_i ‖e_i(t)‖ added as the metrics decay_rate (λ) and
// ultimate_bound (b); nothing without trajectories.
void AddDecayMetrics(const SimulationResult& result, MetricValues* metrics);

}  // namespace petune::objectives
