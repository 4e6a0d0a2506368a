// Quantities of a design that need no simulation: the periods, the gains'
// norms and the closed-loop poles, which embedded users bound (a sample
// rate the hardware keeps, an actuator's gain, a bandwidth). A tuning spec
// constrains them like metrics: "T >= 0.005", "K_norm <= 20",
// "K_abscissa.2 <= -0.5" (issue 27, item 5). One table holds them: the
// spec's parser and its messages (tuning/src/spec.cpp), the evaluation
// (computed from each decoded design, tuning/src/simulation_problem.cpp),
// their units (units.cpp) and docs/tuning.md's list (checked by
// tests/tuning/test_spec.cpp) read it.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "petune/core/model.hpp"

namespace petune::objectives {

struct DesignQuantityDefinition {
  std::string_view name;      // "T", "Ts", "K_norm", ...
  std::string_view unit;      // as UnitOf says it
  bool per_follower = false;  // NAME.i names follower i's; NAME alone, every follower's
  std::string_view meaning;   // one line with the paper's label
  // The value of follower i (0-based; ignored for a shared quantity).
  double (*value)(const Problem& problem, int i) = nullptr;
};

// The table, in the order docs/tuning.md lists it.
std::span<const DesignQuantityDefinition> DesignQuantityTable();
// Its names, for messages.
std::vector<std::string> DesignQuantityNames();

struct DesignQuantityName {
  const DesignQuantityDefinition* definition = nullptr;  // null: not a design quantity
  int follower = 0;  // 1-based; 0: a shared quantity, or every follower's
};
// "Ts", "Ts.3", "K_norm.2" -> the row and the follower; null definition for
// any other name, for NAME.i of a shared quantity, and (when followers >= 0)
// for i outside 1..followers.
DesignQuantityName ParseDesignQuantityName(const std::string& name, int followers);

// What a bound on `q` sees in `problem`: the quantity, or for NAME of a
// per-follower quantity the follower that binds, the largest value under a
// bound from above (`upper`), the smallest under one from below.
double DesignQuantityValue(const DesignQuantityName& q, const Problem& problem, bool upper);
// The name its value goes by in an evaluation's metrics (history.csv's
// column): NAME or NAME.i as written, and "max(NAME)" / "min(NAME)" for
// every follower's under a bound from above / below.
std::string DesignQuantityKey(const std::string& name, const DesignQuantityName& q, bool upper);

}  // namespace petune::objectives
