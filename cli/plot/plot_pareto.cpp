// The figures of a pareto directory: the front (knee, the starting design
// and any initial designs marked; with 3 objectives the third is the
// colour) and the hypervolume against evaluations.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>

#include "petune/core/errors.hpp"
#include "petune/io/problem_io.hpp"
#include "plot_files.hpp"
#include "plot_gnuplot.hpp"
#include "plot_labels.hpp"

namespace petune::cli::plots {

namespace fs = std::filesystem;

namespace {

// Objective k of a point's "objectives" (an array, or an object by name).
std::optional<double> Objective(const nlohmann::json& objectives,
                                const std::vector<std::string>& names, size_t k) {
  const nlohmann::json* value = nullptr;
  if (objectives.is_array() && k < objectives.size()) value = &objectives[k];
  if (objectives.is_object()) value = Find(objectives, names[k].c_str());
  if (value == nullptr || !value->is_number()) return std::nullopt;
  return value->get<double>();
}

// The extent of what a figure draws on one axis.
struct Extent {
  double low = std::numeric_limits<double>::infinity();
  double high = -std::numeric_limits<double>::infinity();
  void Add(std::optional<double> value) {
    if (!value || !std::isfinite(*value)) return;
    low = std::min(low, *value);
    high = std::max(high, *value);
  }
  bool Empty() const { return !(low <= high); }
};

// "set xrange [a:b]" a little beyond the extent, so that every point and
// the reference lines lie inside the frame (autoscaling ignores arrows).
std::string Range(const char* axis, const Extent& e, bool log) {
  if (e.Empty()) return "";
  double low = e.low, high = e.high;
  if (log) {
    low /= 1.25;
    high *= 1.25;
  } else {
    const double pad = high > low ? 0.06 * (high - low) : std::max(0.5 * std::abs(high), 1.0);
    // Objectives that cannot be negative keep a range from their floor.
    low = low >= 0.0 ? std::max(0.0, low - pad) : low - pad;
    high += pad;
  }
  std::ostringstream os;
  os << std::setprecision(10) << "set " << axis << "range [" << low << ":" << high << "]\n";
  return os.str();
}

}  // namespace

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
      os << (k ? "," : "") << Objective(objectives, names, k).value_or(std::nan(""));
    }
    return os.str();
  };
  // What the front figure draws, for its ranges.
  Extent x, y;
  const auto extend = [&](const nlohmann::json& objectives) {
    x.Add(Objective(objectives, names, 0));
    y.Add(Objective(objectives, names, 1));
  };
  std::ostringstream pts, knee, start, initial;
  for (std::size_t k = 0; k < names.size(); ++k) pts << names[k] << ",";
  pts << "id\n";
  for (const nlohmann::json& p : front.at("points")) {
    pts << row(p["objectives"]) << "," << p["id"] << "\n";
    extend(p["objectives"]);
    if (!front["knee"].is_null() && p["id"] == front["knee"]) knee << row(p["objectives"]) << "\n";
  }
  // A front spanning more than a decade of the first objective reads better
  // on a log axis.
  const bool log_x = x.low > 0 && x.high / x.low > 10.0;
  const nlohmann::json& baseline = front.at("baseline").at("objectives");
  start << row(baseline) << "\n";
  extend(baseline);
  std::size_t n_initial = 0;
  if (const nlohmann::json* list = Find(front, "initial_designs")) {
    for (const nlohmann::json& i : *list) {
      if (i.value("status", "") != "ok") continue;  // not converged: not on these axes
      initial << row(i.at("objectives")) << "\n";
      extend(i.at("objectives"));
      ++n_initial;
    }
  }
  const nlohmann::json& reference = front.at("reference");
  const std::optional<double> ref_x = Objective(reference, names, 0);
  const std::optional<double> ref_y = Objective(reference, names, 1);
  if (ref_x && ref_y && (!log_x || *ref_x > 0)) {
    x.Add(ref_x);
    y.Add(ref_y);
  }
  const std::string nan_row = third ? "nan,nan,nan\n" : "nan,nan\n";
  set.data.push_back({"front_points.csv", pts.str()});
  set.data.push_back({"front_knee.csv", knee.str().empty() ? nan_row : knee.str()});
  set.data.push_back({"front_start.csv", start.str()});
  set.data.push_back({"front_initial.csv", initial.str().empty() ? nan_row : initial.str()});
  auto data = [&](const char* name) { return PathIn(context, context.fig_dir / name); };
  std::ostringstream f;
  // The key outside the frame: inside, any corner can hold points (a far
  // reference squeezes them into the bottom left).
  f << SimpleHead(context, "front", d, 1000, 620) << "set title 'Pareto front ("
    << front.value("algorithm", "") << ", " << front.value("evaluations", 0)
    << " evaluations): " << names[0] << " against " << names[1]
    << (third ? ", colour: " + names[2] : std::string()) << "'\n"
    << "set xlabel " << GnuplotString(AxisLabel(names[0])) << "\nset ylabel "
    << GnuplotString(AxisLabel(names[1])) << "\nset key outside right top vertical box\n";
  if (log_x) f << "set logscale x\nset mxtics 10\n";
  f << Range("x", x, log_x) << Range("y", y, false);
  if (ref_x && ref_y && (!log_x || *ref_x > 0)) {
    // The reference point bounds the hypervolume's region; its label sits
    // on the horizontal line at the right end of the frame, inside it.
    f << std::setprecision(17) << "set arrow 1 from " << *ref_x << ", graph 0 to " << *ref_x
      << ", graph 1 nohead dt 3 lc rgb '#808080'\n"
      << "set arrow 2 from graph 0, first " << *ref_y << " to graph 1, first " << *ref_y
      << " nohead dt 3 lc rgb '#808080'\n"
      << "set label 2 'hypervolume reference' at graph 0.99, first " << *ref_y
      << " right offset 0,0.7 font ',9' tc rgb '#606060'\n";
  }
  if (front.at("points").empty()) {
    // Nothing feasible: only the starting design, and say so.
    f << "set label 3 'no feasible design: the front is empty (see front.json, "
         "least_infeasible)' at graph 0.5, graph 0.92 center tc rgb '#d62728'\n"
      << "plot " << data("front_start.csv")
      << " using 1:2 with points pt 5 ps 2.0 lc rgb '#000000' title "
      << GnuplotString(StartingLabel(Find(front, "problem"))) << "\n";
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
  }
  f << "set output\n";
  set.scripts.push_back({"front.gp", f.str()});

  std::ostringstream h;
  h << SimpleHead(context, "hypervolume", d, 900, 620) << "set title ";
  {
    std::ostringstream title;
    title << std::setprecision(4) << "Hypervolume of the archive (reference point (";
    for (std::size_t k = 0; k < reference.size(); ++k)
      title << (k ? ", " : "")
            << (reference[k].is_number() ? reference[k].get<double>() : std::nan(""));
    title << ")";
    if (const nlohmann::json* rule = Find(front, "reference_rule"))
      if (rule->is_string()) title << ": " << rule->get<std::string>();
    h << GnuplotString(title.str() + ")") << "\nset xlabel 'evaluations'\n";
  }
  h << "set ylabel 'hypervolume [" << Unit(names[0]);
  for (std::size_t k = 1; k < names.size(); ++k) h << " x " << Unit(names[k]);
  h << "]'\nset key bottom right box\n"
    << (front.value("hypervolume", 0.0) > 0 ? "set yrange [0:*]\n" : "set yrange [0:1]\n")
    << "plot " << PathIn(context, d / "hypervolume.csv")
    << " every ::1 using 2:4 with linespoints pt 7 ps 0.5 lc rgb '#1f77b4' title 'hypervolume'\n"
    << "set output\n";
  set.scripts.push_back({"hypervolume.gp", h.str()});
  return set;
}

}  // namespace petune::cli::plots
