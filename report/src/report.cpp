// The page: static HTML for what needs no script (title, warnings,
// provenance: readable with scripts off), the data as one JSON element and
// the page's own script, which draws the figures and panels from it.
#include "petune/report/report.hpp"

#include <sstream>

#include "petune/core/errors.hpp"
#include "petune/io/run_outputs.hpp"
#include "report_internal.hpp"

namespace petune::report {

namespace fs = std::filesystem;
using nlohmann::json;

const char* RunKindName(RunKind kind) {
  switch (kind) {
    case RunKind::kTune:
      return "tune";
    case RunKind::kPareto:
      return "pareto";
    case RunKind::kRobustness:
      return "robustness";
    case RunKind::kSimulate:
      break;
  }
  return "simulate";
}

std::optional<RunKind> DetectRun(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(dir.string(), fs::exists(dir, ec) ? "not a directory" : "no such directory");
  const auto is_file = [&](const char* name) { return fs::is_regular_file(dir / name, ec); };
  // A complete set says which run wrote it; an incomplete one is refused
  // (the page itself may differ: it is what is written again).
  const std::string run = io::CheckRunOutputs(dir.string(), kReportFile);
  if (run == "tune") return RunKind::kTune;
  if (run == "pareto") return RunKind::kPareto;
  if (is_file("front.csv") && is_file("front.json")) return RunKind::kPareto;
  if (is_file("history.csv") && is_file("best.json")) return RunKind::kTune;
  if (is_file("trajectories.csv")) return RunKind::kSimulate;
  if (is_file("robustness.json") && is_file("scenarios.csv")) return RunKind::kRobustness;
  return std::nullopt;
}

std::string EscapeHtml(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string ScriptSafeJson(const std::string& json_text) {
  std::string out;
  out.reserve(json_text.size());
  // Inside JSON these characters only occur in strings, where \u escapes
  // mean the same; U+2028/2029 are left alone (JSON.parse accepts them).
  for (char c : json_text) {
    if (c == '<') {
      out += "\\u003c";
    } else if (c == '>') {
      out += "\\u003e";
    } else if (c == '&') {
      out += "\\u0026";
    } else {
      out += c;
    }
  }
  return out;
}

std::string ShellWord(const std::string& text) {
  const bool plain = !text.empty() && text.find_first_not_of(
                                          "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                          "0123456789/._-+:=,@%") == std::string::npos;
  if (plain) return text;
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

namespace {

std::string Page(const internal::PageData& page) {
  const json& d = page.data;
  std::ostringstream os;
  os << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
     // No request of any kind leaves the page: everything is inline.
     << "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; "
        "script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:\">\n"
     << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
     << "<title>" << EscapeHtml(d.at("title").get<std::string>()) << "</title>\n"
     << "<style>\n"
     << internal::ReportStyle() << "</style>\n</head>\n<body data-kind=\""
     << EscapeHtml(d.at("kind").get<std::string>()) << "\">\n<header><h1>"
     << EscapeHtml(d.at("title").get<std::string>()) << "</h1></header>\n";
  os << "<section id=\"warnings\"><h2>Warnings</h2>\n";
  if (page.warnings.empty()) {
    os << "<p class=\"none\">No warnings.</p>\n";
  } else {
    os << "<ul>\n";
    for (const std::string& w : page.warnings) os << "<li>" << EscapeHtml(w) << "</li>\n";
    os << "</ul>\n";
  }
  os << "</section>\n<main id=\"main\"><noscript>The figures need JavaScript; the data is in "
        "this directory's files.</noscript></main>\n";
  os << "<section id=\"provenance\"><h2>Provenance</h2>\n<table>\n";
  for (const json& row : d.at("provenance"))
    os << "<tr data-key=\"" << EscapeHtml(row.at("key").get<std::string>()) << "\"><th>"
       << EscapeHtml(row.at("key").get<std::string>()) << "</th><td>"
       << EscapeHtml(row.at("value").get<std::string>()) << "</td></tr>\n";
  os << "</table>\n</section>\n<div id=\"tooltip\" hidden></div>\n"
     << "<script type=\"application/json\" id=\"petune-data\">" << ScriptSafeJson(d.dump())
     << "</script>\n<script>\n"
     << internal::ReportScript() << "</script>\n</body>\n</html>\n";
  return os.str();
}

}  // namespace

Report BuildReport(const fs::path& dir, const ReportOptions& options) {
  const std::optional<RunKind> kind = options.kind ? options.kind : DetectRun(dir);
  if (!kind)
    throw InputError(dir.string(),
                     "not a petune output directory: expected the --out DIR of `petune "
                     "simulate` (trajectories.csv), `petune tune` (history.csv, best.json), "
                     "`petune pareto` (front.csv, front.json) or `petune robustness` "
                     "(robustness.json, scenarios.csv)");
  internal::PageData page;
  switch (*kind) {
    case RunKind::kPareto:
      page = internal::ParetoData(dir, options);
      break;
    case RunKind::kTune:
      page = internal::TuneData(dir, options);
      break;
    case RunKind::kRobustness:
      page = internal::RobustnessData(dir, options);
      break;
    case RunKind::kSimulate:
      page = internal::SimulateData(dir, options);
      break;
  }
  page.data["warnings"] = page.warnings;
  Report report;
  report.kind = *kind;
  report.html = Page(page);
  report.designs_simulated = page.designs_simulated;
  report.warnings = page.warnings;
  return report;
}

}  // namespace petune::report
