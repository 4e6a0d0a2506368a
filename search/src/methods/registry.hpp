// Private to petune::tuning: the registry of tune's search methods, the one
// table of them. Each entry is a name, its family, what it does, the function
// that runs it on the run's EvaluationLog and what its family needs (NLopt's
// algorithm, pagmo's algorithm), so the family files (nlopt.cpp, random.cpp,
// ceres.cpp, pagmo.cpp) read the entry instead of mapping names again.
// Adding a method: one entry in registry.cpp, its runner in its family's
// file (or a new one), and a case in tests/search/test_harness.cpp, which
// runs every registered method on problems with known optima.
#pragma once

#include <nlopt.h>

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "petune/search/optimizer.hpp"

namespace petune::tuning::internal {

struct MethodEntry;

struct MethodRun {
  const MethodEntry& entry;  // the registry's entry of method.name
  EvaluationLog& log;
  const MethodSpec& method;
  const Vector& x0;
  std::uint64_t seed;
  std::int64_t budget;
  std::int64_t planned_budget;  // OptimizeOptions::planned_budget (never 0 here)
  double constraint_tolerance;  // g <= this holds
};

// kTuning: run by petune::tuning::Tune itself (the Pareto engine), not by
// Optimize.
enum class MethodFamily { kNlopt, kRandom, kCeres, kPagmo, kMemetic, kTuning };

// What an NLopt method is to NLopt.
struct NloptTraits {
  nlopt_algorithm algorithm = NLOPT_NUM_ALGORITHMS;
  bool constraints = false;  // inequality constraints natively (else AUGLAG around it)
  bool local = false;        // a local solver: mlsl's subsidiary, pareto's epsilon_method
};

// pagmo2's single-objective algorithms (pagmo.cpp builds them).
enum class PagmoAlgorithm { kNone, kCmaes, kXnes, kSade, kPso };

struct MethodEntry {
  std::string_view name;
  MethodFamily family;
  std::string_view summary;
  // Returns the method's own termination reason; throws InputError for bad
  // options (naming the field).
  std::string (*run)(MethodRun& run);
  NloptTraits nlopt = {};                        // family kNlopt
  PagmoAlgorithm pagmo = PagmoAlgorithm::kNone;  // family kPagmo
};

std::span<const MethodEntry> Methods();
const MethodEntry* FindMethod(std::string_view name);

// The families' runners.
std::string RunNloptMethod(MethodRun& run);    // nlopt.cpp
std::string RunUniformSearch(MethodRun& run);  // random.cpp
std::string RunCeresMethod(MethodRun& run);    // ceres.cpp
std::string RunPagmoMethod(MethodRun& run);    // pagmo.cpp
std::string RunMemeticMethod(MethodRun& run);  // memetic.cpp
std::string RunTuningMethod(MethodRun& run);   // registry.cpp: throws (Tune runs it)
// NLopt's local methods by name (mlsl's and the ε-sweep's subsidiaries).
bool IsNloptLocal(std::string_view name);

}  // namespace petune::tuning::internal
