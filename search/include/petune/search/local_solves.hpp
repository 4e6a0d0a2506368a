// Local solves side by side: each solve runs an NLopt local method on its
// own view of the run's evaluations (e.g. an ε-constraint subproblem of a
// Pareto front point), `parallel` of them at once in lock-step rounds
// evaluated as one batch through the run's EvaluationLog (on the pool), so
// the result is the same on any thread count and replays from a journal.
// The memetic method's chains run on the same rounds
// (search/src/methods/memetic.cpp).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "petune/search/optimizer.hpp"

namespace petune::tuning {

struct LocalSolve {
  Vector start;  // internal coordinates
  // Optional: the run's evaluation of `start`, served instead of
  // evaluating it again.
  const EvaluationRecord* start_record = nullptr;
  // What the solver sees of an evaluation: its objective, then `constraints`
  // values (each <= 0 when satisfied).
  std::function<Vector(const EvaluationRecord&)> view;
  std::size_t constraints = 0;
  std::int64_t budget = 0;  // evaluations of this solve (> 0)
};

struct LocalSolveOptions {
  std::string method = "cobyla";  // a local method (LocalMethodNames())
  double initial_step = 0.05;     // fraction of each range
  std::size_t parallel = 4;       // solves at once (slot s runs solves s, s + parallel, ...)
};

// Runs every solve (fewer when the log's budget ends or a stop is
// requested). Throws InputError for an unknown method; rethrows what an
// evaluation threw.
void RunLocalSolves(EvaluationLog& log, const std::vector<LocalSolve>& solves,
                    const LocalSolveOptions& options);

}  // namespace petune::tuning
