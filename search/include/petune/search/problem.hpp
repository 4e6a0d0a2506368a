// petune::search — the generic half of the tuning wing (docs/design.md §4).
// One problem interface for every optimiser, pagmo-style: fitness(x) returns
// the objectives followed by the inequality constraints (each ≤ 0 when
// satisfied), bounds() the box. Implementations must be thread-safe
// (fitness is const and called from many threads at once).
#pragma once

#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "petune/objectives/metrics.hpp"

namespace petune::tuning {

using Vector = std::vector<double>;

// Everything one evaluation produces (what the journal stores).
struct EvaluationDetail {
  Vector fitness;                     // nobj objectives, then nic constraints
  Vector residuals;                   // least-squares problems only
  objectives::Evaluation evaluation;  // status, reason, metrics
  nlohmann::json parameters;          // the decoded design (problem file "design" section)
  double wall_time = 0.0;             // s (filled by BatchEvaluator)
};

// One evaluation of a run, as the optimisers return it and the journal
// stores it (search/journal.hpp, not installed).
struct EvaluationRecord {
  std::int64_t index = 0;  // 0-based, in the order the method asked
  Vector x;                // internal coordinates
  EvaluationDetail detail;
  std::uint64_t seed = 0;  // the run's seed (scenarios and stochastic methods)
  double wall_time = 0.0;  // s spent in this evaluation
};

class TuningProblem {
 public:
  virtual ~TuningProblem() = default;
  virtual Vector fitness(const Vector& x) const = 0;
  virtual std::pair<Vector, Vector> get_bounds() const = 0;
  virtual std::size_t get_nobj() const { return 1; }
  virtual std::size_t get_nic() const { return 0; }  // inequality constraints (≤ 0)
  virtual std::size_t get_nec() const { return 0; }  // equality constraints (not used yet)
  virtual std::string get_name() const { return "problem"; }
  // Least-squares form (Ceres): ½‖r(x)‖² is fitness[0].
  virtual bool has_residuals() const { return false; }
  virtual std::size_t residual_count() const { return 0; }
  // Groups of coordinates that are worth moving together (e.g. one
  // parameter over every follower, one follower's thresholds): the memetic
  // method's restarts move along them. Empty: none known.
  virtual std::vector<std::vector<std::size_t>> coordinate_groups() const { return {}; }
  // The full evaluation; the default wraps fitness().
  virtual EvaluationDetail Evaluate(const Vector& x) const;
};

// The total violation Σ max(0, g_k) of the constraints after the nobj
// objectives of a fitness vector (0 when every one holds).
double ConstraintViolation(const Vector& fitness, std::size_t nobj);

// The one feasibility rule of every search (tune's best, pareto's front):
// the evaluation succeeded (status ok: certified, converged, no failure; a
// failure's metrics are placeholders), its objectives are finite and every
// constraint g_k <= tolerance.
bool Feasible(objectives::EvaluationStatus status, const Vector& fitness, std::size_t nobj,
              double tolerance);
inline bool Feasible(const EvaluationDetail& d, std::size_t nobj, double tolerance) {
  return Feasible(d.evaluation.status, d.fitness, nobj, tolerance);
}

// The one order of tune's best: feasible before infeasible, then the first
// objective; among infeasible ones, succeeded before failed, then the
// constraint violation, then the first objective.
bool BetterEvaluation(const EvaluationDetail& a, const EvaluationDetail& b, std::size_t nobj,
                      double tolerance);

}  // namespace petune::tuning
