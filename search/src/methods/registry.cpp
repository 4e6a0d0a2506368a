#include "registry.hpp"

#include <array>
#include <string>

#include "petune/core/errors.hpp"

namespace petune::tuning::internal {
namespace {

constexpr MethodFamily kNlopt = MethodFamily::kNlopt;
constexpr MethodFamily kPagmo = MethodFamily::kPagmo;

// The one table of tune's methods (registry.hpp).
constexpr std::array<MethodEntry, 16> kMethods{{
    {"cobyla",
     kNlopt,
     "COBYLA: linear approximations, constraints natively (local)",
     RunNloptMethod,
     {NLOPT_LN_COBYLA, true, true}},
    {"bobyqa",
     kNlopt,
     "BOBYQA: quadratic models (local; AUGLAG for constraints)",
     RunNloptMethod,
     {NLOPT_LN_BOBYQA, false, true}},
    {"neldermead",
     kNlopt,
     "Nelder-Mead simplex (local; AUGLAG for constraints)",
     RunNloptMethod,
     {NLOPT_LN_NELDERMEAD, false, true}},
    {"sbplx",
     kNlopt,
     "Subplex: Nelder-Mead on subspaces (local; AUGLAG for constraints)",
     RunNloptMethod,
     {NLOPT_LN_SBPLX, false, true}},
    {"direct_l",
     kNlopt,
     "DIRECT-L: deterministic global (AUGLAG for constraints)",
     RunNloptMethod,
     {NLOPT_GN_DIRECT_L, false, false}},
    {"crs2",
     kNlopt,
     "CRS2-LM: controlled random search (global; AUGLAG for constraints)",
     RunNloptMethod,
     {NLOPT_GN_CRS2_LM, false, false}},
    {"isres",
     kNlopt,
     "ISRES: evolution strategy, constraints natively (global)",
     RunNloptMethod,
     {NLOPT_GN_ISRES, true, false}},
    {"mlsl",
     kNlopt,
     "MLSL: multi-level single linkage with a local solver (global)",
     RunNloptMethod,
     {NLOPT_G_MLSL_LDS, false, false}},
    {"memetic", MethodFamily::kMemetic,
     "parallel local solves (Subplex) restarted along coordinate groups, in batches (global)",
     RunMemeticMethod},
    {"front", MethodFamily::kTuning,
     "the Pareto engine on (objective, constrained metric), then local solves at the "
     "constraint (global, both cores; petune tune only)",
     RunTuningMethod},
    {"random", MethodFamily::kRandom, "uniform random search in batches (the baseline)",
     RunUniformSearch},
    {"ceres", MethodFamily::kCeres, "Ceres least squares on residuals (ISE)", RunCeresMethod},
    {"cmaes",
     kPagmo,
     "pagmo2 CMA-ES (global; constraints as penalties)",
     RunPagmoMethod,
     {},
     PagmoAlgorithm::kCmaes},
    {"xnes",
     kPagmo,
     "pagmo2 exponential natural evolution strategies (penalties)",
     RunPagmoMethod,
     {},
     PagmoAlgorithm::kXnes},
    {"sade",
     kPagmo,
     "pagmo2 self-adaptive differential evolution (penalties)",
     RunPagmoMethod,
     {},
     PagmoAlgorithm::kSade},
    {"pso",
     kPagmo,
     "pagmo2 particle swarm, generational, batches on the pool (penalties)",
     RunPagmoMethod,
     {},
     PagmoAlgorithm::kPso},
}};

}  // namespace

std::string RunTuningMethod(MethodRun& run) {
  throw InputError("method.name", "'" + std::string(run.entry.name) +
                                      "' runs in petune tune (petune::tuning::Tune), which "
                                      "drives the Pareto engine; Optimize cannot run it");
}

std::span<const MethodEntry> Methods() { return kMethods; }

const MethodEntry* FindMethod(std::string_view name) {
  for (const MethodEntry& m : kMethods)
    if (m.name == name) return &m;
  return nullptr;
}

bool IsNloptLocal(std::string_view name) {
  const MethodEntry* m = FindMethod(name);
  return m != nullptr && m->family == MethodFamily::kNlopt && m->nlopt.local;
}

}  // namespace petune::tuning::internal
