// tune and pareto in a build without the tuning wing (PETUNE_BUILD_TUNING=OFF):
// the commands and their options stay as they are (--help, completion, the
// man page), and running one gives the unavailable answer
// (core/internal/unavailable.hpp), exit status 2.
#include <memory>
#include <string>

#include "common.hpp"
#include "petune/core/internal/unavailable.hpp"

namespace petune::cli {
namespace {

void RegisterUnavailable(CLI::App& app, int* exit_code, const std::string& name,
                         const std::string& description) {
  struct Args : SearchArgs {
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(name, description + " (not in this build)");
  AddSearchArgs(cmd, args.get(), "Spec (JSON)");
  cmd->add_flag("--json", args->json, "Print the result as one JSON object");
  cmd->callback([args, name, exit_code] {
    *exit_code = RunGuarded([&]() -> int {
      ThrowUnavailable(name, "petune " + name, "the tuning wing (petune::search, petune::tuning)",
                       "PETUNE_BUILD_TUNING");
    });
  });
}

}  // namespace

void RegisterTuneCommand(CLI::App& app, int* exit_code) {
  RegisterUnavailable(app, exit_code, "tune", "Tune a design by simulation");
}

void RegisterParetoCommand(CLI::App& app, int* exit_code) {
  RegisterUnavailable(app, exit_code, "pareto", "Pareto front by simulation");
}

}  // namespace petune::cli
