// A search method by name and its options: a tuning spec's "method"
// section (petune tune; the local solves of petune pareto).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace petune::tuning {

// A search method and its options (a tuning spec's "method" section).
struct MethodSpec {
  // A name of the method registry (MethodNames(): NLopt's, "random",
  // "ceres", pagmo2's; search/src/methods/registry.cpp).
  std::string name = "cobyla";
  std::string local = "bobyqa";  // mlsl's local solver and auglag's subsidiary choice
  bool local_given = false;      // "local" was in the spec (memetic's default is sbplx)
  double initial_step = 0.1;     // local methods: fraction of each variable's range
  double xtol_rel = 1e-8;        // NLopt stopping tolerance on x (relative)
  double ftol_rel = 0.0;         // NLopt stopping tolerance on f (0: off)
  int population = 0;            // crs2 / isres / mlsl population (0: NLopt's default)
  int local_budget = 0;          // evaluations per local solve (mlsl, auglag); 0: budget / 10
  int batch = 0;                 // random: points per batch (0: 8 x threads, at least 16)
  bool start_at_initial = true;  // random: evaluate the initial point first
  // ceres: the least-squares objective, "ise" (residuals ‖e(t)‖ √dt over time).
  std::string residuals = "ise";
  // memetic: local solves side by side, one point each per batch (0: 4),
  // and the evaluations of one chain between restarts (0: planned budget /
  // chains / 4).
  int chains = 0;
  int segment = 0;
  // memetic: > 0 minimises objective + penalty × constraint violation (the
  // normalised constraints) in each local solve instead of AUGLAG's.
  double penalty = 0.0;
  // front: keys of the Pareto run it drives (docs/tuning.md, "front"), over
  // its defaults, e.g. {"refine_rounds": 4}; null: the defaults.
  nlohmann::json pareto;
};

// Parses a spec's "method" section (a name or an object). Throws InputError
// naming the field.
MethodSpec ParseMethodSpec(nlohmann::json section);

}  // namespace petune::tuning
