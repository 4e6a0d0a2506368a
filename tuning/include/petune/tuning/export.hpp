// Exports of a design (docs/deploy.md, docs/pareto.md): the problem file as
// readable JSON, a C header of the design's constants and a deployable C99
// controller library (per follower: PET distributed observer with PETM-A,
// adaptive regulator estimates, output-feedback observer and control law,
// PETM-B and PETM-C) with an example program that closes the loop on a C
// model of the plants, the leader and the network.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "petune/core/model.hpp"

namespace petune::tuning {

// What `petune export` reads: a pareto directory (front.json; `pick` =
// knee, best:METRIC or an id), a tune directory (best.json, summary.json;
// pick = best), a simulate output directory (problem.json, summary.json), or
// a problem file (e.g. the output of `petune design`). Throws InputError
// naming "SOURCE" or "--pick" when the source is not one of these.
struct ExportSource {
  nlohmann::json problem;     // a complete problem file
  nlohmann::json provenance;  // petune_version, source, metrics, certificate margins, ...
  std::string what;           // e.g. "point #12", "the tuned design"
};
ExportSource LoadExportSource(const std::string& path, const std::optional<std::string>& pick,
                              const std::string& version);

// JSON with two-space indentation where arrays of numbers stay on one line:
// a matrix is one row per line.
std::string ReadableJson(const nlohmann::json& document);

// A C header with the design constants (one struct per follower), the
// system matrices, the graph, the trigger rule and the simulation options,
// with a provenance comment.
std::string DesignCHeader(const Problem& problem, const nlohmann::json& provenance);

// The deployable controller (docs/deploy.md): petune_controller.h and
// petune_controller.c (C99, no malloc, only exp and sqrt from libm), and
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

}  // namespace petune::tuning
