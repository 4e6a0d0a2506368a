// The figures of a `petune robustness --out DIR` directory, from its
// scenarios.csv (one row per scenario): histograms of the message count and
// of the convergence time over the scenarios, and box plots per channel of
// the triggers and of the smallest inter-event times.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>

#include "petune/core/channels.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/metric_table.hpp"
#include "plot_files.hpp"
#include "plot_gnuplot.hpp"
#include "plot_labels.hpp"

namespace petune::cli::plots {

namespace fs = std::filesystem;

namespace {

// The finite values of column `name` (NaN: undefined, e.g. not converged).
std::vector<double> Column(const Csv& csv, const std::string& name, size_t* undefined) {
  const std::optional<size_t> c = ColumnIndex(csv, name);
  if (!c) throw InputError(csv.file, "no column '" + name + "' (expected petune robustness's)");
  std::vector<double> values;
  for (size_t r = 0; r < csv.rows.size(); ++r) {
    const double x = Number(csv, r, *c);
    if (std::isfinite(x)) {
      values.push_back(x);
    } else if (undefined != nullptr) {
      ++*undefined;
    }
  }
  return values;
}

// A histogram as CSV (bin_left, bin_right, count): about sqrt(n) equal bins
// (at most 30) over [min, max]; integer data (counts) gets integer-wide bins.
std::string HistogramCsv(std::vector<double> values, bool integers) {
  std::ostringstream os;
  os << "bin_left,bin_right,count\n" << std::setprecision(12);
  if (values.empty()) return os.str();
  std::sort(values.begin(), values.end());
  double low = values.front(), high = values.back();
  int bins = std::clamp(static_cast<int>(std::ceil(std::sqrt(values.size()))), 1, 30);
  double width = (high - low) / bins;
  if (integers) {
    width = std::max(1.0, std::ceil(width));
    low -= 0.5;
    bins = static_cast<int>(std::floor((high + 0.5 - low) / width)) + 1;
  } else if (!(width > 0)) {
    width = std::max(std::abs(low) * 0.01, 1e-9);
    low -= 0.5 * width;
    bins = 1;
  }
  std::vector<int> counts(bins, 0);
  for (double x : values) {
    const int k = std::clamp(static_cast<int>(std::floor((x - low) / width)), 0, bins - 1);
    ++counts[k];
  }
  for (int k = 0; k < bins; ++k)
    os << low + k * width << "," << low + (k + 1) * width << "," << counts[k] << "\n";
  return os.str();
}

}  // namespace

FigureSet RobustnessFigures(const fs::path& dir, const FigureContext& context) {
  const fs::path d = fs::absolute(dir).lexically_normal();
  const Csv csv = ReadCsv(d / "scenarios.csv");
  const size_t n = csv.rows.size();
  FigureSet set;
  set.kind = "robustness";
  set.source = d;
  size_t not_converged = 0;
  set.data.push_back({"robustness_messages_hist.csv",
                      HistogramCsv(Column(csv, MetricKey(MetricId::kMessages), nullptr), true)});
  set.data.push_back(
      {"robustness_convergence_hist.csv",
       HistogramCsv(Column(csv, MetricKey(MetricId::kConvergenceTime), &not_converged), false)});
  auto data = [&](const char* name) { return PathIn(context, context.fig_dir / name); };

  std::ostringstream h;
  h << SimpleHead(context, "histograms", d, 1100, 480) << "set multiplot layout 1,2 title "
    << GnuplotString("Robustness study: " + std::to_string(n) + " scenarios (" +
                     d.filename().string() + ")")
    << "\nset style fill solid 0.6 border lc rgb '#404040'\nset ylabel 'scenarios'\n"
    << "set yrange [0:*]\nunset key\n";
  h << "set title 'messages'\nset xlabel "
    << GnuplotString(AxisLabel(MetricKey(MetricId::kMessages))) << "\n"
    << "plot " << data("robustness_messages_hist.csv")
    << " every ::1 using (($1+$2)/2):3:($2-$1) with boxes lc rgb '#6baed6'\n";
  h << "set title "
    << GnuplotString("convergence time (" + std::to_string(not_converged) +
                     " not converged, not drawn)")
    << "\nset xlabel " << GnuplotString(AxisLabel(MetricKey(MetricId::kConvergenceTime))) << "\n"
    << "plot " << data("robustness_convergence_hist.csv")
    << " every ::1 using (($1+$2)/2):3:($2-$1) with boxes lc rgb '#fd8d3c'\n"
    << "unset multiplot\nset output\n";
  set.scripts.push_back({"histograms.gp", h.str()});

  // Per channel over the scenarios: triggers and the smallest inter-event
  // time (a channel that is off, or never triggers, has none).
  std::ostringstream events;
  events << "scenario";
  std::vector<std::pair<std::string, std::vector<size_t>>> channels;  // name, columns
  for (const ChannelInfo& info : Channels()) {
    const std::string key(info.key);
    const std::optional<size_t> e = ColumnIndex(csv, "events_" + key);
    const std::optional<size_t> m = ColumnIndex(csv, "min_inter_event_" + key);
    if (!e || !m) continue;
    bool any = false;
    for (size_t r = 0; r < n; ++r) any = any || Number(csv, r, *e) > 0;
    if (!any) continue;
    channels.push_back({std::string(info.name), {*e, *m}});
    events << ",events_" << key << ",min_inter_event_" << key;
  }
  events << "\n" << std::setprecision(12);
  for (size_t r = 0; r < n; ++r) {
    events << csv.rows[r][0];
    for (const auto& [name, columns] : channels)
      for (size_t c : columns) events << "," << Number(csv, r, c);
    events << "\n";
  }
  set.data.push_back({"robustness_channels.csv", events.str()});
  std::ostringstream b;
  b << SimpleHead(context, "channels", d, 1100, 480) << "set multiplot layout 1,2 title "
    << GnuplotString("Per channel over " + std::to_string(n) + " scenarios") << "\n"
    << "set style fill solid 0.5 border lc rgb '#404040'\nset style boxplot outliers pointtype "
       "7\nset style data boxplot\nset boxwidth 0.5\nunset key\nset xtics (";
  for (size_t k = 0; k < channels.size(); ++k)
    b << (k > 0 ? ", " : "") << GnuplotString(channels[k].first) << " " << k + 1;
  b << ")\nset xrange [0.4:" << channels.size() + 0.6 << "]\n";
  const auto panel = [&](const std::string& title, const std::string& label, int offset) {
    b << "set title " << GnuplotString(title) << "\nset ylabel " << GnuplotString(label) << "\n";
    std::vector<std::string> clauses;
    for (size_t k = 0; k < channels.size(); ++k)
      clauses.push_back(data("robustness_channels.csv") + " every ::1 using (" +
                        std::to_string(k + 1) + "):" + std::to_string(2 + 2 * k + offset) + " lc " +
                        std::to_string(k + 1));
    if (clauses.empty()) clauses.push_back("NaN notitle");
    b << PlotCommand(clauses);
  };
  panel("triggers (t > 0)", "triggers per run [count]", 0);
  panel("smallest inter-event time", "time [s]", 1);
  b << "unset multiplot\nset output\n";
  set.scripts.push_back({"channels.gp", b.str()});
  return set;
}

}  // namespace petune::cli::plots
