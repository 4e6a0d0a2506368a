// The bash completion script and the man page of petune, generated from the
// CLI11 definitions of its commands (`petune --generate bash-completion|man`,
// run by the build: cli/CMakeLists.txt), so they list what the parser accepts.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace petune::cli {

// A bash script defining `_petune` and `complete -F _petune petune`: the
// commands (and `help COMMAND`), each command's options, the choices of an
// option with a fixed set of values, and file names for file arguments.
std::string BashCompletion(const CLI::App& app);

// petune(1) in man(7) macros: every command with its arguments and options,
// and the exit status.
std::string ManPage(const CLI::App& app, const std::string& version);

}  // namespace petune::cli
