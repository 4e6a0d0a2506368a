// report.html of a run directory, as the commands that write run
// directories (simulate, tune, pareto, robustness --out) and `petune report`
// write it (petune::report builds the page).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "petune/report/report.hpp"

namespace petune::cli {

// This process's command line, each argument quoted for the shell where it
// needs it (from /proc/self/cmdline); "" where that cannot be read.
std::string ProcessCommandLine();

struct WrittenReport {
  std::filesystem::path file;
  std::uintmax_t bytes = 0;
  double seconds = 0.0;  // building and writing it
  std::size_t designs_simulated = 0;
};

// Builds the report of `dir` (named `given` on the page, e.g. the --out
// the user typed) and writes it to `file` (default DIR/report.html).
// `kind`: given by the run writing its outputs (nothing: detected);
// `command_line`: the run's ("": the one it recorded). Throws what
// report::BuildReport throws, or Error.
WrittenReport WriteRunReport(const std::filesystem::path& dir, const std::string& given,
                             std::optional<report::RunKind> kind, const std::string& command_line,
                             const std::filesystem::path& file = {});

// The same by the run itself (its command line: ProcessCommandLine()),
// inside its output set: a page that cannot be built is said on
// stderr ("petune: report.html not written: ...") and the run's other
// outputs stand; nothing when it was not written.
std::optional<WrittenReport> TryWriteRunReport(const std::filesystem::path& dir,
                                               const std::string& given, report::RunKind kind);

// "812 KB, 49 designs simulated, 1.2 s"
std::string DescribeReport(const WrittenReport& report);

}  // namespace petune::cli
