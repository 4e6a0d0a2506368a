// Shared plumbing of the petune subcommands.
#pragma once

#include <signal.h>  // sigaction

#include <CLI/CLI.hpp>
#include <array>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "petune/core/errors.hpp"
#include "petune/core/model.hpp"

namespace petune::cli {

// Exit codes (docs/design.md §5).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;    // valid input, but fails what was asked
inline constexpr int kExitBadInput = 2;  // bad input

// PROBLEM positional + repeated --set NAME=VALUE.
struct ProblemArgs {
  std::string file;
  std::vector<std::string> sets;
  // The file may leave out K_i / L_i that are not the paper's default
  // (io::ParseOptions::allow_missing_gains) because the command computes
  // them: petune design sets it.
  bool gains_computed = false;
  // The search commands (tune, pareto; set by AddSearchArgs): the --spec
  // whose free gain parameters give a start for the gains the file leaves
  // out (tuning::WithStartingGains, announced on stderr).
  const std::string* gains_spec = nullptr;
};
void AddProblemArgs(CLI::App* command, ProblemArgs* args);

// Reads the file, applies the overrides in order, parses and validates.
// Missing gains as `args` allows (see ProblemArgs); any other is an
// InputError naming it. Throws petune::InputError.
Problem LoadProblem(const ProblemArgs& args);

// Runs a command body, turning petune's typed errors into a one-line message
// on stderr ("petune: <message>") and the exit code.
int RunGuarded(const std::function<int()>& body);

// `problem` with the gains it leaves out started where the tuning spec's
// free parameters say (tuning::WithStartingGains; a note on stderr for each).
// `document` is the file as read: a follower of the paper's plant whose
// gain it leaves out got the paper's K = [-5 -5] / L from the parser; when
// the spec starts another follower's missing gain from a free parameter,
// that follower starts from it too (one start for all, said in a note).
// support/starting_gains.cpp, or its unavailable answer without the tuning
// wing (PETUNE_BUILD_TUNING=OFF).
Problem WithSpecStartingGains(Problem problem, const std::string& spec_file,
                              const nlohmann::json& document);

// The arguments of the search commands (tune, pareto): PROBLEM [--set ...]
// A path or other user text as printed: control characters escaped ("\x1b",
// "\n"), so a file name cannot rewrite the terminal or split a line.
inline std::string Printable(const std::string& text) { return InputError::OneLine(text); }

// A CLI11 check: an integer in [lo, hi] written in decimal digits (no 1e3,
// no 0x10, nothing saturated), its error naming the range and the text.
CLI::Validator IntegerIn(long long lo, long long hi, const std::string& name);
// The largest budget a spec or --budget may ask for (tuning::kMaxBudget).
inline constexpr long long kMaxBudget = 100000000;

// --spec SPEC --out DIR [--threads N] [--seed S] [--resume].
struct SearchArgs {
  ProblemArgs problem;
  std::string spec;
  std::string out;
  int threads = 0;      // 0: all cores
  long long seed = -1;  // < 0: the spec's seed
  bool resume = false;
  long long budget = -1;  // < 0: the spec's budget
};
void AddSearchArgs(CLI::App* command, SearchArgs* args, const std::string& spec_help);

// Creates DIR (and parents); InputError naming `option` when it cannot.
std::filesystem::path CreateOutputDirectory(const std::string& dir, const std::string& option);

// Writes a whole text file atomically (io::WriteFileAtomically: a temporary
// file renamed over it); petune::Error when it cannot.
void WriteTextFile(const std::filesystem::path& file, const std::string& text);

// DIR/units.json (format "petune-units-1"): the unit of every column of
// DIR's CSV files and of every metric in its summary.json / front.json
// (objectives::UnitOf), so that the CSV files keep their headers.
void WriteUnitsFile(const std::filesystem::path& dir);

// Seconds as MM:SS for progress lines; "--:--" when unknown.
std::string FormatClock(double seconds);

// The progress line of a long run on stderr: on a terminal a bar of
// done/budget followed by `terminal_text`, redrawn in place at most every
// 100 ms; otherwise "petune COMMAND: plain_text" at most every 2 s. The
// destructor ends a redrawn line, however the run ends.
class ProgressLine {
 public:
  // `unit`: what is counted ("evaluations", "scenarios").
  explicit ProgressLine(std::string command, std::string unit = "evaluations");
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;
  // Whether an update is due now (always when `force`, e.g. the last one);
  // call Show right after a true answer.
  bool Due(bool force = false);
  void Show(std::int64_t done, std::int64_t budget, const std::string& terminal_text,
            const std::string& plain_text);

 private:
  std::string command_;
  std::string unit_;
  bool tty_;
  bool printed_ = false;
  std::chrono::steady_clock::time_point last_{};
};

// While alive, SIGINT (Ctrl-C), SIGTERM and SIGHUP set a flag instead of
// killing the process, so a long run can stop cleanly: through the library's
// stop predicate (Interrupted) between evaluations, and inside a simulation
// through RunOptions::cancel = Flag(). A signal ignored when the scope
// starts stays ignored (nohup); the previous handlers come back when the
// scope ends.
class SigintScope {
 public:
  SigintScope();
  ~SigintScope();
  SigintScope(const SigintScope&) = delete;
  SigintScope& operator=(const SigintScope&) = delete;
  static bool Interrupted();
  // The flag itself, for RunOptions::cancel (valid for the whole program).
  static const std::atomic<bool>* Flag();

 private:
  static constexpr std::array<int, 3> kSignals = {SIGINT, SIGTERM, SIGHUP};
  std::array<struct sigaction, 3> previous_{};
};

// Registration of each subcommand; `exit_code` receives the command's status.
void RegisterSimulateCommand(CLI::App& app, int* exit_code);
void RegisterCheckCommand(CLI::App& app, int* exit_code);
void RegisterReproduceCommand(CLI::App& app, int* exit_code);
void RegisterTuneCommand(CLI::App& app, int* exit_code);
void RegisterDesignCommand(CLI::App& app, int* exit_code);
void RegisterPlotCommand(CLI::App& app, int* exit_code);
void RegisterReportCommand(CLI::App& app, int* exit_code);
void RegisterParetoCommand(CLI::App& app, int* exit_code);
void RegisterExportCommand(CLI::App& app, int* exit_code);
void RegisterRobustnessCommand(CLI::App& app, int* exit_code);
void RegisterGenerateCommand(CLI::App& app, int* exit_code);

}  // namespace petune::cli
