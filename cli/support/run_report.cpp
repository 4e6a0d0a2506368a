#include "run_report.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include "common.hpp"
#include "petune/core/errors.hpp"

namespace petune::cli {

namespace fs = std::filesystem;

std::string ProcessCommandLine() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  if (!in) return "";
  std::ostringstream text;
  std::string argument;
  bool first = true;
  while (std::getline(in, argument, '\0')) {
    text << (first ? "" : " ") << report::ShellWord(argument);
    first = false;
  }
  return text.str();
}

WrittenReport WriteRunReport(const fs::path& dir, const std::string& given,
                             std::optional<report::RunKind> kind, const std::string& command_line,
                             const fs::path& file) {
  const auto start = std::chrono::steady_clock::now();
  report::ReportOptions options;
  options.version = PETUNE_VERSION;
  options.directory_name = given;
  options.kind = kind;
  options.command_line = command_line;
  // PETUNE_REPORT_SIMULATIONS=0: the sanitizer job's runs (scripts/sanitize.sh),
  // where each simulation of the page's designs takes seconds.
  const char* simulations = std::getenv("PETUNE_REPORT_SIMULATIONS");
  options.simulate_designs = simulations == nullptr || std::string(simulations) != "0";
  const report::Report page = report::BuildReport(dir, options);
  WrittenReport written;
  written.file = file.empty() ? dir / report::kReportFile : file;
  WriteTextFile(written.file, page.html);
  written.bytes = page.html.size();
  written.designs_simulated = page.designs_simulated;
  written.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return written;
}

std::optional<WrittenReport> TryWriteRunReport(const fs::path& dir, const std::string& given,
                                               report::RunKind kind) {
  try {
    return WriteRunReport(dir, given, kind, ProcessCommandLine());
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove(dir / report::kReportFile, ec);  // not a stale page of an earlier run
    std::cerr << "petune: report.html not written: " << Printable(e.what())
              << " (the run's other outputs are complete; `petune report "
              << report::ShellWord(given) << "` tries again)\n";
    return std::nullopt;
  }
}

std::string DescribeReport(const WrittenReport& report) {
  char text[160];
  std::snprintf(text, sizeof text, "%.0f KB", static_cast<double>(report.bytes) / 1024.0);
  std::ostringstream os;
  os << text;
  if (report.designs_simulated > 0)
    os << ", " << report.designs_simulated << " design"
       << (report.designs_simulated == 1 ? "" : "s") << " simulated";
  std::snprintf(text, sizeof text, "%.2g", report.seconds);
  os << ", " << text << " s";
  return os.str();
}

}  // namespace petune::cli
