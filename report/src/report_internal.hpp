// The parts of the report builder: the page data of each kind of run
// (report_data.cpp), designs simulated for the page (report_designs.cpp),
// the page itself (report.cpp) and its script and style (assets/, inlined
// at build time: report_assets.cpp.in).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "petune/report/report.hpp"

namespace petune::report::internal {

// The page's data: {"kind", "title", "provenance", "warnings", and one of
// "pareto", "tune", "simulate", "robustness"}; the warnings also in
// `warnings`, the designs simulated counted.
struct PageData {
  nlohmann::json data;
  std::vector<std::string> warnings;
  std::size_t designs_simulated = 0;
};

PageData ParetoData(const std::filesystem::path& dir, const ReportOptions& options);
PageData TuneData(const std::filesystem::path& dir, const ReportOptions& options);
PageData SimulateData(const std::filesystem::path& dir, const ReportOptions& options);
PageData RobustnessData(const std::filesystem::path& dir, const ReportOptions& options);

// A design simulated with recording, for the page: {"t": [...], "e_norm":
// [[...] per follower], "events": [[[t...] per follower] per channel],
// "messages", "status", "message"}, at most `max_samples` samples. Round-off
// warnings of the run are appended to `warnings` prefixed by `what`.
// Only the first options.max_followers followers; null when the design has
// more than options.max_simulated_followers (a warning says so).
nlohmann::json SimulatedDesign(const nlohmann::json& problem, const ReportOptions& options,
                               const std::string& what, std::vector<std::string>* warnings);

// The same from a simulate directory's trajectories.csv and events.csv
// (read as a stream: a large network's files are not held in memory);
// `t_end` the run's end time.
nlohmann::json RecordedDesign(const std::filesystem::path& dir, double t_end,
                              const ReportOptions& options);

// Per-follower trigger counts from a metrics object (events_a.1, ...):
// {"PETM-A": [n1, n2, ...], ...} for the first `max_followers`; channels
// without per-follower counts left out.
nlohmann::json FollowerCounts(const nlohmann::json& metrics, int max_followers = 32);

// A number with `digits` significant digits (short JSON); non-finite: null.
nlohmann::json Rounded(double value, int digits = 5);

// Comma-separated text split into rows of fields (no quoting: petune's own
// numeric CSV files). Throws InputError naming `file`.
struct SimpleCsv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};
SimpleCsv ReadSimpleCsv(const std::filesystem::path& file);
double CsvNumber(const std::string& field);  // NaN when not a number

// The script and the style of the page (assets/report.js, assets/report.css).
const char* ReportScript();
const char* ReportStyle();

}  // namespace petune::report::internal
