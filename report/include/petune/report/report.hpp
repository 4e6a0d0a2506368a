// The interactive report of a run directory (docs/report.md): one
// self-contained HTML page, report.html, that works offline from file://
// (the data, the script and the style inline; no network, no server).
//
// The page is built from the files the run wrote (read back through
// petune::io) and, for a tune or pareto directory, from its designs
// simulated again with recording (the front points', the starting and the
// tuned design's trajectories and events, downsampled). Nothing here prints
// or writes: the caller writes the page where it belongs.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace petune::report {

inline constexpr const char* kReportFile = "report.html";

enum class RunKind { kSimulate, kTune, kPareto, kRobustness };
const char* RunKindName(RunKind kind);  // "simulate", "tune", "pareto", "robustness"

// What kind of run `dir` holds, from its outputs.json (checked: an
// incomplete set throws InputError naming `dir`) or its files; nothing when
// it is none. Throws InputError when `dir` is not a directory.
std::optional<RunKind> DetectRun(const std::filesystem::path& dir);

struct ReportOptions {
  std::string version;  // the petune writing the page
  // The command line of the run; empty: the one the run recorded
  // (front.json, summary.json or robustness.json "command_line"), if any.
  std::string command_line;
  // How the page names the directory in the commands it shows (`petune
  // export DIR --pick ID`); empty: `dir` as given.
  std::string directory_name;
  // Samples kept per trajectory (the rest is dropped evenly; the events are
  // all kept).
  std::size_t max_samples = 400;
  // The page draws the trajectories and events of the first `max_followers`
  // followers and lists their counts (a 10 000-follower network's would be
  // gigabytes); a tune or pareto directory's designs with more followers
  // than `max_simulated_followers` are not simulated for the page at all.
  int max_followers = 32;
  int max_simulated_followers = 64;
  // false: the designs of a tune or pareto directory are not simulated (the
  // page then has no trajectories or events for them): for test jobs whose
  // every simulation is slow (sanitizers).
  bool simulate_designs = true;
  // The kind of run, given by the run writing its outputs (its outputs.json
  // says "incomplete" until the page is written too); nothing: DetectRun.
  std::optional<RunKind> kind;
};

struct Report {
  RunKind kind = RunKind::kSimulate;
  std::string html;
  std::size_t designs_simulated = 0;  // tune, pareto: the designs simulated for the page
  std::vector<std::string> warnings;  // the page's warnings, as it lists them
};

// The report of run directory `dir`. Throws InputError (not a run directory,
// a missing or malformed file) or Error.
Report BuildReport(const std::filesystem::path& dir, const ReportOptions& options);

// `text` with &, <, >, " and ' as character references.
std::string EscapeHtml(const std::string& text);
// JSON text that is safe inside a <script> element: every '<', '>' and '&'
// as a \u escape (no "</script>" or "<!--" can end it early).
std::string ScriptSafeJson(const std::string& json_text);
// `text` single-quoted for a POSIX shell when it needs quoting.
std::string ShellWord(const std::string& text);

}  // namespace petune::report
