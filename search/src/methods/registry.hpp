// Private to petune::tuning: the registry of tune's search methods. Each
// entry is a name, its family, what it does, and the function that runs it
// on the run's EvaluationLog; one file per family implements them
// (nlopt_methods.cpp, random_search.cpp, ceres_tuning.cpp, pagmo_single.cpp).
// Adding a method: one entry in methods.cpp, its runner in its family's file
// (or a new one), and a case in tests/tuning/test_harness.cpp, which runs
// every registered method on problems with known optima.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "petune/search/optimizer.hpp"

namespace petune::tuning::internal {

struct MethodRun {
  EvaluationLog& log;
  const MethodSpec& method;
  const Vector& x0;
  std::uint64_t seed;
  std::int64_t budget;
  std::int64_t planned_budget;  // OptimizeOptions::planned_budget (never 0 here)
  double constraint_tolerance;  // g <= this holds
};

struct MethodEntry {
  std::string_view name;
  std::string_view family;  // "nlopt", "random", "ceres", "pagmo"
  std::string_view summary;
  // Returns the method's own termination reason; throws InputError for bad
  // options (naming the field).
  std::string (*run)(MethodRun& run);
};

std::span<const MethodEntry> Methods();
const MethodEntry* FindMethod(std::string_view name);

// The families' runners.
std::string RunNloptMethod(MethodRun& run);    // nlopt_methods.cpp
std::string RunUniformSearch(MethodRun& run);  // random_search.cpp
std::string RunCeresMethod(MethodRun& run);    // ceres_tuning.cpp
std::string RunPagmoMethod(MethodRun& run);    // pagmo_single.cpp
// NLopt's local algorithms by name (mlsl's and the ε-sweep's subsidiaries).
bool IsNloptLocal(std::string_view name);

}  // namespace petune::tuning::internal
