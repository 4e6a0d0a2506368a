// The problem file (docs/design.md §5): JSON <-> petune::Problem.
//
// Every error is an InputError whose what() is one line naming the JSON path
// (and the follower, numbered from 1 as in the paper, when it is about one)
// and the problem, e.g. "system.followers[2].A (follower 3): expected 2x2,
// got 2x3".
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
// An error about one follower names it as the paper does (1-based) after the
// JSON path: "design.followers[0].K (follower 1): expected 1x2, got 1x3";
// path() stays the JSON path.
//
// K and L default to the paper's only on the paper's own plants (A, B, C_m
// of one of its followers); on any other plant a missing gain is an
// InputError saying what to give (see RequireGains).
Problem ParseProblem(const nlohmann::json& document);

struct ParseOptions {
  // A missing K_i / L_i (one the paper's default does not cover) is left
  // empty (0x0) instead of refused, for a caller that computes it: `petune
  // design`, or a tuning spec that frees the gain (tuning::WithStartingGains).
  // Every other check is made. Such a problem must not be simulated before
  // its gains are set.
  bool allow_missing_gains = false;
};
Problem ParseProblem(const nlohmann::json& document, const ParseOptions& options);

// A gain missing from a problem parsed with allow_missing_gains.
struct MissingGain {
  std::size_t follower;      // 0-based index into system.followers (follower + 1 in the paper)
  bool observer;             // false: K_i (m x n, eq:12-2); true: L_i (n x ny, eq:11)
  std::string Path() const;  // "design.followers[0].K"
};
// The empty (0x0) gains of `problem`, in follower order, K before L.
std::vector<MissingGain> MissingGains(const Problem& problem);
// Throws, for the first missing gain, the InputError a strict parse gives:
// "design.followers[0].K (follower 1): required for this plant: ... give K
// (1x2, ...), compute it with `petune design`, or free it in the tuning spec
// (K_poles, K_lqr or K)". Returns when none is missing.
void RequireGains(const Problem& problem);

// Throws the InputError for `path` of a problem file as ParseProblem does:
// naming the follower when the path is about one ("design.followers[0].K
// (follower 1): ..."). For checks made beyond the parser (the tuning layer).
[[noreturn]] void ThrowProblemError(const std::string& path, const std::string& message);

// The largest JSON file ReadJsonFile reads (1 GiB: about 650 000 followers
// of the paper's plant; the bundled files are a few KiB). petune's own
// writers refuse to write a larger JSON file, so what petune writes, it
// reads back (issue 31, item 17: the cap was 64 MiB, below the 101 MB of
// `generate ring -N 100000`).
inline constexpr std::size_t kMaxJsonFileBytes = std::size_t{1} << 30;

// The deepest nesting of arrays and objects ReadJsonFile and ApplyOverride
// accept. petune's own files nest at most 6 levels; copying or destroying a
// value nested ~100 000 levels deep overflows the stack, so a deeper value is
// refused (an InputError naming the path where the limit is crossed).
inline constexpr std::size_t kMaxJsonDepth = 256;

// Reads a JSON file (problem files and tuning specs): missing file / JSON
// syntax errors become InputError too (path "" and a message with the file
// name, line and column). Also refused, with an InputError: anything but a
// regular file (a FIFO, /dev/zero, a directory), a file above
// kMaxJsonFileBytes, a key repeated within one object (path: the key's,
// e.g. "design.followers[1].sigma") and nesting deeper than kMaxJsonDepth.
nlohmann::json ReadJsonFile(const std::string& file);
// The same checks on JSON text already in memory (the Python module's
// problem and spec texts); `file` names it in the messages.
nlohmann::json ParseJsonText(const std::string& text, const std::string& file);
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
