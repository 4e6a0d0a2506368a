#include "common.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <new>
#include <utility>

#include "petune/core/errors.hpp"
#include "petune/io/internal/files.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/objectives/units.hpp"

namespace petune::cli {

namespace {
// The CLI's only global: set by SIGINT, SIGTERM or SIGHUP. A lock-free
// atomic may be stored from a signal handler, and the simulator reads it
// directly as RunOptions::cancel.
std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free);
extern "C" void OnInterrupt(int) { g_interrupted.store(true, std::memory_order_relaxed); }
}  // namespace

SigintScope::SigintScope() {
  g_interrupted.store(false);
  struct sigaction handler {};
  handler.sa_handler = OnInterrupt;
  sigemptyset(&handler.sa_mask);
  for (std::size_t k = 0; k < kSignals.size(); ++k) {
    // Look before installing: an ignored signal stays ignored (nohup: hanging
    // up must not stop the run) and is never caught, not even for an instant.
    sigaction(kSignals[k], nullptr, &previous_[k]);
    if (previous_[k].sa_handler != SIG_IGN) sigaction(kSignals[k], &handler, nullptr);
  }
}
SigintScope::~SigintScope() {
  for (std::size_t k = 0; k < kSignals.size(); ++k) sigaction(kSignals[k], &previous_[k], nullptr);
}
bool SigintScope::Interrupted() { return g_interrupted.load(std::memory_order_relaxed); }
const std::atomic<bool>* SigintScope::Flag() { return &g_interrupted; }

ProgressLine::ProgressLine(std::string command, std::string unit)
    : command_(std::move(command)), unit_(std::move(unit)), tty_(isatty(STDERR_FILENO) == 1) {}

ProgressLine::~ProgressLine() {
  if (tty_ && printed_) std::fprintf(stderr, "\n");
}

bool ProgressLine::Due(bool force) {
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_ < (tty_ ? std::chrono::milliseconds(100) : std::chrono::seconds(2)))
    return false;
  last_ = now;
  return true;
}

void ProgressLine::Show(std::int64_t done, std::int64_t budget, const std::string& terminal_text,
                        const std::string& plain_text) {
  if (tty_) {
    constexpr int kWidth = 30;
    const double fraction =
        budget > 0 ? static_cast<double>(done) / static_cast<double>(budget) : 0;
    std::string bar(static_cast<std::size_t>(std::clamp(kWidth * fraction, 0.0, 1.0 * kWidth)),
                    '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "\r[%s] %lld/%lld %s   ", bar.c_str(), static_cast<long long>(done),
                 static_cast<long long>(budget), terminal_text.c_str());
  } else {
    std::fprintf(stderr, "petune %s: %lld/%lld %s%s%s\n", command_.c_str(),
                 static_cast<long long>(done), static_cast<long long>(budget), unit_.c_str(),
                 plain_text.empty() ? "" : ", ", plain_text.c_str());
  }
  printed_ = true;
}

std::string FormatClock(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  char buffer[32];
  const long t = static_cast<long>(seconds + 0.5);
  std::snprintf(buffer, sizeof buffer, "%02ld:%02ld", t / 60, t % 60);
  return buffer;
}

void AddProblemArgs(CLI::App* command, ProblemArgs* args) {
  command->add_option("PROBLEM", args->file, "Problem file (JSON, see README)")->required();
  command
      ->add_option("--set", args->sets,
                   "Override a parameter, NAME=VALUE (VALUE is JSON; repeatable), e.g. "
                   "--set iota_S=1 --set sigma.3=0.5 --set K=[[-6,-4]]")
      ->type_name("NAME=VALUE")
      ->take_all()
      ->allow_extra_args(false);
}

CLI::Validator IntegerIn(long long lo, long long hi, const std::string& name) {
  return CLI::Validator(
      [lo, hi](const std::string& text) -> std::string {
        // Checked as text: CLI11 would saturate a value above 2^63 - 1
        // silently, and take 1e3 or 0x10.
        const std::string digits = !text.empty() && text[0] == '-' ? text.substr(1) : text;
        const bool integer =
            !digits.empty() && digits.size() <= 19 &&
            std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
        errno = 0;
        const long long value = integer ? std::strtoll(text.c_str(), nullptr, 10) : 0;
        if (!integer || errno == ERANGE || value < lo || value > hi)
          return "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                 "], got " + text;
        return "";
      },
      name);
}

void AddSearchArgs(CLI::App* command, SearchArgs* args, const std::string& spec_help) {
  AddProblemArgs(command, &args->problem);
  args->problem.gains_spec = &args->spec;  // the spec may free K / L
  command->add_option("--spec", args->spec, spec_help)->required();
  command
      ->add_option("--out", args->out,
                   "Output directory (the journal, the outputs and report.html, the "
                   "interactive page: docs/report.md)")
      ->required();
  command->add_option("--threads", args->threads, "Worker threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--seed", args->seed, "Override the spec's seed (0 to 2^63 - 1)")
      ->check(IntegerIn(0, std::numeric_limits<long long>::max(), "SEED"));
  command->add_flag("--resume", args->resume, "Continue the journal DIR/run.sqlite");
  command
      ->add_option("--budget", args->budget,
                   "Override the spec's budget (evaluations); with --resume a finished run "
                   "is extended to this budget and ends where an uninterrupted run would "
                   "(1 to 100000000, as in the spec)")
      ->check(IntegerIn(1, kMaxBudget, "N"));
}

std::filesystem::path CreateOutputDirectory(const std::string& dir, const std::string& option) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(option, "cannot create " + dir + ": " + ec.message());
  return std::filesystem::path(dir);
}

void WriteTextFile(const std::filesystem::path& file, const std::string& text) {
  io::WriteFileAtomically(file.string(), text);
}

Problem LoadProblem(const ProblemArgs& args) {
  nlohmann::json document = io::ReadJsonFile(args.file);
  for (const std::string& assignment : args.sets) io::ApplyOverride(document, assignment);
  io::ParseOptions options;
  options.allow_missing_gains = args.gains_computed || args.gains_spec != nullptr;
  Problem problem = io::ParseProblem(document, options);
  if (args.gains_spec == nullptr || io::MissingGains(problem).empty()) return problem;
  // A gain the file leaves out starts where the spec's free parameter says,
  // and the user is told so (a start nobody chose must not pass unseen).
  return WithSpecStartingGains(std::move(problem), *args.gains_spec, document);
}

// Every message is printed as one line with its control characters escaped:
// InputError does that itself, other errors may carry user text too (a file
// name, a journal's contents).
int RunGuarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const InputError& e) {
    std::cerr << "petune: " << InputError::OneLine(e.what()) << "\n";
    return kExitBadInput;
  } catch (const Error& e) {
    std::cerr << "petune: " << InputError::OneLine(e.what()) << "\n";
    return kExitFailed;
  } catch (const std::bad_alloc&) {
    // What was journalled is kept (each evaluation is its own transaction).
    std::cerr << "petune: out of memory: the system refused an allocation (a memory limit, "
                 "ulimit -v, or the machine's memory); nothing journalled was lost\n";
    return kExitFailed;
  } catch (const Cancelled& e) {
    // Only a signal before a run's first journalled evaluation gets here (a
    // run's search catches its own): nothing has been touched yet.
    std::cerr << "petune: interrupted (" << InputError::OneLine(e.what())
              << "); nothing was written\n";
    return kExitFailed;
  } catch (const std::exception& e) {
    std::cerr << "petune: internal error: " << InputError::OneLine(e.what()) << "\n";
    return kExitFailed;
  }
}

void WriteUnitsFile(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  nlohmann::ordered_json files = nlohmann::ordered_json::object();
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".csv") continue;
    std::ifstream in(entry.path());
    std::string header;
    std::getline(in, header);
    nlohmann::ordered_json columns = nlohmann::ordered_json::object();
    std::size_t start = 0;
    while (start <= header.size()) {
      const std::size_t comma = std::min(header.find(',', start), header.size());
      const std::string name = header.substr(start, comma - start);
      if (!name.empty()) columns[name] = objectives::UnitOf(name);
      start = comma + 1;
    }
    files[entry.path().filename().string()] = std::move(columns);
  }
  // The metric objects of the JSON summaries (keys only).
  nlohmann::ordered_json metrics = nlohmann::ordered_json::object();
  const auto add_keys = [&](const nlohmann::json& object) {
    if (!object.is_object()) return;
    for (const auto& [key, value] : object.items()) metrics[key] = objectives::UnitOf(key);
  };
  for (const char* file : {"summary.json", "front.json"}) {
    if (!fs::exists(dir / file)) continue;
    const nlohmann::json j = io::ReadJsonFile((dir / file).string());
    for (const char* key : {"metrics", "baseline_metrics", "best_metrics"})
      if (j.contains(key)) add_keys(j[key]);
    if (j.contains("points") && j["points"].is_array())
      for (const nlohmann::json& point : j["points"])
        if (point.contains("metrics")) add_keys(point["metrics"]);
  }
  const nlohmann::ordered_json units = {
      {"format", "petune-units-1"},
      {"legend",
       "output: unit of e_i, y_mi, r_i; input: of u_i; state: of the "
       "leader's v; 1: dimensionless (docs/library.md)"},
      {"files", files},
      {"metrics", metrics}};
  WriteTextFile(dir / "units.json", units.dump(2) + "\n");
}

}  // namespace petune::cli
