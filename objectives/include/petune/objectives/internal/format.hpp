// Shared by petune's own targets (objectives, tuning), not part of the
// installed API: small formatting helpers of the writers (history.csv,
// front.csv, report.md, the robustness study, spec errors).
#pragma once

#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "petune/objectives/metrics.hpp"

namespace petune::objectives::internal {


// printf-style formatting of one number; "nan" for NaN.
inline std::string FormatNumber(double x, const char* format) {
  if (std::isnan(x)) return "nan";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, x);
  return buffer;
}

// One number for messages and reports: six significant digits unless told.
inline std::string Fmt(double x, const char* format = "%.6g") { return FormatNumber(x, format); }

// A JSON number, or null when not finite.
inline nlohmann::json NumberOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

// A named metric, NaN when absent.
inline double MetricOrNaN(const MetricValues& metrics, const std::string& name) {
  const auto it = metrics.find(name);
  return it == metrics.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
}

// Metrics as a JSON object (non-finite values as null).
inline nlohmann::json MetricsJson(const MetricValues& metrics) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : metrics) j[k] = NumberOrNull(v);
  return j;
}

}  // namespace petune::objectives::internal
