// petune::codegen — C code of a design (docs/deploy.md): a C header of the
// design's constants and a deployable C99 controller library (per follower:
// PET distributed observer with PETM-A, adaptive regulator estimates,
// output-feedback observer and control law, PETM-B and PETM-C) with an
// example program that closes the loop on a C model of the plants, the
// leader and the network. Needs only the model.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "petune/core/model.hpp"

namespace petune::codegen {

// A C header with the design constants (one struct per follower), the
// system matrices, the graph, the trigger rule and the simulation options,
// with a provenance comment.
std::string DesignCHeader(const Problem& problem, const nlohmann::json& provenance);

// The deployable controller (docs/deploy.md): petune_controller.h and
// petune_controller.c (C99, no malloc, only exp and sqrt from libm; NaN,
// Inf and out-of-range inputs are rejected, held and reported), and
// petune_example.c, a program that closes the loop on a C model of the
// plants, the leader and the network with the simulator's merged sampling
// grid and event ordering, printing the trigger instants and the errors e_i.
struct ControllerSources {
  std::string header;   // petune_controller.h
  std::string source;   // petune_controller.c
  std::string example;  // petune_example.c
};
// Throws InputError naming the field when the problem is not valid.
ControllerSources ControllerC(const Problem& problem, const nlohmann::json& provenance);

}  // namespace petune::codegen
