#include "plots.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <sstream>
#include <utility>

#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/io/problem_io.hpp"

namespace petune::cli::plots {

namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------- reading

struct Csv {
  std::string file;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<size_t> lines;  // 1-based line number of each row
};

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields(1);
  for (char c : line) {
    if (c == ',') {
      fields.emplace_back();
    } else if (c != '\r') {
      fields.back() += c;
    }
  }
  return fields;
}

Csv ReadCsv(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), "cannot open");
  Csv csv;
  csv.file = file.string();
  std::string line;
  if (!std::getline(in, line) || line.empty()) {
    throw InputError(csv.file, "empty file (expected a header line)");
  }
  csv.header = SplitCsvLine(line);
  size_t number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line == "\r") continue;
    std::vector<std::string> fields = SplitCsvLine(line);
    if (fields.size() != csv.header.size()) {
      throw InputError(csv.file + ":" + std::to_string(number),
                       "expected " + std::to_string(csv.header.size()) + " fields, found " +
                           std::to_string(fields.size()));
    }
    csv.rows.push_back(std::move(fields));
    csv.lines.push_back(number);
  }
  return csv;
}

double Number(const Csv& csv, size_t row, size_t column) {
  const std::string& text = csv.rows[row][column];
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) {
    throw InputError(csv.file + ":" + std::to_string(csv.lines[row]),
                     "column '" + csv.header[column] + "': not a number: '" + text + "'");
  }
  return value;
}

// Column indices (0-based) of one follower in trajectories.csv, by component.
struct FollowerColumns {
  std::vector<int> r, y, e, u;
  int e_norm = -1;
};

// trajectories.csv: t, v_1..v_nv, then per follower r<i>_k, y<i>_k, e<i>_k,
// u<i>_k, e<i>_norm (core/io/src/result_files.cpp).
std::vector<FollowerColumns> TrajectoryLayout(const Csv& csv) {
  if (csv.header.empty() || csv.header[0] != "t") {
    throw InputError(csv.file, "expected the first column to be 't'");
  }
  static const std::regex component("^([ryeu])([0-9]+)_([0-9]+)$");
  static const std::regex norm("^e([0-9]+)_norm$");
  std::vector<FollowerColumns> followers;
  const auto follower = [&](const std::string& index) -> FollowerColumns& {
    const int i = std::stoi(index);
    if (i < 1 || i > 10000) throw InputError(csv.file, "bad follower index " + index);
    if (static_cast<int>(followers.size()) < i) followers.resize(i);
    return followers[i - 1];
  };
  for (size_t c = 1; c < csv.header.size(); ++c) {
    const std::string& name = csv.header[c];
    std::smatch m;
    if (std::regex_match(name, m, component)) {
      FollowerColumns& f = follower(m[2].str());
      std::vector<int>& columns = m[1] == "r" ? f.r : m[1] == "y" ? f.y : m[1] == "e" ? f.e : f.u;
      const int k = std::stoi(m[3].str());
      if (k < 1 || k > 10000) throw InputError(csv.file, "bad component in column '" + name + "'");
      if (static_cast<int>(columns.size()) < k) columns.resize(k, -1);
      columns[k - 1] = static_cast<int>(c);
    } else if (std::regex_match(name, m, norm)) {
      follower(m[1].str()).e_norm = static_cast<int>(c);
    }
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

// Channel names as written in events.csv (petune::ChannelName).
constexpr std::array<const char*, 3> kChannels = {"PETM-A", "PETM-B", "PETM-C"};
constexpr std::array<const char*, 3> kChannelFiles = {"events_petm_a.csv", "events_petm_b.csv",
                                                      "events_petm_c.csv"};
constexpr std::array<const char*, 3> kChannelRoles = {
    "agent-to-agent broadcasts", "sensor-to-controller (y_{m,i})", "controller-to-actuator (u_i)"};

// times[channel][follower - 1], sorted.
using EventTimes = std::array<std::vector<std::vector<double>>, 3>;

EventTimes ReadEvents(const fs::path& file, int n_followers) {
  const Csv csv = ReadCsv(file);
  if (csv.header != std::vector<std::string>{"channel", "follower", "t"}) {
    throw InputError(csv.file, "expected the header 'channel,follower,t'");
  }
  EventTimes times;
  for (auto& channel : times) channel.resize(n_followers);
  for (size_t row = 0; row < csv.rows.size(); ++row) {
    const std::string& name = csv.rows[row][0];
    const auto it = std::find(kChannels.begin(), kChannels.end(), name);
    const std::string where = csv.file + ":" + std::to_string(csv.lines[row]);
    if (it == kChannels.end()) throw InputError(where, "unknown channel '" + name + "'");
    const double follower = Number(csv, row, 1);
    if (follower != std::floor(follower) || follower < 1 || follower > n_followers) {
      throw InputError(
          where, "follower " + csv.rows[row][1] + " is not in 1.." + std::to_string(n_followers));
    }
    times[it - kChannels.begin()][static_cast<size_t>(follower) - 1].push_back(Number(csv, row, 2));
  }
  for (auto& channel : times) {
    for (auto& follower : channel) std::sort(follower.begin(), follower.end());
  }
  return times;
}

const nlohmann::json* Find(const nlohmann::json& object, const char* key) {
  if (!object.is_object()) return nullptr;
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

std::optional<double> NumberAt(const nlohmann::json& object, const char* key) {
  const nlohmann::json* value = Find(object, key);
  if (value == nullptr || !value->is_number()) return std::nullopt;
  return value->get<double>();
}

// Sampling periods: design.T and design.followers[i].Ts (an array of N
// objects as written by petune, or one shared object).
struct Sampling {
  std::optional<double> T;
  std::vector<std::optional<double>> Ts;  // per follower
};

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

// ---------------------------------------------------------------- writing

std::string Num(double value) {
  std::ostringstream os;
  os << std::setprecision(12) << value;
  return os.str();
}

// Short human form, e.g. "0.01", "4.58".
std::string Short(double value) {
  std::ostringstream os;
  os << std::setprecision(3) << value;
  return os.str();
}

// Tableau-10 colours; followers beyond 10 reuse them with another dash type.
constexpr std::array<const char*, 10> kColors = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                                 "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
                                                 "#bcbd22", "#17becf"};
constexpr int kReferenceStyle = 101;  // leader reference / sampling period: black dashed
constexpr int kToleranceStyle = 102;  // tolerance: red dashed
constexpr int kMarkerStyle = 103;     // convergence time: grey dotted

// Vertical stack of panels sharing left/right margins (screen coordinates),
// the key in the right margin.
struct Layout {
  int width = 1000;
  int height = 600;
  int panels = 1;
  int top_px = 50;            // main title
  int bottom_px = 55;         // x tic labels and label of the bottom panel
  int gap_px = 75;            // x tic labels of a panel + title of the next one
  bool panel_titles = false;  // each panel has its own title (28 px more on top)
  double left = 0.09;
  double right = 0.80;
};

class Script {
 public:
  Script(const FigureContext& context, const std::string& figure, const std::string& source,
         const Layout& layout)
      : layout_(layout) {
    const char* extension = context.format == Format::kSvg ? "svg" : "png";
    os_ << "# " << figure << "." << extension << " — generated by `petune plot` from\n# " << source
        << "\n# Re-draw with: gnuplot " << figure << ".gp\n";
    os_ << "reset session\n";
    const std::string size = std::to_string(layout.width) + "," + std::to_string(layout.height);
    if (context.format == Format::kSvg) {
      os_ << "set terminal svg size " << size
          << " dynamic enhanced font 'Sans,12' background '#ffffff'\n";
    } else {
      os_ << "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
          << "  set terminal pngcairo size " << size
          << " enhanced font 'Sans,11' linewidth 1.2 background '#ffffff'\n"
          << "} else {\n"
          << "  set terminal png size " << size << " enhanced background '#ffffff'\n"
          << "}\n";
    }
    os_ << "set output " << GnuplotString((context.fig_dir / (figure + "." + extension)).string())
        << "\n";
    os_ << "set datafile separator comma\n";
    for (size_t i = 0; i < 30; ++i) {
      os_ << "set linetype " << i + 1 << " lc rgb '" << kColors[i % kColors.size()]
          << "' lw 1.6 dt " << 1 + i / kColors.size() << " pt 7 ps 0.6\n";
    }
    os_ << "set linetype " << kReferenceStyle << " lc rgb '#000000' lw 2 dt (8,6)\n";
    os_ << "set linetype " << kToleranceStyle << " lc rgb '#c00000' lw 1.4 dt (4,4)\n";
    os_ << "set linetype " << kMarkerStyle << " lc rgb '#606060' lw 1.2 dt (2,4)\n";
    os_ << "set grid lc rgb '#d0d0d0' lw 0.8\n";
    // The key in the right margin, at the same place in every panel.
    os_ << "set key at screen " << Num(layout.right + 0.015)
        << ", graph 1 left top vertical Left reverse samplen 2.5 spacing 1.1 nobox\n";
    if (layout.panels > 1) os_ << "set multiplot\n";
  }

  std::ostream& out() { return os_; }

  // Margins of panel j (0 = top), its title, and the figure's title (drawn
  // once, as a label at the top of the canvas).
  void Panel(int j, const std::string& main_title, const std::string& panel_title = "") {
    const Layout& l = layout_;
    const double h = l.height;
    const int top_px = l.top_px + (l.panel_titles ? 28 : 0);
    const double usable = h - top_px - l.bottom_px - l.gap_px * (l.panels - 1);
    const double panel = usable / l.panels;
    const double top = h - top_px - j * (panel + l.gap_px);
    os_ << "\n# ---- panel " << j + 1 << "\n";
    os_ << "set lmargin at screen " << Num(l.left) << "; set rmargin at screen " << Num(l.right)
        << "\n";
    os_ << "set tmargin at screen " << Num(top / h) << "; set bmargin at screen "
        << Num((top - panel) / h) << "\n";
    os_ << "unset label 1\n";
    if (j == 0) {
      os_ << "set label 1 " << GnuplotString(main_title) << " at screen "
          << Num(0.5 * (l.left + l.right)) << ", screen " << Num(1.0 - 0.5 * l.top_px / h)
          << " center font ',14'\n";
    }
    if (panel_title.empty()) {
      os_ << "unset title\n";
    } else {
      os_ << "set title " << GnuplotString(panel_title) << "\n";
    }
  }

  std::string Finish() {
    if (layout_.panels > 1) os_ << "unset multiplot\n";
    os_ << "set output\n";
    return os_.str();
  }

 private:
  Layout layout_;
  std::ostringstream os_;
};

// `plot` over clauses joined with ", \\\n".
std::string PlotCommand(const std::vector<std::string>& clauses) {
  std::string out = "plot ";
  for (size_t i = 0; i < clauses.size(); ++i) {
    if (i > 0) out += ", \\\n     ";
    out += clauses[i];
  }
  return out + "\n";
}

struct SimulationData {
  fs::path dir;
  Csv trajectories;
  std::vector<FollowerColumns> followers;
  EventTimes events;
  Sampling sampling;
  double tolerance = std::numeric_limits<double>::quiet_NaN();
  std::optional<double> convergence_time;
  std::string status;
  double t_end = 0.0;
  bool petm_c = false;
};

int N(const SimulationData& d) { return static_cast<int>(d.followers.size()); }

// Largest number of components of a signal across followers.
int Components(const SimulationData& d, std::vector<int> FollowerColumns::*signal) {
  size_t k = 0;
  for (const FollowerColumns& f : d.followers) k = std::max(k, (f.*signal).size());
  return static_cast<int>(k);
}

// Whether column a equals column b on every row (the followers share the
// leader's reference).
bool SameColumn(const SimulationData& d, int a, int b) {
  if (a == b) return true;
  for (size_t row = 0; row < d.trajectories.rows.size(); ++row) {
    const double x = Number(d.trajectories, row, a), y = Number(d.trajectories, row, b);
    if (!(std::abs(x - y) <= 1e-9 * (1.0 + std::abs(x)))) return false;
  }
  return true;
}

std::string Title(const std::string& text) { return "title " + GnuplotString(text); }

std::string DataVar() { return "data"; }

void DeclareData(Script& s, const fs::path& file) {
  s.out() << "data = " << GnuplotString(file.string()) << "\n";
  s.out() << "set datafile columnheaders\n";
}

std::string Subscript(int k, int components) {
  return components > 1 ? " (component " + std::to_string(k) + ")" : "";
}

// Time-series figure with one panel per component of `signal` (y or u).
std::string SignalFigure(const SimulationData& d, const FigureContext& context,
                         const std::string& figure, std::vector<int> FollowerColumns::*signal,
                         const std::string& title, const std::string& ylabel, bool reference) {
  const int K = Components(d, signal);
  Layout layout;
  layout.panels = K;
  layout.height = K == 1 ? 600 : 150 + 330 * K;
  layout.panel_titles = K > 1;
  Script s(context, figure, d.dir.string(), layout);
  DeclareData(s, d.dir / "trajectories.csv");
  s.out() << "set xrange [0:" << Num(d.t_end) << "]\n";
  s.out() << "set ylabel " << GnuplotString(ylabel) << "\n";
  s.out() << "set xzeroaxis lt -1 lw 0.8\n";
  for (int k = 0; k < K; ++k) {
    s.Panel(k, title, K > 1 ? "component " + std::to_string(k + 1) : "");
    s.out() << (k == K - 1 ? "set xlabel 't [s]'\n" : "unset xlabel\n");
    std::vector<std::string> clauses;
    for (int i = 0; i < N(d); ++i) {
      const std::vector<int>& columns = d.followers[i].*signal;
      if (k >= static_cast<int>(columns.size())) continue;
      clauses.push_back(DataVar() + " using 1:" + std::to_string(columns[k] + 1) +
                        " with lines lt " + std::to_string(i + 1) + " " +
                        Title("follower " + std::to_string(i + 1)));
    }
    if (reference) {
      // One leader reference when every follower tracks the same -F_i v.
      std::vector<int> refs;
      for (const FollowerColumns& f : d.followers) {
        if (k < static_cast<int>(f.r.size())) refs.push_back(f.r[k]);
      }
      const bool shared = std::all_of(refs.begin(), refs.end(),
                                      [&](int c) { return SameColumn(d, refs.front(), c); });
      if (shared && !refs.empty()) {
        clauses.push_back(DataVar() + " using 1:" + std::to_string(refs.front() + 1) +
                          " with lines lt " + std::to_string(kReferenceStyle) + " " +
                          Title("leader reference"));
      } else {
        for (int i = 0; i < N(d); ++i) {
          if (k >= static_cast<int>(d.followers[i].r.size())) continue;
          clauses.push_back(DataVar() + " using 1:" + std::to_string(d.followers[i].r[k] + 1) +
                            " with lines lt " + std::to_string(i + 1) + " dt (8,6) lw 1 " +
                            Title("reference r_" + std::to_string(i + 1)));
        }
      }
    }
    s.out() << PlotCommand(clauses);
  }
  return s.Finish();
}

std::string ConvergenceText(const SimulationData& d) {
  const std::string tol = Short(d.tolerance);
  if (d.convergence_time) {
    return "max_i |e_i| < " + tol + " from t_c = " + Short(*d.convergence_time) + " s on";
  }
  return "max_i |e_i| did not stay below " + tol + " before the horizon";
}

std::string ErrorsFigure(const SimulationData& d, const FigureContext& context) {
  const int K = Components(d, &FollowerColumns::e);
  Layout layout;
  layout.panels = 2;
  layout.height = 800;
  layout.panel_titles = true;
  Script s(context, "errors", d.dir.string(), layout);
  DeclareData(s, d.dir / "trajectories.csv");
  const std::string title = "Regulation errors e_i  (" + ConvergenceText(d) + ")";
  s.out() << "set xrange [0:" << Num(d.t_end) << "]\n";
  s.out() << "tol = " << Num(d.tolerance) << "\n";
  if (d.convergence_time) {
    s.out() << "tc = " << Num(*d.convergence_time) << "\n";
    s.out() << "set arrow 1 from tc, graph 0 to tc, graph 1 nohead lt " << kMarkerStyle
            << " front\n";
    s.out() << "set label 2 " << GnuplotString("t_c = " + Short(*d.convergence_time) + " s")
            << " at tc, graph 0.92 offset 0.6,0 left front\n";
  }

  // Panel 1: e_i, linear.
  s.Panel(0, title, "e_i (linear scale)");
  s.out() << "unset xlabel\nset ylabel 'e_i'\n"
          << "set xzeroaxis lt -1 lw 0.8\n";
  std::vector<std::string> clauses;
  for (int i = 0; i < N(d); ++i) {
    const std::vector<int>& e = d.followers[i].e;
    for (size_t k = 0; k < e.size(); ++k) {
      std::string label = "follower " + std::to_string(i + 1) + Subscript(k + 1, K);
      clauses.push_back(DataVar() + " using 1:" + std::to_string(e[k] + 1) + " with lines lt " +
                        std::to_string(i + 1) + (k > 0 ? " dt " + std::to_string(k + 1) : "") +
                        " " + Title(label));
    }
  }
  if (K == 1) {
    clauses.push_back("tol with lines lt " + std::to_string(kToleranceStyle) + " " +
                      Title("±tolerance " + Short(d.tolerance)));
    clauses.push_back("-tol with lines lt " + std::to_string(kToleranceStyle) + " notitle");
  }
  s.out() << PlotCommand(clauses);

  // Panel 2: |e_i|, log scale; bounded below so zero crossings don't
  // stretch the axis over many decades.
  double max_norm = 0.0;
  for (const FollowerColumns& f : d.followers) {
    for (size_t row = 0; row < d.trajectories.rows.size(); ++row) {
      const double value = Number(d.trajectories, row, f.e_norm);
      if (std::isfinite(value)) max_norm = std::max(max_norm, value);
    }
  }
  s.Panel(1, title, "|e_i| (log scale)");
  s.out() << "set xlabel 't [s]'\nset ylabel '|e_i|'\n"
          << "unset xzeroaxis\nset logscale y\nset format y '10^{%L}'\n";
  if (max_norm > 0.0) {
    const double low = std::min(max_norm * 1e-6,
                                std::isfinite(d.tolerance) ? d.tolerance / 100.0 : max_norm * 1e-6);
    s.out() << "set yrange [" << Num(low) << ":" << Num(max_norm * 3.0) << "]\n";
  }
  clauses.clear();
  for (int i = 0; i < N(d); ++i) {
    clauses.push_back(DataVar() + " using 1:" + std::to_string(d.followers[i].e_norm + 1) +
                      " with lines lt " + std::to_string(i + 1) + " " +
                      Title("follower " + std::to_string(i + 1)));
  }
  clauses.push_back("tol with lines lt " + std::to_string(kToleranceStyle) + " " +
                    Title("tolerance " + Short(d.tolerance)));
  s.out() << PlotCommand(clauses);
  return s.Finish();
}

std::vector<int> ChannelsWithEvents(const SimulationData& d) {
  std::vector<int> channels;
  for (int ch = 0; ch < 3; ++ch) {
    for (const auto& times : d.events[ch]) {
      if (!times.empty()) {
        channels.push_back(ch);
        break;
      }
    }
  }
  return channels;
}

size_t Count(const SimulationData& d, int channel) {
  size_t total = 0;
  for (const auto& times : d.events[channel]) total += times.size();
  return total;
}

// "T = 0.01 s" / "T_s = 0.01 s" (or a range) for a channel's period.
std::string PeriodText(const SimulationData& d, int channel) {
  if (channel == 0) return d.sampling.T ? "T = " + Short(*d.sampling.T) + " s" : "";
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const auto& ts : d.sampling.Ts) {
    if (!ts) continue;
    low = std::min(low, *ts);
    high = std::max(high, *ts);
  }
  if (!(low <= high)) return "";
  if (low == high) return "T_s = " + Short(low) + " s";
  return "T_{s,i} = " + Short(low) + "…" + Short(high) + " s";
}

std::string ChannelTitle(const SimulationData& d, int channel) {
  std::string title = std::string(kChannels[channel]) + ": " + kChannelRoles[channel] + ", " +
                      std::to_string(Count(d, channel)) + " triggers";
  const std::string period = PeriodText(d, channel);
  if (!period.empty()) title += ", checked every " + period;
  return title;
}

std::string EventsFigure(const SimulationData& d, const FigureContext& context) {
  const std::vector<int> channels = ChannelsWithEvents(d);
  Layout layout;
  layout.panels = std::max<int>(1, static_cast<int>(channels.size()));
  layout.left = 0.15;
  layout.right = 0.96;
  layout.panel_titles = true;
  const int panel_px = std::max(150, 28 * N(d) + 60);
  layout.height = layout.top_px + layout.bottom_px + layout.panels * panel_px +
                  (layout.panels - 1) * layout.gap_px;
  Script s(context, "events", d.dir.string(), layout);
  const std::string title = "Trigger instants per channel and follower (t > 0)";
  s.out() << "set xrange [0:" << Num(d.t_end) << "]\n";
  s.out() << "set yrange [" << N(d) + 0.6 << ":0.4]\nunset key\nset grid noytics\n";
  s.out() << "set ytics (";
  for (int i = 0; i < N(d); ++i) {
    s.out() << (i > 0 ? ", " : "") << GnuplotString("follower " + std::to_string(i + 1)) << " "
            << i + 1;
  }
  s.out() << ")\n";
  if (channels.empty()) {
    s.Panel(0, title);
    s.out() << "set xlabel 't [s]'\nset label 3 'no triggers recorded on any channel' at graph "
               "0.5, graph 0.5 center\n"
            << "plot 1/0 notitle\n";
    return s.Finish();
  }
  for (size_t j = 0; j < channels.size(); ++j) {
    const int ch = channels[j];
    s.Panel(static_cast<int>(j), title, ChannelTitle(d, ch));
    s.out() << (j + 1 == channels.size() ? "set xlabel 't [s]'\n" : "unset xlabel\n");
    s.out() << "file = " << GnuplotString((context.fig_dir / kChannelFiles[ch]).string()) << "\n";
    s.out() << "set datafile columnheaders\n";
    std::vector<std::string> clauses;
    for (int i = 0; i < N(d); ++i) {
      if (d.events[ch][i].empty()) continue;
      const std::string f = std::to_string(i + 1);
      clauses.push_back("file using 2:($1==" + f + " ? " + f +
                        "-0.36 : 1/0):(0):(0.72) with "
                        "vectors nohead lt " +
                        f + " lw 1.2 notitle");
    }
    s.out() << PlotCommand(clauses);
  }
  return s.Finish();
}

std::string InterEventFigure(const SimulationData& d, const FigureContext& context) {
  const std::vector<int> channels = ChannelsWithEvents(d);
  Layout layout;
  layout.panels = std::max<int>(1, static_cast<int>(channels.size()));
  layout.height = layout.panels == 1 ? 600 : 120 + 300 * layout.panels;
  layout.panel_titles = true;
  Script s(context, "inter_event", d.dir.string(), layout);
  const std::string title =
      "Inter-event times per channel and follower (plotted at the later trigger)";
  s.out() << "set xrange [0:" << Num(d.t_end) << "]\n";
  s.out() << "set logscale y\nset ylabel 'inter-event time [s]'\n";
  if (channels.empty()) {
    s.Panel(0, title);
    s.out() << "unset logscale y\nset xlabel 't [s]'\n"
            << "set label 3 'no triggers recorded on any channel' at graph 0.5, graph 0.5 center\n"
            << "plot 1/0 notitle\n";
    return s.Finish();
  }
  for (size_t j = 0; j < channels.size(); ++j) {
    const int ch = channels[j];
    // y range: a bit below the smallest of period and intervals, above the largest.
    double low = std::numeric_limits<double>::infinity(), high = 0.0;
    for (int i = 0; i < N(d); ++i) {
      double previous = 0.0;
      for (double t : d.events[ch][i]) {
        if (t - previous > 0.0) {
          low = std::min(low, t - previous);
          high = std::max(high, t - previous);
        }
        previous = t;
      }
      const std::optional<double>& period = ch == 0 ? d.sampling.T : d.sampling.Ts[i];
      if (period && *period > 0.0) {
        low = std::min(low, *period);
        high = std::max(high, *period);
      }
    }
    s.Panel(static_cast<int>(j), title, ChannelTitle(d, ch));
    s.out() << (j + 1 == channels.size() ? "set xlabel 't [s]'\n" : "unset xlabel\n");
    if (low <= high && low > 0.0) {
      s.out() << "set yrange [" << Num(low / 1.6) << ":" << Num(high * 1.6) << "]\n";
    }
    s.out() << "file = " << GnuplotString((context.fig_dir / kChannelFiles[ch]).string()) << "\n";
    s.out() << "set datafile columnheaders\n";
    std::vector<std::string> clauses;
    for (int i = 0; i < N(d); ++i) {
      if (d.events[ch][i].empty()) continue;
      const std::string f = std::to_string(i + 1);
      clauses.push_back("file using 2:($1==" + f + " ? $3 : 1/0) with points lt " + f + " " +
                        Title("follower " + f));
    }
    // Reference: the channel's sampling period (the smallest possible interval).
    int tag = 10;  // labels 10.. name the periods when they differ per follower
    if (ch == 0) {
      if (d.sampling.T) {
        clauses.push_back(Num(*d.sampling.T) + " with lines lt " + std::to_string(kReferenceStyle) +
                          " " + Title("T = " + Short(*d.sampling.T) + " s"));
      }
    } else {
      std::vector<double> distinct;
      for (const auto& ts : d.sampling.Ts) {
        if (ts && std::find(distinct.begin(), distinct.end(), *ts) == distinct.end()) {
          distinct.push_back(*ts);
        }
      }
      // One line per distinct period; when they differ, each line is labelled
      // in the plot with its value and followers (the key has no room).
      for (double ts : distinct) {
        if (distinct.size() == 1) {
          clauses.push_back(Num(ts) + " with lines lt " + std::to_string(kReferenceStyle) + " " +
                            Title("T_s = " + Short(ts) + " s"));
          break;
        }
        std::string who;
        for (int i = 0; i < N(d); ++i) {
          if (d.sampling.Ts[i] == ts) who += (who.empty() ? "" : ", ") + std::to_string(i + 1);
        }
        s.out() << "set label " << tag++ << " "
                << GnuplotString("T_s = " + Short(ts) + " s (follower" +
                                 (who.find(',') == std::string::npos ? " " : "s ") + who + ")")
                << " at graph 0.99, first " << Num(ts) << " right offset 0,0.7 front\n";
        clauses.push_back(Num(ts) + " with lines lt " + std::to_string(kReferenceStyle) + " " +
                          (tag == 11 ? Title("T_{s,i} (periods)") : "notitle"));
      }
    }
    s.out() << PlotCommand(clauses);
    for (int t = 10; t < tag; ++t) s.out() << "unset label " << t << "\n";
  }
  return s.Finish();
}

// events_petm_<x>.csv: follower, t, inter_event (time since the previous
// trigger of the same follower on that channel; the first interval counts
// from t = 0, where every channel transmits).
std::string ChannelEventsCsv(const SimulationData& d, int channel) {
  std::ostringstream os;
  os << std::setprecision(17);
  os << "follower,t,inter_event\n";
  for (int i = 0; i < N(d); ++i) {
    double previous = 0.0;
    for (double t : d.events[channel][i]) {
      os << i + 1 << "," << t << "," << t - previous << "\n";
      previous = t;
    }
  }
  return os.str();
}

bool IsFile(const fs::path& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

bool Exists(const fs::path& path) {
  std::error_code ec;
  return fs::exists(path, ec);
}

}  // namespace

std::string GnuplotString(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    out += c;
    if (c == '\'') out += '\'';
  }
  return out + "'";
}

namespace {

std::string ParetoTerminal(const FigureContext& context, const std::string& figure) {
  const char* extension = context.format == Format::kSvg ? "svg" : "png";
  std::ostringstream os;
  os << "# " << figure << "." << extension << " — generated by `petune plot`\nreset session\n";
  if (context.format == Format::kSvg) {
    os << "set terminal svg size 900,620 dynamic enhanced font 'Sans,12' background '#ffffff'\n";
  } else {
    os << "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
       << "  set terminal pngcairo size 900,620 enhanced font 'Sans,11' linewidth 1.2 "
          "background '#ffffff'\n} else {\n  set terminal png size 900,620 enhanced "
          "background '#ffffff'\n}\n";
  }
  os << "set output " << GnuplotString((context.fig_dir / (figure + "." + extension)).string())
     << "\nset termoption noenhanced\nset datafile separator comma\n"
     << "set grid lc rgb '#d0d0d0' lw 0.8\n";
  return os.str();
}

// "the paper's design" when `problem` is the paper's example with its own
// design (examples/paper/problem.json), else "starting design".
std::string StartingLabel(const nlohmann::json* problem) {
  if (problem != nullptr && *problem == io::ProblemToJson(PaperExampleProblem()))
    return "the paper's design (start)";
  return "starting design";
}

// The unit of a metric, for products of objectives (hypervolume).
std::string Unit(const std::string& metric) {
  if (metric == "messages") return "messages";
  if (metric.rfind("events_", 0) == 0) return "triggers";
  if (metric == "convergence_time") return "s";
  if (metric == "final_error") return "output units";
  return metric;
}

std::string AxisLabel(const std::string& metric) {
  if (metric == "convergence_time") return "convergence time [s]";
  if (metric == "messages") return "messages [count]";
  if (metric == "final_error") return "final error max_i |e_i| [output units]";
  return metric;
}

}  // namespace

// Figures of a `petune pareto --out DIR` directory: the front (knee, the
// starting design and any initial designs marked; with 3 objectives the
// third is the colour) and the hypervolume against evaluations.
FigureSet ParetoFigures(const fs::path& dir, const FigureContext& context) {
  const fs::path d = fs::absolute(dir).lexically_normal();
  const nlohmann::json front = io::ReadJsonFile((d / "front.json").string());
  const std::vector<std::string> names = front.at("objectives").get<std::vector<std::string>>();
  if (names.size() < 2) throw InputError((d / "front.json").string(), "fewer than 2 objectives");
  const bool third = names.size() >= 3;
  FigureSet set;
  set.kind = "pareto";
  set.source = d;
  auto row = [&](const nlohmann::json& objectives) {
    std::ostringstream os;
    os << std::setprecision(17);
    for (std::size_t k = 0; k < names.size(); ++k) {
      const nlohmann::json& v = objectives.is_array() ? objectives.at(k) : objectives.at(names[k]);
      os << (k ? "," : "") << (v.is_number() ? v.get<double>() : std::nan(""));
    }
    return os.str();
  };
  std::ostringstream pts, knee, start, initial;
  for (std::size_t k = 0; k < names.size(); ++k) pts << names[k] << ",";
  pts << "id\n";
  for (const nlohmann::json& p : front.at("points")) {
    pts << row(p["objectives"]) << "," << p["id"] << "\n";
    if (!front["knee"].is_null() && p["id"] == front["knee"]) knee << row(p["objectives"]) << "\n";
  }
  start << row(front.at("baseline").at("objectives")) << "\n";
  std::size_t n_initial = 0;
  if (const nlohmann::json* list = Find(front, "initial_designs")) {
    for (const nlohmann::json& i : *list) {
      if (i.value("status", "") != "ok") continue;  // not converged: not on these axes
      initial << row(i.at("objectives")) << "\n";
      ++n_initial;
    }
  }
  const std::string nan_row = third ? "nan,nan,nan\n" : "nan,nan\n";
  set.data.push_back({"front_points.csv", pts.str()});
  set.data.push_back({"front_knee.csv", knee.str().empty() ? nan_row : knee.str()});
  set.data.push_back({"front_start.csv", start.str()});
  set.data.push_back({"front_initial.csv", initial.str().empty() ? nan_row : initial.str()});
  auto data = [&](const char* name) { return GnuplotString((context.fig_dir / name).string()); };
  std::ostringstream f;
  f << ParetoTerminal(context, "front") << "set title 'Pareto front ("
    << front.value("algorithm", "") << ", " << front.value("evaluations", 0)
    << " evaluations): " << names[0] << " against " << names[1]
    << (third ? ", colour: " + names[2] : std::string()) << "'\n"
    << "set xlabel " << GnuplotString(AxisLabel(names[0])) << "\nset ylabel "
    << GnuplotString(AxisLabel(names[1])) << "\nset key top right box opaque\n";
  // A front spanning more than a decade of the first objective reads better
  // on a log axis; the reference point bounds the hypervolume's region.
  double lo0 = std::numeric_limits<double>::infinity(), hi0 = 0.0;
  for (const nlohmann::json& p : front.at("points")) {
    const nlohmann::json& v = p["objectives"][names[0]];
    if (!v.is_number()) continue;
    lo0 = std::min(lo0, v.get<double>());
    hi0 = std::max(hi0, v.get<double>());
  }
  if (lo0 > 0 && hi0 / lo0 > 10.0) {
    // Autoscaling a log axis rounds out to whole decades; keep to the data.
    f << "set logscale x\nset mxtics 10\nset xrange [" << std::setprecision(6) << lo0 / 1.25 << ":"
      << hi0 * 1.25 << "]\n";
  }
  const nlohmann::json& reference = front.at("reference");
  if (reference.is_array() && reference.size() >= 2 && reference[0].is_number() &&
      reference[1].is_number()) {
    f << std::setprecision(17) << "set arrow 1 from " << reference[0].get<double>()
      << ", graph 0 to " << reference[0].get<double>() << ", graph 1 nohead dt 3 lc rgb '#808080'\n"
      << "set arrow 2 from graph 0, first " << reference[1].get<double>() << " to graph 1, first "
      << reference[1].get<double>() << " nohead dt 3 lc rgb '#808080'\n"
      << "set label 2 'hypervolume reference' at " << reference[0].get<double>() << ", "
      << reference[1].get<double>() << " offset 0.5,0.6 font ',9' tc rgb '#606060'\n";
  }
  if (front.at("points").empty()) {
    // Nothing feasible: only the starting design, and say so.
    const nlohmann::json& b = front.at("baseline").at("objectives");
    if (b.size() >= 2 && b[0].is_number() && b[1].is_number()) {
      f << std::setprecision(17) << "set xrange [" << 0.5 * b[0].get<double>() << ":"
        << 1.5 * b[0].get<double>() << "]\nset yrange [" << 0.5 * b[1].get<double>() << ":"
        << 1.5 * b[1].get<double>() << "]\n";
    }
    f << "set label 3 'no feasible design: the front is empty (see front.json, "
         "least_infeasible)' at graph 0.5, graph 0.92 center tc rgb '#d62728'\n"
      << "plot " << data("front_start.csv")
      << " using 1:2 with points pt 5 ps 2.0 lc rgb '#000000' title "
      << GnuplotString(StartingLabel(Find(front, "problem"))) << "\n";
    set.scripts.push_back({"front.gp", f.str()});
  } else {
    if (third) {
      f << "set cblabel " << GnuplotString(AxisLabel(names[2])) << "\nset palette rgb 33,13,10\n"
        << "plot " << data("front_points.csv")
        << " every ::1 using 1:2:3 with points pt 7 ps 1.3 lc palette title 'front', \\\n  ";
    } else {
      f << "plot " << data("front_points.csv")
        << " every ::1 using 1:2 with steps lc rgb '#9ecae1' lw 1.5 notitle, \\\n  "
        << data("front_points.csv")
        << " every ::1 using 1:2 with points pt 7 ps 1.1 lc rgb '#1f77b4' title 'front', \\\n  ";
    }
    f << data("front_knee.csv")
      << " using 1:2 with points pt 9 ps 2.6 lc rgb '#d62728' title 'knee', \\\n  "
      << data("front_start.csv") << " using 1:2 with points pt 5 ps 2.0 lc rgb '#000000' title "
      << GnuplotString(StartingLabel(Find(front, "problem")));
    if (n_initial > 0) {
      f << ", \\\n  " << data("front_initial.csv")
        << " using 1:2 with points pt 13 ps 2.2 lc rgb '#2ca02c' title 'initial design"
        << (n_initial > 1 ? "s" : "") << " (--initial)'";
    }
    f << "\n";
    set.scripts.push_back({"front.gp", f.str()});
  }
  std::ostringstream h;
  h << ParetoTerminal(context, "hypervolume") << "set title ";
  {
    std::ostringstream title;
    title << std::setprecision(4) << "Hypervolume of the archive (reference point (";
    const nlohmann::json& ref = front.at("reference");
    for (std::size_t k = 0; k < ref.size(); ++k)
      title << (k ? ", " : "") << (ref[k].is_number() ? ref[k].get<double>() : std::nan(""));
    title << ")";
    if (const nlohmann::json* rule = Find(front, "reference_rule"))
      if (rule->is_string()) title << ": " << rule->get<std::string>();
    h << GnuplotString(title.str() + ")") << "\nset xlabel 'evaluations'\n";
  }
  h << "set ylabel 'hypervolume [" << Unit(names[0]);
  for (std::size_t k = 1; k < names.size(); ++k) h << " x " << Unit(names[k]);
  h << "]'\nset key bottom right box\n"
    << (front.value("hypervolume", 0.0) > 0 ? "set yrange [0:*]\n" : "set yrange [0:1]\n")
    << "plot " << GnuplotString((d / "hypervolume.csv").string())
    << " every ::1 using 2:4 with linespoints pt 7 ps 0.5 lc rgb '#1f77b4' title 'hypervolume'\n";
  set.scripts.push_back({"hypervolume.gp", h.str()});
  return set;
}

// Figures of a `petune tune --out DIR` directory: the objective of every
// evaluation, the best feasible value so far and the starting design's.
FigureSet TuneFigures(const fs::path& dir, const FigureContext& context) {
  const fs::path d = fs::absolute(dir).lexically_normal();
  const Csv history = ReadCsv(d / "history.csv");
  if (history.header.size() < 3 || history.header[0] != "index" || history.header[1] != "status" ||
      history.header[2] != "objective")
    throw InputError(history.file, "expected the columns index,status,objective,...");
  std::vector<size_t> g_columns;
  for (size_t c = 3; c < history.header.size(); ++c)
    if (std::regex_match(history.header[c], std::regex("^g[0-9]+$"))) g_columns.push_back(c);
  std::string objective = "objective";
  std::optional<double> baseline;
  std::optional<nlohmann::json> start_problem;
  const fs::path summary_file = d / "summary.json";
  if (IsFile(summary_file)) {
    const nlohmann::json summary = io::ReadJsonFile(summary_file.string());
    if (const nlohmann::json* o = Find(summary, "objective"))
      if (o->contains("text") && (*o)["text"].is_string()) objective = (*o)["text"];
    baseline = NumberAt(summary, "baseline_objective");
    if (const nlohmann::json* p = Find(summary, "problem")) start_problem = *p;
  }
  // The tolerance of TuneOptions::constraint_tolerance.
  constexpr double kTolerance = 1e-12;
  std::ostringstream feasible, infeasible, best;
  feasible << "evaluation," << objective << "\n";
  infeasible << "evaluation," << objective << "\n";
  best << "evaluation,best\n";
  double best_value = std::numeric_limits<double>::infinity();
  size_t n_feasible = 0, n_infeasible = 0, n_failed = 0;
  for (size_t r = 0; r < history.rows.size(); ++r) {
    const double index = Number(history, r, 0);
    if (history.rows[r][1] != "ok") {
      ++n_failed;
      continue;
    }
    const double f = Number(history, r, 2);
    bool ok = std::isfinite(f);
    for (size_t c : g_columns) ok = ok && Number(history, r, c) <= kTolerance;
    (ok ? feasible : infeasible) << std::setprecision(17) << index << "," << f << "\n";
    ++(ok ? n_feasible : n_infeasible);
    if (ok && f < best_value) {
      best_value = f;
      best << std::setprecision(17) << index << "," << f << "\n";
    }
  }
  if (std::isfinite(best_value))
    best << std::setprecision(17) << Number(history, history.rows.size() - 1, 0) << ","
         << best_value << "\n";
  FigureSet set;
  set.kind = "tune";
  set.source = d;
  set.data.push_back({"tune_feasible.csv", feasible.str()});
  set.data.push_back({"tune_infeasible.csv", infeasible.str()});
  set.data.push_back({"tune_best.csv", best.str()});
  auto data = [&](const char* name) { return GnuplotString((context.fig_dir / name).string()); };
  std::ostringstream f;
  f << ParetoTerminal(context, "progress") << "set title "
    << GnuplotString("Tuning progress: " + std::to_string(history.rows.size()) + " evaluations (" +
                     std::to_string(n_feasible) + " feasible, " + std::to_string(n_infeasible) +
                     " violate a constraint, " + std::to_string(n_failed) +
                     " not converged / failed, not drawn)")
    << "\nset xlabel 'evaluation'\nset ylabel " << GnuplotString("objective: " + objective)
    << "\nset key top right box opaque\n";
  if (baseline) {
    f << "starting = " << std::setprecision(17) << *baseline << "\n";
    // Around the best and the start: the rest of the cloud, often orders of
    // magnitude worse, would flatten the progress line.
    const double low = std::min(best_value, *baseline), high = std::max(best_value, *baseline);
    if (std::isfinite(low) && high > 0) {
      const double span = std::max(high - low, 0.05 * std::abs(high));
      f << "set yrange [" << low - 0.5 * span << ":" << high + 1.5 * span << "]\n"
        << "set label 1 'points outside the range are not shown' at graph 0.02, graph 0.04 "
           "font ',9' tc rgb '#606060'\n";
    }
  }
  f << "plot " << data("tune_infeasible.csv")
    << " every ::1 using 1:2 with points pt 7 ps 0.35 lc rgb '#c7c7c7' title 'violates a "
       "constraint', \\\n  "
    << data("tune_feasible.csv")
    << " every ::1 using 1:2 with points pt 7 ps 0.45 lc rgb '#6baed6' title 'feasible', \\\n  "
    << data("tune_best.csv")
    << " every ::1 using 1:2 with steps lw 2.2 lc rgb '#d62728' title 'best feasible so far'";
  if (baseline)
    f << ", \\\n  starting with lines dt 2 lw 1.5 lc rgb '#000000' title "
      << GnuplotString(StartingLabel(start_problem ? &*start_problem : nullptr));
  f << "\n";
  set.scripts.push_back({"progress.gp", f.str()});
  return set;
}

FigureSet SimulationFigures(const fs::path& dir, const FigureContext& context) {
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
    d.convergence_time = NumberAt(*metrics, "convergence_time");
  }
  const nlohmann::json problem = io::ReadJsonFile((d.dir / "problem.json").string());
  d.sampling = ReadSampling(problem, N(d));

  FigureSet set;
  set.kind = "simulate";
  set.source = d.dir;
  for (int ch : ChannelsWithEvents(d)) {
    set.data.push_back({kChannelFiles[ch], ChannelEventsCsv(d, ch)});
  }
  set.scripts.push_back(
      {"outputs.gp", SignalFigure(d, context, "outputs", &FollowerColumns::y,
                                  "Measured outputs y_{m,i} of the followers and the leader's "
                                  "reference",
                                  "y_{m,i},  r_i = -F_i v", true)});
  set.scripts.push_back({"errors.gp", ErrorsFigure(d, context)});
  set.scripts.push_back({"events.gp", EventsFigure(d, context)});
  set.scripts.push_back({"inter_event.gp", InterEventFigure(d, context)});
  set.scripts.push_back(
      {"inputs.gp", SignalFigure(d, context, "inputs", &FollowerColumns::u,
                                 "Control inputs u_i of the followers", "u_i", false)});
  return set;
}

std::optional<DirectoryKind> DetectDirectory(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(dir.string(), Exists(dir) ? "not a directory" : "no such directory");
  }
  if (IsFile(dir / "front.csv") && IsFile(dir / "front.json")) return DirectoryKind::kPareto;
  if (IsFile(dir / "history.csv") && IsFile(dir / "best.json")) return DirectoryKind::kTune;
  if (IsFile(dir / "trajectories.csv")) return DirectoryKind::kSimulate;
  return std::nullopt;
}

FigureSet PlanFigures(const fs::path& dir, const FigureContext& context) {
  const std::optional<DirectoryKind> kind = DetectDirectory(dir);
  if (!kind) {
    throw InputError(dir.string(),
                     "not a petune output directory: expected the --out DIR of `petune "
                     "simulate` (trajectories.csv), `petune tune` (history.csv, best.json) or "
                     "`petune pareto` (front.csv, front.json)");
  }
  switch (*kind) {
    case DirectoryKind::kPareto:
      return ParetoFigures(dir, context);
    case DirectoryKind::kTune:
      return TuneFigures(dir, context);
    case DirectoryKind::kSimulate:
      break;
  }
  return SimulationFigures(dir, context);
}

}  // namespace petune::cli::plots
