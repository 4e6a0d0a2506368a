// The parameter names of docs/design.md §5, shared by `--set`, tuning specs and
// exports: one table says where each name lives in the problem file and in
// petune::Problem, so the parser, the overrides and the tuner cannot drift.
#pragma once

#include <Eigen/Core>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "petune/core/model.hpp"

namespace petune::io {

enum class ParameterScope {
  kDesignShared,  // one value for all followers: design.NAME (mu1, mu2, kappa, T, petm_c)
  kPerFollower,   // design.NAME as the shared value, design.followers[i].NAME overrides it
  kSimulation,    // simulation.NAME
  kTheory,        // theory.NAME
};

enum class ParameterKind {
  kNumber,   // a finite double
  kBoolean,  // true / false
  kMatrix,   // a row-major nested array (K, L)
  kChoice,   // one of `choices` (a JSON string)
};

struct Parameter {
  std::string_view name;
  ParameterScope scope;
  ParameterKind kind;
  std::string_view description;  // one line, with the paper's equation label
  // Where the value lives in petune::Problem: exactly the member pointer that
  // matches scope and kind is set. Choice parameters map to enums and have none.
  double Design::*design_number = nullptr;
  bool Design::*design_flag = nullptr;
  double FollowerDesign::*follower_number = nullptr;
  Eigen::MatrixXd FollowerDesign::*follower_matrix = nullptr;
  double SimulationOptions::*simulation_number = nullptr;
  double TheoryOptions::*theory_number = nullptr;
  bool TheoryOptions::*theory_flag = nullptr;
  std::span<const std::string_view> choices = {};  // kChoice: accepted strings
};

// Every parameter, in the order docs/design.md §5 lists them (then the extras).
std::span<const Parameter> Parameters();

// The parameter called exactly `name` (case-sensitive), or nullptr.
const Parameter* FindParameter(std::string_view name);

// The problem-file section a scope's values are written to: "design",
// "simulation" or "theory" (per-follower values: "design" or an entry of
// "design.followers").
std::string_view SectionName(ParameterScope scope);

// Names close to a mistyped `name`, best first, at most 5: those within edit
// distance min(2, length / 2) ignoring case (only the best and next-best
// distance), then those starting with `name`. The first overload searches the parameter table.
std::vector<std::string> ClosestNames(std::string_view name);
std::vector<std::string> ClosestNames(std::string_view name,
                                      std::span<const std::string_view> candidates);

// "iota_S, iota_v" — ClosestNames joined for a message ("" when none).
std::string JoinNames(const std::vector<std::string>& names);

}  // namespace petune::io
