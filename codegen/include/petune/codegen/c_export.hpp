// petune::codegen — C code of a design (docs/deploy.md): a C header of the
// design's constants and a deployable C99 controller library (per follower:
// PET distributed observer with PETM-A, adaptive regulator estimates,
// output-feedback observer and control law, PETM-B and PETM-C) with an
// example program that closes the loop on a C model of the plants, the
// leader and the network. Needs only the model.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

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
  std::string example;  // petune_example.c (empty for one agent's library)
};

// The arithmetic of the generated code (export --real): double reproduces
// the simulator bit for bit; float is for single-precision FPUs (float
// constants, expf, sqrtf; no double-precision operation in the library).
enum class CRealType { kDouble, kFloat };

// Throws InputError naming the field when the problem is not valid, and
// ("--real") when a constant is out of float's range with kFloat.
ControllerSources ControllerC(const Problem& problem, const nlohmann::json& provenance,
                              CRealType real = CRealType::kDouble);

// Whether a design is safe to run in float (export --real float prints
// these; docs/deploy.md, "Single precision"): one sentence per channel whose
// threshold iota e^{-gamma t} + iota_bar falls, within the horizon, below
// kFloatNoiseLevel x max(1, |v0|) (where a float run's decisions part from
// the double one's on unit-size signals: measured on the paper example and
// the main job's knee, whose float triggers equal the double ones until
// their thresholds come within 1e-4 .. 1e-5), and one when float's
// resolution of the time at the horizon is coarse against the periods.
// Empty: nothing to say.
inline constexpr double kFloatNoiseLevel = 1e-4;
std::vector<std::string> FloatAdvice(const Problem& problem);

// One agent's firmware (export --follower I; `follower` 0-based): the same
// library with follower I's constants alone (petune_followers[0],
// PETUNE_AGENT_ID), sized by its own dimensions and in-degree, stepping on
// its own instants k T and p Ts_i only (docs/deploy.md, "One agent").
// Throws InputError("--follower") when there is no such follower.
ControllerSources AgentC(const Problem& problem, const nlohmann::json& provenance, int follower,
                         CRealType real = CRealType::kDouble);

// Every agent as a separate unit (export --follower all): agent_K/ holds
// AgentC(K - 1); unit_K.c compiles that agent's library under the symbol
// prefix agentK_ with a C model of its plant and its own copy of the
// leader, integrated on the agent's own instants; petune_network.c closes
// the loop, the units exchanging only packed messages
// (cc -std=c99 unit_*.c petune_network.c -lm).
struct NetworkSources {
  std::vector<ControllerSources> agents;  // header and source per agent
  std::vector<std::string> units;         // unit_K.c
  std::string units_header;               // petune_units.h
  std::string network;                    // petune_network.c
};
NetworkSources AgentsC(const Problem& problem, const nlohmann::json& provenance,
                       CRealType real = CRealType::kDouble);

}  // namespace petune::codegen
