// Designs for the page: simulated again with recording (tune and pareto
// directories keep no trajectories) or read from a simulate directory, then
// downsampled so that a front of fifty points stays well under a few MB.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string_view>

#include "petune/core/channels.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/simulator.hpp"
#include "petune/io/problem_io.hpp"
#include "report_internal.hpp"

namespace petune::report::internal {

namespace fs = std::filesystem;
using nlohmann::json;

json Rounded(double value, int digits) {
  if (!std::isfinite(value)) return nullptr;
  char text[40];
  std::snprintf(text, sizeof text, "%.*g", digits, value);
  return std::strtod(text, nullptr);
}

namespace {

// At most `max_samples` indices of [0, n), evenly spread, the first and the
// last included.
std::vector<std::size_t> SampleIndices(std::size_t n, std::size_t max_samples) {
  std::vector<std::size_t> out;
  if (n == 0) return out;
  const std::size_t keep = std::max<std::size_t>(2, std::min(n, max_samples));
  if (keep >= n) {
    for (std::size_t k = 0; k < n; ++k) out.push_back(k);
    return out;
  }
  for (std::size_t k = 0; k < keep; ++k) out.push_back(k * (n - 1) / (keep - 1));
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// Appends rather than operator+ (GCC 12's -Wrestrict false positive on
// "literal" + std::string).
std::string Joined(std::initializer_list<std::string_view> parts) {
  std::string out;
  for (std::string_view p : parts) out.append(p);
  return out;
}

json Times(const std::vector<double>& times) {
  json out = json::array();
  for (double t : times) out.push_back(Rounded(t, 6));
  return out;
}

}  // namespace

json SimulatedDesign(const json& problem_json, std::size_t max_samples, const std::string& what,
                     std::vector<std::string>* warnings) {
  const Problem problem = io::ParseProblem(problem_json);
  RunOptions options;
  options.record_trajectories = true;
  options.record_event_times = true;
  const SimulationResult result = Simulator(problem).Simulate(options);
  json out = {{"status", SimulationStatusName(result.status)},
              {"message", result.message},
              {"messages", result.messages},
              {"t", json::array()},
              {"e_norm", json::array()},
              {"events", json::array()}};
  for (const RoundOffWarning& w : result.warnings)
    warnings->push_back(Joined({what, ": ", w.Message()}));
  if (result.status == SimulationStatus::kDiverged)
    warnings->push_back(Joined({what, ": the simulation diverged: ", result.message}));
  if (result.has_trajectories) {
    const Trajectories& tr = result.trajectories;
    const std::vector<std::size_t> keep = SampleIndices(tr.t.size(), max_samples);
    for (std::size_t k : keep) out["t"].push_back(Rounded(tr.t[k], 6));
    for (const Eigen::VectorXd& e : tr.e_norm) {
      json series = json::array();
      for (std::size_t k : keep)
        series.push_back(k < static_cast<std::size_t>(e.size()) ? Rounded(e[k], 4) : json());
      out["e_norm"].push_back(std::move(series));
    }
  }
  for (int c = 0; c < kChannelCount; ++c) {
    json channel = json::array();
    for (const std::vector<double>& times : result.events[c].times) channel.push_back(Times(times));
    out["events"].push_back(std::move(channel));
  }
  return out;
}

SimpleCsv ReadSimpleCsv(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), "cannot read it");
  SimpleCsv csv;
  std::string line;
  std::size_t number = 0;
  const auto split = [](const std::string& text) {
    std::vector<std::string> fields;
    std::size_t pos = 0;
    while (true) {
      const std::size_t comma = text.find(',', pos);
      fields.push_back(text.substr(pos, comma == std::string::npos ? comma : comma - pos));
      if (comma == std::string::npos) break;
      pos = comma + 1;
    }
    return fields;
  };
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (csv.header.empty()) {
      csv.header = split(line);
      continue;
    }
    std::vector<std::string> fields = split(line);
    if (fields.size() != csv.header.size())
      throw InputError(Joined({file.string(), ":", std::to_string(number)}),
                       Joined({"expected ", std::to_string(csv.header.size()), " fields, got ",
                               std::to_string(fields.size())}));
    csv.rows.push_back(std::move(fields));
  }
  if (csv.header.empty()) throw InputError(file.string(), "empty (no header)");
  return csv;
}

double CsvNumber(const std::string& field) {
  if (field.empty()) return std::nan("");
  char* end = nullptr;
  const double value = std::strtod(field.c_str(), &end);
  return end == field.c_str() + field.size() ? value : std::nan("");
}

json RecordedDesign(const fs::path& dir, std::size_t max_samples) {
  const SimpleCsv trajectories = ReadSimpleCsv(dir / "trajectories.csv");
  if (trajectories.header.empty() || trajectories.header[0] != "t")
    throw InputError((dir / "trajectories.csv").string(), "expected the first column to be 't'");
  // e<i>_norm columns, in follower order.
  std::vector<std::size_t> norm_columns;
  for (int i = 1;; ++i) {
    const auto it = std::find(trajectories.header.begin(), trajectories.header.end(),
                              Joined({"e", std::to_string(i), "_norm"}));
    if (it == trajectories.header.end()) break;
    norm_columns.push_back(static_cast<std::size_t>(it - trajectories.header.begin()));
  }
  if (norm_columns.empty())
    throw InputError((dir / "trajectories.csv").string(), "no e1_norm column");
  json out = {{"t", json::array()}, {"e_norm", json::array()}, {"events", json::array()}};
  const std::vector<std::size_t> keep = SampleIndices(trajectories.rows.size(), max_samples);
  for (std::size_t k : keep) out["t"].push_back(Rounded(CsvNumber(trajectories.rows[k][0]), 6));
  for (std::size_t column : norm_columns) {
    json series = json::array();
    for (std::size_t k : keep)
      series.push_back(Rounded(CsvNumber(trajectories.rows[k][column]), 4));
    out["e_norm"].push_back(std::move(series));
  }
  const std::size_t n = norm_columns.size();
  std::vector<std::vector<std::vector<double>>> events(kChannelCount,
                                                       std::vector<std::vector<double>>(n));
  const SimpleCsv csv = ReadSimpleCsv(dir / "events.csv");
  if (csv.header != std::vector<std::string>{"channel", "follower", "t"})
    throw InputError((dir / "events.csv").string(), "expected the header 'channel,follower,t'");
  for (const std::vector<std::string>& row : csv.rows) {
    const auto it = std::find_if(Channels().begin(), Channels().end(),
                                 [&](const ChannelInfo& info) { return info.name == row[0]; });
    const double follower = CsvNumber(row[1]);
    if (it == Channels().end() || !(follower >= 1 && follower <= static_cast<double>(n)))
      throw InputError((dir / "events.csv").string(),
                       Joined({"unknown channel or follower: ", row[0], ",", row[1]}));
    events[static_cast<std::size_t>(it - Channels().begin())]
          [static_cast<std::size_t>(follower) - 1]
              .push_back(CsvNumber(row[2]));
  }
  for (auto& channel : events) {
    json c = json::array();
    for (auto& times : channel) {
      std::sort(times.begin(), times.end());
      c.push_back(Times(times));
    }
    out["events"].push_back(std::move(c));
  }
  return out;
}

json FollowerCounts(const json& metrics) {
  json out = json::object();
  if (!metrics.is_object()) return out;
  for (const ChannelInfo& info : Channels()) {
    json counts = json::array();
    for (int i = 1;; ++i) {
      const std::string key = Joined({"events_", info.key, ".", std::to_string(i)});
      const auto it = metrics.find(key);
      if (it == metrics.end()) break;
      counts.push_back(*it);
    }
    if (!counts.empty()) out[std::string(info.name)] = std::move(counts);
  }
  return out;
}

}  // namespace petune::report::internal
