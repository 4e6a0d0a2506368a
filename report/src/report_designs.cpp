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

json SimulatedDesign(const json& problem_json, const ReportOptions& options,
                     const std::string& what, std::vector<std::string>* warnings) {
  const Problem problem = io::ParseProblem(problem_json);
  if (problem.system.N() > options.max_simulated_followers) {
    warnings->push_back(
        Joined({what, ": not simulated for the page (", std::to_string(problem.system.N()),
                " followers, more than ", std::to_string(options.max_simulated_followers), ")"}));
    return nullptr;
  }
  RunOptions run;
  run.record_trajectories = true;
  run.record_event_times = true;
  const SimulationResult result = Simulator(problem).Simulate(run);
  const std::size_t drawn =
      std::min<std::size_t>(static_cast<std::size_t>(problem.system.N()),
                            static_cast<std::size_t>(std::max(0, options.max_followers)));
  json out = {{"status", SimulationStatusName(result.status)},
              {"message", result.message},
              {"messages", result.messages},
              {"followers", problem.system.N()},
              {"t", json::array()},
              {"e_norm", json::array()},
              {"events", json::array()}};
  for (const RoundOffWarning& w : result.warnings)
    warnings->push_back(Joined({what, ": ", w.Message()}));
  if (result.status == SimulationStatus::kDiverged)
    warnings->push_back(Joined({what, ": the simulation diverged: ", result.message}));
  if (result.has_trajectories) {
    const Trajectories& tr = result.trajectories;
    const std::vector<std::size_t> keep = SampleIndices(tr.t.size(), options.max_samples);
    for (std::size_t k : keep) out["t"].push_back(Rounded(tr.t[k], 6));
    for (std::size_t i = 0; i < drawn && i < tr.e_norm.size(); ++i) {
      const Eigen::VectorXd& e = tr.e_norm[i];
      json series = json::array();
      for (std::size_t k : keep)
        series.push_back(k < static_cast<std::size_t>(e.size()) ? Rounded(e[k], 4) : json());
      out["e_norm"].push_back(std::move(series));
    }
  }
  for (int c = 0; c < kChannelCount; ++c) {
    json channel = json::array();
    for (std::size_t i = 0; i < drawn && i < result.events[c].times.size(); ++i)
      channel.push_back(Times(result.events[c].times[i]));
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

json RecordedDesign(const fs::path& dir, double t_end, const ReportOptions& options) {
  const fs::path file = dir / "trajectories.csv";
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), "cannot read it");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  for (std::size_t pos = 0;;) {
    const std::size_t comma = line.find(',', pos);
    header.push_back(line.substr(pos, comma == std::string::npos ? comma : comma - pos));
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  if (header.empty() || header[0] != "t")
    throw InputError(file.string(), "expected the first column to be 't'");
  // e<i>_norm columns of the followers drawn, in follower order.
  std::vector<std::size_t> norm_columns;
  int followers = 0;
  for (std::size_t c = 0; c < header.size(); ++c)
    if (header[c].size() > 6 && header[c][0] == 'e' &&
        header[c].compare(header[c].size() - 5, 5, "_norm") == 0)
      ++followers;
  for (int i = 1; i <= std::min(followers, options.max_followers); ++i) {
    const auto it =
        std::find(header.begin(), header.end(), Joined({"e", std::to_string(i), "_norm"}));
    if (it == header.end()) break;
    norm_columns.push_back(static_cast<std::size_t>(it - header.begin()));
  }
  if (norm_columns.empty()) throw InputError(file.string(), "no e1_norm column");
  json out = {{"followers", followers},
              {"t", json::array()},
              {"e_norm", json::array()},
              {"events", json::array()}};
  std::vector<json> series(norm_columns.size(), json::array());
  // One row per sampling interval of t_end / max_samples, the last row too.
  const double interval =
      t_end / static_cast<double>(std::max<std::size_t>(1, options.max_samples - 1));
  double next = 0.0;
  std::vector<double> fields;
  std::string last;
  const auto keep = [&](const std::string& row) {
    fields.clear();
    std::size_t pos = 0;
    const std::size_t wanted = norm_columns.back() + 1;
    while (fields.size() < wanted) {
      const std::size_t comma = row.find(',', pos);
      fields.push_back(
          CsvNumber(row.substr(pos, comma == std::string::npos ? comma : comma - pos)));
      if (comma == std::string::npos) break;
      pos = comma + 1;
    }
    if (fields.size() < wanted) throw InputError(file.string(), "a row has too few fields");
    out["t"].push_back(Rounded(fields[0], 6));
    for (std::size_t k = 0; k < norm_columns.size(); ++k)
      series[k].push_back(Rounded(fields[norm_columns[k]], 4));
  };
  bool last_kept = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const double t = CsvNumber(line.substr(0, line.find(',')));
    last_kept = t >= next;
    if (last_kept) {
      keep(line);
      next = t + interval * 0.999;
    }
    last = line;
  }
  if (!last.empty() && !last_kept) keep(last);
  for (json& s : series) out["e_norm"].push_back(std::move(s));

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
    if (it == Channels().end() || !(follower >= 1 && follower <= static_cast<double>(followers)))
      throw InputError((dir / "events.csv").string(),
                       Joined({"unknown channel or follower: ", row[0], ",", row[1]}));
    if (follower > static_cast<double>(n)) continue;  // not drawn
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

json FollowerCounts(const json& metrics, int max_followers) {
  json out = json::object();
  if (!metrics.is_object()) return out;
  for (const ChannelInfo& info : Channels()) {
    json counts = json::array();
    for (int i = 1; i <= max_followers; ++i) {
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
