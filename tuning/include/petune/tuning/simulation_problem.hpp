// The simulation-based tuning problem (petune::tuning): a TuningProblem
// (petune/search/problem.hpp) whose fitness simulates the decoded design.
#pragma once

#include <atomic>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "petune/core/model.hpp"
#include "petune/objectives/design_quantities.hpp"
#include "petune/objectives/metrics.hpp"
#include "petune/search/problem.hpp"
#include "petune/tuning/space.hpp"
#include "petune/tuning/spec.hpp"

namespace petune::tuning {

// The region a search cares about (petune pareto's reference box): a design
// with more than `message_limit` messages or a convergence time above
// `convergence_deadline` in any scenario, or any objective above its entry of
// `objective_limits`, is out of scope (status kOutOfScope, never feasible).
// With `prune`, its simulation stops as soon as that is certain. Evaluate
// gives an out-of-scope design the fitness that what is known at the exit
// implies (PlaceOutOfScope), the same pruned or not, so pruning changes no
// search and no front, whatever method reads the fitness.
struct SearchScope {
  double message_limit = std::numeric_limits<double>::infinity();
  double convergence_deadline = std::numeric_limits<double>::infinity();
  std::vector<double> objective_limits;  // per objective; empty or +inf: none
  bool prune = true;
};

// The simulation-based problem of a tuning spec: x -> design (ParameterSpace)
// -> scenarios -> simulations -> metrics -> weighted objective + constraints.
class SimulationProblem final : public TuningProblem {
 public:
  // `baseline` holds the starting design's metrics for constraints written
  // "metric <= baseline" (EvaluateBaseline computes them).
  SimulationProblem(const Problem& base, const TuningSpec& spec,
                    const objectives::MetricValues& baseline, SearchScope scope = {});

  Vector fitness(const Vector& x) const override { return Evaluate(x).fitness; }
  std::pair<Vector, Vector> get_bounds() const override;
  std::size_t get_nobj() const override { return spec_.objective.ObjectiveCount(); }
  std::size_t get_nic() const override { return limits_.size(); }
  std::string get_name() const override { return "petune simulation problem"; }
  bool has_residuals() const override { return residual_count_ > 0; }
  std::size_t residual_count() const override { return residual_count_; }
  EvaluationDetail Evaluate(const Vector& x) const override;
  std::vector<std::vector<std::size_t>> coordinate_groups() const override {
    return space_.CoordinateGroups();
  }

  // The design that Evaluate(x) simulates: Decode(x), except the initial
  // point, which is the starting design itself.
  Problem DesignAt(const Vector& x) const;
  // The metrics of one explicit problem (the same pipeline as Evaluate).
  objectives::Evaluation EvaluateProblem(const Problem& problem, Vector* residuals = nullptr) const;
  // The fitness of an evaluation (objective(s), normalised constraints),
  // undefined metrics replaced by their penalties (objectives::ObjectiveValue).
  Vector Fitness(const objectives::Evaluation& evaluation) const;
  // One metric as the search sees it (objectives::ObjectiveValue).
  double Metric(const objectives::Evaluation& evaluation, const std::string& name) const;

  const ParameterSpace& space() const { return space_; }
  const TuningSpec& spec() const { return spec_; }
  // The resolved constraint limits (baseline substituted).
  const std::vector<double>& limits() const { return limits_; }
  const SearchScope& scope() const { return scope_; }
  // Cancellation inside every simulation (RunOptions::cancel): once *flag is
  // true a running evaluation throws petune::Cancelled (it is no
  // evaluation; the EvaluationLog drops its batch and stops).
  void set_cancel(const std::atomic<bool>* flag) { cancel_ = flag; }

 private:
  void MarkOutOfScope(objectives::Evaluation& e, double horizon) const;
  // The bounded design quantities of `problem` into *metrics (by key).
  void AddDesignQuantities(const Problem& problem, objectives::MetricValues* metrics) const;
  // An out-of-scope design that left during its simulation is placed outside
  // the scope's box where what is known at the exit puts it (the search can
  // approach the box from outside): messages so far extrapolated to the
  // horizon; the convergence time it had reached, or the exit time scaled up
  // by how far the error was above tol; any other objective
  // limit + max(|limit|, 1) · (1 − t_exit / horizon). Constraints: 0 (they
  // were known only up to the stop; the status makes it infeasible).
  void PlaceOutOfScope(EvaluationDetail& d) const;
  SearchScope scope_;
  Vector initial_;           // space_.Initial()
  bool start_exact_ = true;  // Decode(initial_) is the base design
  ParameterSpace space_;
  TuningSpec spec_;
  std::vector<double> limits_;
  // The constraints on design quantities (T, Ts, K_norm, ...): their
  // index, row and metric key, evaluated from each decoded design.
  struct QuantityConstraint {
    std::size_t constraint;
    objectives::DesignQuantityName quantity;
    std::string key;
  };
  std::vector<QuantityConstraint> quantities_;
  bool trajectories_ = false;
  const std::atomic<bool>* cancel_ = nullptr;
  std::size_t residual_count_ = 0;
};

// The metrics of the base problem's own design (no decoding), for baselines
// and reports. Once *cancel (when given) is true the simulation stops and
// petune::Cancelled is thrown, as in a run's other evaluations.
objectives::Evaluation EvaluateBaseline(const Problem& problem, const TuningSpec& spec,
                                        const std::atomic<bool>* cancel = nullptr);

}  // namespace petune::tuning
