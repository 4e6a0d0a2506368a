// What the optional backends provide when they are off (PETUNE_WITH_CERES,
// PETUNE_WITH_PAGMO; Ipopt: design.cpp, pagmo's Pareto algorithms:
// pareto_pagmo.cpp): each throws an InputError naming the method or metric
// and the option, so a build without a backend still lists every method.
#include <string>

#include "methods.hpp"
#include "petune/core/errors.hpp"
#include "petune/tuning/ceres_fit.hpp"
#include "petune/tuning/problem.hpp"

namespace petune::tuning {
#if !PETUNE_WITH_CERES || !PETUNE_WITH_PAGMO
namespace {

[[noreturn]] void Unavailable(const std::string& path, const std::string& what, const char* backend,
                              const char* option) {
  throw InputError(path, what + " needs " + backend + ": petune was built with " + option + "=OFF");
}

}  // namespace
#endif

#if !PETUNE_WITH_CERES
bool DecayFitOptions::IsValid(std::string*) const { return true; }
std::string DecayFitSummary::BriefReport() const { return status; }
DecayFitSummary FitDecay(const std::vector<double>&, const std::vector<double>&,
                         const DecayFitOptions&) {
  Unavailable("", "the decay fit", "Ceres", "PETUNE_WITH_CERES");
}
void AddDecayMetrics(const SimulationResult& result, objectives::MetricValues*) {
  if (!result.has_trajectories) return;
  Unavailable("objective", "the metrics decay_rate and ultimate_bound", "Ceres",
              "PETUNE_WITH_CERES");
}
namespace internal {
std::string RunCeresMethod(MethodRun&) {
  Unavailable("method.name", "the method \"ceres\"", "Ceres", "PETUNE_WITH_CERES");
}
}  // namespace internal
#endif

#if !PETUNE_WITH_PAGMO
namespace internal {
std::string RunPagmoMethod(MethodRun& run) {
  Unavailable("method.name", "the method \"" + run.method.name + "\"", "pagmo2",
              "PETUNE_WITH_PAGMO");
}
}  // namespace internal
#endif

}  // namespace petune::tuning
