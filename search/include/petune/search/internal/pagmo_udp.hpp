// Shared by petune::search and petune::tuning, not installed: the one pagmo2
// user-defined problem (UDP) that
// tune's pagmo methods and pareto's algorithms share. Every fitness call goes
// through the run's EvaluationLog (budget, stop, journal, replay), batches
// through the BatchEvaluator's thread pool. A UDP may search a reduced
// space (the tied stage, TiedMap) whose points it expands before evaluating.
#pragma once

#include <algorithm>
#include <cmath>
#include <pagmo/problem.hpp>
#include <pagmo/threading.hpp>
#include <pagmo/types.hpp>
#include <string>
#include <utility>
#include <vector>

#include "petune/search/optimizer.hpp"
#include "petune/search/problem.hpp"

namespace petune::tuning::internal {

// A reduced form of a search space: reduced variable k sets every full-space
// variable of `source[k]` (petune::tuning::internal::TieFollowers builds the
// tied space of petune pareto's first stage). `lower` and `upper` bound the
// reduced variables.
class TiedMap {
 public:
  TiedMap(std::size_t full_dimension, std::vector<std::vector<std::size_t>> source, Vector lower,
          Vector upper)
      : full_dim_(full_dimension),
        source_(std::move(source)),
        lower_(std::move(lower)),
        upper_(std::move(upper)) {}
  std::size_t tied_dimension() const { return source_.size(); }
  std::size_t full_dimension() const { return full_dim_; }
  bool reduces() const { return source_.size() < full_dim_; }
  Vector Expand(const Vector& tied) const;
  // The mean over the followers of each tied variable (exact for a design
  // whose followers share their values).
  Vector Project(const Vector& full) const;
  const Vector& lower() const { return lower_; }
  const Vector& upper() const { return upper_; }

 private:
  std::size_t full_dim_ = 0;
  std::vector<std::vector<std::size_t>> source_;
  Vector lower_, upper_;
};

// What the pagmo algorithms see of an evaluation (minimised objectives).
struct FitnessRule {
  std::size_t nobj = 1;
  double failure = 1e9;    // cap of every objective
  double tolerance = 0.0;  // spec constraints g <= tolerance hold
  // Each objective: the fitness (capped at `failure`) plus failure × the
  // normalised constraint violation when a constraint fails (pagmo's
  // algorithms here take none). Out-of-scope designs already carry their
  // placement in the fitness (SimulationProblem::PlaceOutOfScope).

  Vector Objectives(const EvaluationRecord* r) const;
};

struct LogUdp {
  EvaluationLog* log = nullptr;
  FitnessRule rule;
  Vector lower, upper;            // of the searched space
  const TiedMap* tied = nullptr;  // non-null: the searched space is the tied one

  Vector ToFull(const Vector& x) const { return tied == nullptr ? x : tied->Expand(x); }
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    const std::vector<const EvaluationRecord*> r = log->Evaluate({ToFull(x)});
    return rule.Objectives(r.empty() ? nullptr : r[0]);
  }
  pagmo::vector_double batch_fitness(const pagmo::vector_double& dvs) const;
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {lower, upper};
  }
  pagmo::vector_double::size_type get_nobj() const { return rule.nobj; }
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::none; }
  std::string get_name() const { return "petune problem"; }
};

}  // namespace petune::tuning::internal
