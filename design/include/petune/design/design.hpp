// `petune design`: a design from the theory alone, no simulation (Ipopt).
//
// Maximises the guaranteed minimum inter-event times — T_max(μ) of eq:10-1
// and every 𝒯_max,i of eq:16-1 (and eq:16-1-2-1 with PETM-C) — over
// μ = μ1 = μ2, the real closed-loop poles of A_i + B_i K_i and of
// A_i + L_i C_mi, subject to a required closed-loop decay rate α:
//   every pole ≤ −α (box bounds) and μ · min Re λ(H) ≥ α (the distributed
//   observer's rate, a nonlinear constraint with an exact Jacobian).
// The objective is w_T log T_max + Σ_i log 𝒯_max,i (and log of the actuator
// bound with PETM-C); d log T_max / d log μ = −1 exactly, the period bounds'
// gradients by central differences (SLICOT Lyapunov solves and Lambert W
// have no automatic derivatives here). The result sets T = θ T_max and
// 𝒯^i = θ 𝒯_max,i: certified, and a valid starting point for `petune tune`.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "petune/core/model.hpp"

namespace petune::design {

struct DesignOptions {
  double decay_rate = 0.5;       // α (1/s): required closed-loop decay rate, > 0
  double pole_limit = 20.0;      // poles ≥ −pole_limit (keeps the gains bounded), > α
  double mu_max = 50.0;          // upper bound of μ
  double period_fraction = 0.5;  // θ: T = θ T_max, 𝒯^i = θ 𝒯_max,i, in (0, 1)
  double weight_T = 1.0;         // w_T, weight of log T_max against the sensor bounds
  int max_iterations = 200;      // Ipopt iterations
  double tolerance = 1e-8;       // Ipopt tol

  bool IsValid(std::string* error) const;
};

// Parses a design spec ({"decay_rate": .., "pole_limit": .., ...}); unknown
// keys and bad values are InputError naming the field.
DesignOptions ParseDesignSpec(const nlohmann::json& document);

// One simulation's messages and convergence time, as `petune simulate
// --json` reports them (its "metrics": integer messages, convergence_time
// null when not converged), or why there is none.
struct SimulationOutcome {
  std::string not_simulated = "not simulated";  // why; "" when simulated
  nlohmann::json messages = nullptr, convergence_time = nullptr;
  std::string status;  // the run's status ("completed", "diverged", ...)
  // What `petune simulate` of the problem warns of, in its order (as
  // objectives::DesignWarnings: the RK4 step, the theory's warnings,
  // thresholds below round-off); empty when none or not simulated.
  std::vector<std::string> warnings;
  // "messages 173, convergence_time 4.58246 s" (the house style of `petune
  // tune`'s start/best line), or the reason it was not simulated.
  std::string Describe() const;
};

struct DesignSummary {
  std::string status = "not run";  // Ipopt's return status, e.g. "Solve_Succeeded"
  bool success = false;
  // Why the design failed (empty on success), in the user's terms: what
  // could not be evaluated or certified, or where Ipopt stopped.
  std::string reason;
  int iterations = 0;
  double objective = 0.0;  // w_T log T_max + Σ log 𝒯_max,i at the solution
  double mu = 0.0;
  double T_max = 0.0, T_max_start = 0.0;
  std::vector<double> Ts_max, Ts_max_start;  // per follower
  // Per follower, the real poles placed: eig(A_i + B_i K_i), eig(A_i + L_i C_mi).
  std::vector<std::vector<double>> K_poles, L_poles;
  Problem problem;  // the designed problem (complete)
  // What the design does to communication and convergence (it optimises
  // neither): SimulateStartAndDesign's runs of the start and of `problem`.
  SimulationOutcome start_run, run;
  std::string BriefReport() const;
};

// Throws InputError for bad options or a problem whose assumptions fail.
// The problem may lack K_i / L_i (io::ParseOptions::allow_missing_gains):
// the design sets them all, starting from the middle of the pole box.
DesignSummary DesignFromTheory(const Problem& problem, const DesignOptions& options);

// Simulates, after a successful design, the starting problem (unless it
// lacks gains: "no gains (not simulated)") and the designed one, once each,
// into summary->start_run and run. A run that cannot be made (e.g. over the
// work limit) is "not simulated: <why>", not an error; nothing is simulated
// for a failed design.
void SimulateStartAndDesign(const Problem& start, DesignSummary* summary);

// The object `petune design --json` prints (and petune.design() returns):
// status, success, reason, iterations, mu, T_max, T_max_start, Ts_max,
// Ts_max_start, T, K_poles, L_poles (per follower, the poles placed),
// messages, convergence_time, messages_start, convergence_time_start (the
// runs; null when not simulated), not_simulated ({"start", "designed"}: why,
// for each run not made) and the designed "problem" (a complete problem
// file).
nlohmann::json DesignToJson(const DesignSummary& summary);

}  // namespace petune::design
