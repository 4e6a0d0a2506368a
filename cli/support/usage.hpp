// What `petune` says before CLI11 parses a command line: `petune help
// [CMD]`, an unknown command (with the nearest ones, by edit distance) and an
// unknown option in place of the command. CLI11 alone answers all of these
// with "A subcommand is required".
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

namespace petune::cli {

// Optimal string alignment distance (insertions, deletions, substitutions
// and adjacent transpositions each cost 1).
int EditDistance(const std::string& a, const std::string& b);

// The candidates nearest to `word`: those at the smallest edit distance when
// it is small for the word's length, else those `word` is a prefix of.
// Empty when nothing is close.
std::vector<std::string> NearestNames(const std::string& word,
                                      const std::vector<std::string>& candidates);

// The names of the visible subcommands of `app`, in definition order.
std::vector<std::string> CommandNames(const CLI::App& app);

// Checks the first argument of the command line. Returns the arguments to
// hand to CLI11 (`help CMD` becomes `CMD --help`), or, when the line is a
// usage error that CLI11 would misreport, prints "petune: ..." on stderr
// and returns nothing (the caller exits with kExitBadInput).
std::optional<std::vector<std::string>> CheckCommandLine(const CLI::App& app,
                                                         std::vector<std::string> args);

// The message for CLI11's "arguments not expected" error on `command`:
// each unknown option named, with the nearest option of that command.
std::string UnexpectedArgumentsMessage(const CLI::App& command,
                                       const std::vector<std::string>& extras);

}  // namespace petune::cli
