// Private to petune::tuning: petune tune's `front` method (tune_front.cpp).
#pragma once

#include "petune/core/model.hpp"
#include "petune/tuning/simulation_problem.hpp"
#include "petune/tuning/spec.hpp"
#include "petune/tuning/tuner.hpp"

namespace petune::tuning::internal {

// Runs `spec` (as given: its budget is the plan) through the Pareto engine
// and returns `s` (its baseline, limits and names set by Tune) completed
// like Tune's own summary: history in tune's fitness (`sp`), the best under
// tune's rule, the stages. Throws InputError when the spec has no
// "metric <= limit" constraint or a non-positive start / limit.
TuneSummary TuneThroughFront(const Problem& problem, const TuningSpec& spec,
                             const TuneOptions& options, const SimulationProblem& sp,
                             TuneSummary s);

}  // namespace petune::tuning::internal
