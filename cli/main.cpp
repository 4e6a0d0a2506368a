// petune: design optimiser for periodic event-triggered (PET) output
// regulation of leader–follower linear multi-agent systems.
#include <CLI/CLI.hpp>

#include "common.hpp"

int main(int argc, char** argv) {
  CLI::App app{"petune " PETUNE_VERSION
               " — check, simulate and tune periodic event-triggered (PET) controllers for "
               "leader-follower linear multi-agent systems (Zheng, Shi, Agarwal, Lim)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "petune " PETUNE_VERSION);
  int exit_code = petune::cli::kExitOk;
  petune::cli::RegisterCheckCommand(app, &exit_code);
  petune::cli::RegisterSimulateCommand(app, &exit_code);
  petune::cli::RegisterReproduceCommand(app, &exit_code);
  petune::cli::RegisterTuneCommand(app, &exit_code);
  petune::cli::RegisterDesignCommand(app, &exit_code);
  petune::cli::RegisterParetoCommand(app, &exit_code);
  petune::cli::RegisterExportCommand(app, &exit_code);
  petune::cli::RegisterPlotCommand(app, &exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : petune::cli::kExitBadInput;
  }
  return exit_code;
}
