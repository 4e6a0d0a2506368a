#include <algorithm>
#include <cmath>

#include "petune/core/errors.hpp"
#include "petune/core/metric_table.hpp"
#include "petune/io/problem_io.hpp"
#include "plot_simulation.hpp"

namespace petune::cli::plots {

namespace fs = std::filesystem;

namespace {

// A positive decimal index ("12"), at most 10000; nothing otherwise.
std::optional<int> Index(const std::string& text) {
  if (text.empty() || text.size() > 5 || text.find_first_not_of("0123456789") != std::string::npos)
    return std::nullopt;
  const int value = std::stoi(text);
  if (value < 1 || value > 10000) return std::nullopt;
  return value;
}

// The columns of trajectories.csv (io/src/result_files.cpp): t,
// v_1..v_nv, then per follower i the components k of r<i>_k, y<i>_k, e<i>_k,
// u<i>_k, and e<i>_norm.
struct ColumnName {
  char signal = 0;    // 'r', 'y', 'e', 'u', or 'n' for e<i>_norm
  int follower = 0;   // 1-based
  int component = 0;  // 1-based; 0 for the norm
};

std::optional<ColumnName> ParseColumnName(const std::string& name) {
  const size_t underscore = name.find('_');
  if (name.size() < 4 || underscore == std::string::npos || underscore < 2) return std::nullopt;
  const char signal = name[0];
  if (signal != 'r' && signal != 'y' && signal != 'e' && signal != 'u') return std::nullopt;
  const std::optional<int> follower = Index(name.substr(1, underscore - 1));
  if (!follower) return std::nullopt;
  const std::string rest = name.substr(underscore + 1);
  if (signal == 'e' && rest == "norm") return ColumnName{'n', *follower, 0};
  const std::optional<int> component = Index(rest);
  if (!component) return std::nullopt;
  return ColumnName{signal, *follower, *component};
}

std::vector<FollowerColumns> TrajectoryLayout(const Csv& csv) {
  if (csv.header.empty() || csv.header[0] != "t") {
    throw InputError(csv.file, "expected the first column to be 't'");
  }
  std::vector<FollowerColumns> followers;
  for (size_t c = 1; c < csv.header.size(); ++c) {
    const std::optional<ColumnName> column = ParseColumnName(csv.header[c]);
    if (!column) continue;
    if (static_cast<int>(followers.size()) < column->follower) followers.resize(column->follower);
    FollowerColumns& f = followers[column->follower - 1];
    if (column->signal == 'n') {
      f.e_norm = static_cast<int>(c);
      continue;
    }
    std::vector<int>& columns = column->signal == 'r'   ? f.r
                                : column->signal == 'y' ? f.y
                                : column->signal == 'e' ? f.e
                                                        : f.u;
    if (static_cast<int>(columns.size()) < column->component) {
      columns.resize(column->component, -1);
    }
    columns[column->component - 1] = static_cast<int>(c);
  }
  if (followers.empty()) throw InputError(csv.file, "no follower columns (r1_1, y1_1, ...)");
  for (size_t i = 0; i < followers.size(); ++i) {
    const FollowerColumns& f = followers[i];
    const auto complete = [](const std::vector<int>& v) {
      return !v.empty() && std::find(v.begin(), v.end(), -1) == v.end();
    };
    if (!complete(f.r) || !complete(f.y) || !complete(f.e) || !complete(f.u) || f.e_norm < 0) {
      throw InputError(csv.file, "incomplete columns for follower " + std::to_string(i + 1));
    }
  }
  return followers;
}

EventTimes ReadEvents(const fs::path& file, int n_followers) {
  const Csv csv = ReadCsv(file);
  if (csv.header != std::vector<std::string>{"channel", "follower", "t"}) {
    throw InputError(csv.file, "expected the header 'channel,follower,t'");
  }
  EventTimes times;
  for (auto& channel : times) channel.resize(n_followers);
  for (size_t row = 0; row < csv.rows.size(); ++row) {
    const std::string& name = csv.rows[row][0];
    const auto it = std::find_if(Channels().begin(), Channels().end(),
                                 [&](const ChannelInfo& info) { return info.name == name; });
    const std::string where = csv.file + ":" + std::to_string(csv.lines[row]);
    if (it == Channels().end()) throw InputError(where, "unknown channel '" + name + "'");
    const double follower = Number(csv, row, 1);
    if (follower != std::floor(follower) || follower < 1 || follower > n_followers) {
      throw InputError(
          where, "follower " + csv.rows[row][1] + " is not in 1.." + std::to_string(n_followers));
    }
    times[it - Channels().begin()][static_cast<size_t>(follower) - 1].push_back(
        Number(csv, row, 2));
  }
  for (auto& channel : times) {
    for (auto& follower : channel) std::sort(follower.begin(), follower.end());
  }
  return times;
}

// design.T and design.followers[i].Ts (an array of N objects as written by
// petune, or one shared object).
Sampling ReadSampling(const nlohmann::json& problem, int n_followers) {
  Sampling s;
  s.Ts.resize(n_followers);
  const nlohmann::json* design = Find(problem, "design");
  if (design == nullptr) return s;
  s.T = NumberAt(*design, "T");
  const nlohmann::json* followers = Find(*design, "followers");
  if (followers == nullptr) return s;
  for (int i = 0; i < n_followers; ++i) {
    if (followers->is_array() && i < static_cast<int>(followers->size())) {
      s.Ts[i] = NumberAt((*followers)[i], "Ts");
    } else if (followers->is_object()) {
      s.Ts[i] = NumberAt(*followers, "Ts");
    }
  }
  return s;
}

}  // namespace

SimulationData ReadSimulationData(const fs::path& dir) {
  SimulationData d;
  d.dir = fs::absolute(dir).lexically_normal();
  for (const char* name : {"trajectories.csv", "events.csv", "summary.json", "problem.json"}) {
    if (!IsFile(d.dir / name)) {
      throw InputError(dir.string(), std::string("not a complete simulate directory: no ") + name);
    }
  }
  d.trajectories = ReadCsv(d.dir / "trajectories.csv");
  d.followers = TrajectoryLayout(d.trajectories);
  if (d.trajectories.rows.empty()) {
    throw InputError((d.dir / "trajectories.csv").string(), "no samples");
  }
  for (size_t row = 0; row < d.trajectories.rows.size(); ++row) {
    d.t_end = std::max(d.t_end, Number(d.trajectories, row, 0));
  }
  if (!(d.t_end > 0.0)) d.t_end = 1.0;
  d.events = ReadEvents(d.dir / "events.csv", N(d));

  const nlohmann::json summary = io::ReadJsonFile((d.dir / "summary.json").string());
  d.tolerance = NumberAt(summary, "tolerance").value_or(std::numeric_limits<double>::quiet_NaN());
  if (const nlohmann::json* metrics = Find(summary, "metrics")) {
    d.convergence_time = NumberAt(*metrics, MetricKey(MetricId::kConvergenceTime).c_str());
  }
  const nlohmann::json problem = io::ReadJsonFile((d.dir / "problem.json").string());
  d.sampling = ReadSampling(problem, N(d));
  return d;
}

int N(const SimulationData& d) { return static_cast<int>(d.followers.size()); }

int Components(const SimulationData& d, std::vector<int> FollowerColumns::*signal) {
  size_t k = 0;
  for (const FollowerColumns& f : d.followers) k = std::max(k, (f.*signal).size());
  return static_cast<int>(k);
}

bool SameColumn(const SimulationData& d, int a, int b) {
  if (a == b) return true;
  for (size_t row = 0; row < d.trajectories.rows.size(); ++row) {
    const double x = Number(d.trajectories, row, a), y = Number(d.trajectories, row, b);
    if (!(std::abs(x - y) <= 1e-9 * (1.0 + std::abs(x)))) return false;
  }
  return true;
}

}  // namespace petune::cli::plots
