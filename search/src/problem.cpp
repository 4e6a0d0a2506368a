// The generic problem interface's defaults and the feasibility rule of
// every search (petune/search/problem.hpp).
#include "petune/search/problem.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace petune::tuning {

using objectives::EvaluationStatus;

EvaluationDetail TuningProblem::Evaluate(const Vector& x) const {
  EvaluationDetail d;
  d.fitness = fitness(x);
  d.evaluation.status = EvaluationStatus::kOk;
  for (std::size_t k = 0; k < d.fitness.size(); ++k) {
    std::string name = "f";
    name += std::to_string(k);
    d.evaluation.metrics[name] = d.fitness[k];
  }
  return d;
}

bool Feasible(EvaluationStatus status, const Vector& fitness, std::size_t nobj, double tolerance) {
  if (status != EvaluationStatus::kOk || fitness.size() < nobj) return false;
  for (std::size_t k = 0; k < nobj; ++k)
    if (!std::isfinite(fitness[k])) return false;
  for (std::size_t k = nobj; k < fitness.size(); ++k)
    if (!(fitness[k] <= tolerance)) return false;
  return true;
}

bool BetterEvaluation(const EvaluationDetail& a, const EvaluationDetail& b, std::size_t nobj,
                      double tolerance) {
  const bool fa = Feasible(a, nobj, tolerance), fb = Feasible(b, nobj, tolerance);
  if (fa != fb) return fa;
  if (fa) return a.fitness[0] < b.fitness[0];
  const bool oka = a.evaluation.status == EvaluationStatus::kOk;
  const bool okb = b.evaluation.status == EvaluationStatus::kOk;
  if (oka != okb) return oka;
  const double va = ConstraintViolation(a.fitness, nobj);
  const double vb = ConstraintViolation(b.fitness, nobj);
  if (va != vb) return va < vb;
  return a.fitness[0] < b.fitness[0];
}

double ConstraintViolation(const Vector& fitness, std::size_t nobj) {
  double v = 0.0;
  for (std::size_t k = nobj; k < fitness.size(); ++k) v += std::max(0.0, fitness[k]);
  return v;
}

}  // namespace petune::tuning
