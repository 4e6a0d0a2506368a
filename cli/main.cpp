// petune: design optimiser for periodic event-triggered (PET) output
// regulation of leader–follower linear multi-agent systems.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>

#include "common.hpp"
#include "shell_docs.hpp"
#include "usage.hpp"

namespace {

// Output that could not be written (a full disk or a closed file behind
// stdout) fails the command: flushed and checked before the exit status.
int FinishOutput(int exit_code) {
  errno = 0;
  std::cout.flush();
  if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout)) {
    const int error = errno;
    std::cerr << "petune: cannot write the standard output"
              << (error != 0 ? std::string(": ") + std::strerror(error) : std::string()) << "\n";
    return exit_code == petune::cli::kExitOk ? petune::cli::kExitFailed : exit_code;
  }
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  // A file-size limit (ulimit -f) makes the write that crosses it fail with
  // EFBIG, reported like a full disk, instead of killing petune without a
  // word (SIGXFSZ); what was journalled is kept either way.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"petune " PETUNE_VERSION
               " — check, simulate and tune periodic event-triggered (PET) controllers for "
               "leader-follower linear multi-agent systems (Zheng, Shi, Agarwal, Lim).",
               "petune"};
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
  petune::cli::RegisterRobustnessCommand(app, &exit_code);
  petune::cli::RegisterPlotCommand(app, &exit_code);
  petune::cli::RegisterReportCommand(app, &exit_code);
  petune::cli::RegisterGenerateCommand(app, &exit_code);
  // After the commands, which would inherit it.
  app.footer("petune help COMMAND (or petune COMMAND --help) shows a command's arguments.");

  std::vector<std::string> args(argv + 1, argv + argc);
  // Hidden, for the build (cli/CMakeLists.txt): the completion script and
  // the man page from the definitions above.
  if (args.size() == 2 && args[0] == "--generate") {
    if (args[1] == "bash-completion") {
      std::cout << petune::cli::BashCompletion(app);
    } else if (args[1] == "man") {
      std::cout << petune::cli::ManPage(app, PETUNE_VERSION);
    } else {
      std::cerr << "petune: --generate: expected bash-completion or man\n";
      return petune::cli::kExitBadInput;
    }
    return FinishOutput(petune::cli::kExitOk);
  }
  std::optional<std::vector<std::string>> checked = petune::cli::CheckCommandLine(app, args);
  if (!checked) return petune::cli::kExitBadInput;
  std::reverse(checked->begin(), checked->end());  // CLI11 takes them last first
  try {
    app.parse(*checked);
  } catch (const CLI::ParseError& e) {
    // Arguments the command does not know explain a missing one too
    // (`petune simulate --jsno` is "PROBLEM is required" to CLI11).
    const std::vector<CLI::App*> parsed = app.get_subcommands();
    const bool usage = dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr ||
                       dynamic_cast<const CLI::RequiredError*>(&e) != nullptr;
    if (usage && !parsed.empty() && !parsed.back()->remaining().empty()) {
      std::cerr << "petune: "
                << petune::cli::UnexpectedArgumentsMessage(*parsed.back(),
                                                           parsed.back()->remaining())
                << "\n";
      return petune::cli::kExitBadInput;
    }
    const int code = app.exit(e);
    return code == 0 ? 0 : petune::cli::kExitBadInput;
  }
  return FinishOutput(exit_code);
}
