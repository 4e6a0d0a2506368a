#include "registry.hpp"

#include <array>

namespace petune::tuning::internal {
namespace {

constexpr std::array<MethodEntry, 14> kMethods{{
    {"cobyla", "nlopt", "COBYLA: linear approximations, constraints natively (local)",
     RunNloptMethod},
    {"bobyqa", "nlopt", "BOBYQA: quadratic models (local; AUGLAG for constraints)", RunNloptMethod},
    {"neldermead", "nlopt", "Nelder-Mead simplex (local; AUGLAG for constraints)", RunNloptMethod},
    {"sbplx", "nlopt", "Subplex: Nelder-Mead on subspaces (local; AUGLAG for constraints)",
     RunNloptMethod},
    {"direct_l", "nlopt", "DIRECT-L: deterministic global (AUGLAG for constraints)",
     RunNloptMethod},
    {"crs2", "nlopt", "CRS2-LM: controlled random search (global; AUGLAG for constraints)",
     RunNloptMethod},
    {"isres", "nlopt", "ISRES: evolution strategy, constraints natively (global)", RunNloptMethod},
    {"mlsl", "nlopt", "MLSL: multi-level single linkage with a local solver (global)",
     RunNloptMethod},
    {"random", "random", "uniform random search in batches (the baseline)", RunUniformSearch},
    {"ceres", "ceres", "Ceres least squares on residuals (ISE)", RunCeresMethod},
    {"cmaes", "pagmo", "pagmo2 CMA-ES (global; constraints as penalties)", RunPagmoMethod},
    {"xnes", "pagmo", "pagmo2 exponential natural evolution strategies (penalties)",
     RunPagmoMethod},
    {"sade", "pagmo", "pagmo2 self-adaptive differential evolution (penalties)", RunPagmoMethod},
    {"pso", "pagmo", "pagmo2 particle swarm, generational, batches on the pool (penalties)",
     RunPagmoMethod},
}};

}  // namespace

std::span<const MethodEntry> Methods() { return kMethods; }

const MethodEntry* FindMethod(std::string_view name) {
  for (const MethodEntry& m : kMethods)
    if (m.name == name) return &m;
  return nullptr;
}

}  // namespace petune::tuning::internal
