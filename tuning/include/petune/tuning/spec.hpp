// The tuning spec (docs/tuning.md): free parameters with bounds and scales,
// certified parameterisations, the objective and its constraints, the method
// and its options, the budget, the seed and the scenarios.
//
// ParseTuningSpec validates everything against the problem (follower count,
// metric names) and throws petune::InputError naming the field, e.g.
// "parameters[2].upper: must be greater than lower (0.5)".
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "petune/core/model.hpp"
#include "petune/objectives/metrics.hpp"
#include "petune/search/method_spec.hpp"

namespace petune::tuning {

enum class Scale { kLinear, kLog };

// What a free parameter sets in the design.
enum class ParameterRole {
  kNumber,      // a §5 number parameter (mu1, iota_psi, sigma, ...)
  kTFraction,   // T = θ · T_max(μ, graph)          (eq:10-1), θ ∈ (0, 1)
  kTsFraction,  // 𝒯^i = θ_i · 𝒯_max,i(K_i, L_i)     (eq:16-1 / eq:16-1-2-1)
  // One 𝒯 = θ · min_i 𝒯_max,i for every follower it covers: certified for each
  // (𝒯 ≤ each bound) and one sampling grid for all of them, where per-follower
  // fractions give N incommensurate grids whose merged instants make a large
  // network's simulation N times longer.
  kTsCommonFraction,
  kKPoles,    // K_i from real closed-loop poles of A_i + B_i K_i (n_i values)
  kLPoles,    // L_i from real poles of A_i + L_i C_mi (n_i values)
  kKLqr,      // K_i = LQR(diag(q), I): n_i state weights
  kLKalman,   // L_i = Kalman(diag(w), I): n_i process weights
  kKEntries,  // K_i entries, row-major (m_i n_i values; not Hurwitz by construction)
  kLEntries,  // L_i entries, row-major (n_i ny_i values)
};

struct FreeParameter {
  std::string name;  // as written in the spec ("iota_psi", "K_poles", ...)
  ParameterRole role = ParameterRole::kNumber;
  double lower = 0.0, upper = 1.0;  // in the parameter's own units (poles: < 0)
  Scale scale = Scale::kLinear;     // log: log10 of the value (poles: of −pole)
  // Followers (1-based) with their own variables; empty = one shared value
  // for all followers (or a design-wide parameter such as mu1).
  std::vector<int> followers;
  std::vector<double> initial;  // empty: from the problem's design; 1 or width values
};

// The design quantity `parameter` sets; at most one free parameter of a spec
// sets each: the §5 name of a number ("mu1", "sigma"), "T" / "Ts" for the
// period fractions, "K" for K_poles / K_lqr / K, "L" for L_poles / L_kalman / L.
std::string DesignQuantity(const FreeParameter& parameter);

enum class ConstraintOp { kLessEqual, kGreaterEqual };

struct Constraint {
  std::string metric;
  ConstraintOp op = ConstraintOp::kLessEqual;
  bool baseline = false;  // limit = the starting design's value of the metric
  double limit = 0.0;     // when !baseline (resolved to the baseline value before a run)
  std::string text;       // as written, for reports
};

struct ObjectiveSpec {
  std::vector<std::pair<std::string, double>> weights;  // f = Σ w · metric (minimised)
  // Multi-objective form ("minimize": ["messages", "convergence_time"]): each
  // metric is its own objective (petune pareto); weights is then empty.
  std::vector<std::string> objectives;
  std::size_t ObjectiveCount() const { return objectives.empty() ? 1 : objectives.size(); }
  std::vector<Constraint> constraints;       // g ≤ 0 each, normalised by |limit|
  std::vector<std::string> Metrics() const;  // every metric used
};

struct TuningSpec {
  std::vector<FreeParameter> parameters;
  ObjectiveSpec objective;
  MethodSpec method;
  std::int64_t budget = 500;  // evaluations
  std::uint64_t seed = 1;
  objectives::ScenarioOptions scenarios;
  objectives::MetricsOptions metrics;
  bool require_certified = true;  // an uncertified design is a failed evaluation
  // Wall-clock seconds per evaluation (all its scenarios); a simulation past
  // it stops and the evaluation fails ("evaluation time limit"). 0: none.
  // Depends on the machine's speed and load (a resumed run replays the
  // journalled outcome); simulation.step_limit is the deterministic bound.
  double evaluation_time_limit = 0.0;
  nlohmann::json source;          // the spec as read
  nlohmann::json pareto;          // the "pareto" section as read (petune pareto; null if absent)

  // Metrics that need trajectories (decay_rate, ultimate_bound, ceres residuals).
  bool NeedsTrajectories() const;

  // The invariants of a spec that do not depend on the problem, as
  // ParseTuningSpec checks them in a file: parameters present, each with a
  // name matching its role, finite ordered bounds within its role's domain
  // (period fractions in (0, 1), poles < 0, weights > 0, log scales > 0),
  // sorted followers, initial values within the bounds and one parameter per
  // design quantity; one objective form with known metrics; budget > 0.
  // On failure *error names the field, e.g. "parameters[1].upper: must be
  // greater than lower (0.5)". Tune and RunPareto reject an invalid spec
  // with InputError("spec", *error).
  bool IsValid(std::string* error) const;
};

// Parses and validates a spec for `problem`. Throws InputError naming the field.
TuningSpec ParseTuningSpec(const nlohmann::json& document, const Problem& problem);

// The names a spec may use for free parameters besides the §5 numbers.
const std::vector<std::string>& ParameterisationNames();

}  // namespace petune::tuning
