// The decay fit without Ceres (PETUNE_WITH_CERES=OFF): the unavailable
// answer (core/internal/unavailable.hpp); the metrics decay_rate and ultimate_bound
// fail only when a run asks for them.
#include <string>
#include <vector>

#include "petune/core/internal/unavailable.hpp"
#include "petune/objectives/decay_fit.hpp"

namespace petune::objectives {

bool DecayFitOptions::IsValid(std::string*) const { return true; }
std::string DecayFitSummary::BriefReport() const { return status; }
DecayFitSummary FitDecay(const std::vector<double>&, const std::vector<double>&,
                         const DecayFitOptions&) {
  ThrowUnavailable("", "the decay fit", "Ceres", "PETUNE_WITH_CERES");
}
void AddDecayMetrics(const SimulationResult& result, MetricValues*) {
  if (!result.has_trajectories) return;
  ThrowUnavailable("objective", "the metrics decay_rate and ultimate_bound", "Ceres",
                   "PETUNE_WITH_CERES");
}

}  // namespace petune::objectives
