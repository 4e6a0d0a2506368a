// The problem file (docs/design.md §5): JSON <-> petune::Problem.
//
// Every error is an InputError whose what() is one line naming the JSON path
// and the problem, e.g. "system.followers[2].A: expected 2x2, got 2x3".
// Unknown keys are errors; nothing the user wrote is replaced by a default.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "petune/core/model.hpp"
#include "petune/core/simulator.hpp"

namespace petune::io {

// Parses and fully validates (including petune::Validate) a problem document.
Problem ParseProblem(const nlohmann::json& document);

// The largest JSON file ReadJsonFile reads (64 MiB; the bundled files are a
// few KiB, a journal's meta is stored elsewhere).
inline constexpr std::size_t kMaxJsonFileBytes = std::size_t{64} << 20;

// Reads a JSON file (problem files and tuning specs): missing file / JSON
// syntax errors become InputError too (path "" and a message with the file
// name, line and column). Also refused, with an InputError: anything but a
// regular file (a FIFO, /dev/zero, a directory), a file above
// kMaxJsonFileBytes, and a key repeated within one object (path: the key's,
// e.g. "design.followers[1].sigma").
nlohmann::json ReadJsonFile(const std::string& file);
Problem LoadProblemFile(const std::string& file);

// A complete problem file (every section, every per-follower value explicit)
// that ParseProblem maps back to an identical Problem, bit for bit.
nlohmann::json ProblemToJson(const Problem& problem);

// Applies one `NAME=VALUE` override (docs/design.md §5 parameter names; VALUE is
// JSON, a bare word is a string) to a problem document before parsing.
// `sigma.3=0.5` addresses follower 3. Unknown names: InputError listing the
// closest names.
void ApplyOverride(nlohmann::json& document, const std::string& assignment);

// The simulation result as the `--json` object of `petune simulate`
// (events.petm_a/b/c per follower, metrics, warnings, status).
nlohmann::json ResultToJson(const Problem& problem, const SimulationResult& result);

}  // namespace petune::io
