// The figures of a pareto directory: the front (knee, the starting design
// and any initial designs marked; with 3 objectives the third is the
// colour) and the hypervolume against evaluations.
#include <algorithm>
#include <cmath>
#include <cstdio>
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

// The frame of one axis: a little beyond the extent, so that every point
// and the reference lines lie inside it (autoscaling ignores arrows).
struct Frame {
  double low = 0.0, high = 0.0;
  bool empty = true;
  bool Inside(double v) const { return !empty && v >= low && v <= high; }
};
Frame FrameOf(const Extent& e, bool log) {
  Frame f;
  if (e.Empty()) return f;
  f.empty = false;
  f.low = e.low;
  f.high = e.high;
  if (log) {
    f.low /= 1.25;
    f.high *= 1.25;
  } else {
    const double pad =
        f.high > f.low ? 0.06 * (f.high - f.low) : std::max(0.5 * std::abs(f.high), 1.0);
    // Objectives that cannot be negative keep a range from their floor.
    f.low = f.low >= 0.0 ? std::max(0.0, f.low - pad) : f.low - pad;
    f.high += pad;
  }
  return f;
}
std::string Range(const char* axis, const Frame& f) {
  if (f.empty) return "";
  std::ostringstream os;
  os << std::setprecision(10) << "set " << axis << "range [" << f.low << ":" << f.high << "]\n";
  return os.str();
}

// Whether the front still fills a third of an axis that also shows
// `value` (the starting design, an initial design, the reference): a far
// start squashed the front (x 0–13 000 for a front at 368–1293).
bool KeepsTheFrontReadable(const Extent& front, double value, bool log) {
  if (front.Empty()) return true;  // no front: show what there is
  if (!std::isfinite(value) || (log && !(value > 0))) return false;
  const auto t = [log](double v) { return log ? std::log10(v) : v; };
  const double span = t(front.high) - t(front.low);
  const double base = span > 0 ? span : (log ? 1.0 : std::max(0.5 * std::abs(front.high), 1.0));
  return std::max(t(front.high), t(value)) - std::min(t(front.low), t(value)) <= 3.0 * base;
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
  // What the front figure draws, for its ranges: the front, then what keeps
  // it readable (KeepsTheFrontReadable); the rest is marked at the frame's
  // edge with its value.
  Extent x, y;
  const auto extend = [&](const nlohmann::json& objectives) {
    x.Add(Objective(objectives, names, 0));
    y.Add(Objective(objectives, names, 1));
  };
  Extent front_x, front_y;  // set once the front's points are in
  bool log_x = false;
  // Each axis takes the point when that keeps the front readable; true
  // when both did (the point is inside the frame).
  const auto near = [&](const nlohmann::json& objectives) {
    const std::optional<double> ox = Objective(objectives, names, 0);
    const std::optional<double> oy = Objective(objectives, names, 1);
    const bool near_x = ox && KeepsTheFrontReadable(front_x, *ox, log_x);
    const bool near_y = oy && KeepsTheFrontReadable(front_y, *oy, false);
    if (near_x) x.Add(ox);
    if (near_y) y.Add(oy);
    return near_x && near_y;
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
  log_x = x.low > 0 && x.high / x.low > 10.0;
  front_x = x;
  front_y = y;
  const nlohmann::json& baseline = front.at("baseline").at("objectives");
  start << row(baseline) << "\n";
  const bool start_near = near(baseline);
  std::size_t n_initial = 0;
  if (const nlohmann::json* list = Find(front, "initial_designs")) {
    for (const nlohmann::json& i : *list) {
      if (i.value("status", "") != "ok") continue;  // not converged: not on these axes
      initial << row(i.at("objectives")) << "\n";
      near(i.at("objectives"));
      ++n_initial;
    }
  }
  const nlohmann::json& reference = front.at("reference");
  std::optional<double> ref_x = Objective(reference, names, 0);
  std::optional<double> ref_y = Objective(reference, names, 1);
  if (ref_x && log_x && !(*ref_x > 0)) ref_x.reset();
  // A reference the user gave (the spec's, --reference) is framed: it is
  // the box they asked about. One derived from the start (1.1 x its
  // objectives) is as far as the start, and is drawn when it keeps the
  // front readable.
  const nlohmann::json* chosen_by = Find(front, "reference_rule");
  const bool chosen = chosen_by != nullptr && chosen_by->is_string() &&
                      chosen_by->get<std::string>().find("1.1 x") == std::string::npos;
  if (!chosen && ref_x && !KeepsTheFrontReadable(front_x, *ref_x, log_x)) ref_x.reset();
  if (!chosen && ref_y && !KeepsTheFrontReadable(front_y, *ref_y, false)) ref_y.reset();
  x.Add(ref_x);
  y.Add(ref_y);
  const Frame frame_x = FrameOf(x, log_x), frame_y = FrameOf(y, false);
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
  f << Range("x", frame_x) << Range("y", frame_y);
  // The reference point bounds the hypervolume's region; its label sits on
  // the horizontal line at the right end of the frame, inside it, or names
  // the lines beyond the frame.
  f << std::setprecision(17);
  if (ref_x)
    f << "set arrow 1 from " << *ref_x << ", graph 0 to " << *ref_x
      << ", graph 1 nohead dt 3 lc rgb '#808080'\n";
  if (ref_y)
    f << "set arrow 2 from graph 0, first " << *ref_y << " to graph 1, first " << *ref_y
      << " nohead dt 3 lc rgb '#808080'\n"
      << "set label 2 'hypervolume reference' at graph 0.99, first " << *ref_y
      << " right offset 0,0.7 font ',9' tc rgb '#606060'\n";
  if (!ref_x || !ref_y) {
    std::ostringstream beyond;
    beyond << "hypervolume reference beyond the frame:";
    for (std::size_t k = 0; k < 2 && k < reference.size(); ++k)
      if (reference[k].is_number() && (k == 0 ? !ref_x : !ref_y))
        beyond << " " << names[k] << " " << Short(reference[k].get<double>());
    if (ref_x || ref_y || !reference.empty())
      f << "set label 4 " << GnuplotString(beyond.str())
        << " at graph 0.99, graph 0.03 right font ',9' tc rgb '#606060'\n";
  }
  // A starting design beyond the frame: marked on its edge, with its value.
  if (!start_near && !frame_x.empty && !frame_y.empty) {
    const std::optional<double> sx = Objective(baseline, names, 0);
    const std::optional<double> sy = Objective(baseline, names, 1);
    if (sx && sy && std::isfinite(*sx) && std::isfinite(*sy)) {
      const double cx = std::clamp(*sx, frame_x.low, frame_x.high);
      const double cy = std::clamp(*sy, frame_y.low, frame_y.high);
      std::ostringstream text;
      const bool right = *sx > frame_x.high, left = *sx < frame_x.low;
      const bool up = *sy > frame_y.high;
      char values[128];
      std::snprintf(values, sizeof values, "%s %.6g, %s %.4g", names[0].c_str(), *sx,
                    names[1].c_str(), *sy);
      text << (left ? "<- " : "") << "start beyond the frame: " << values << (right ? " ->" : "");
      f << "set label 5 " << GnuplotString(text.str()) << " at " << cx << ", " << cy
        << (right ? " right" : " left") << " point pt 5 ps 2.0 lc rgb '#000000' offset "
        << (right ? "-1.5" : "1.5") << "," << (up ? "-1" : (cy <= frame_y.low ? "1" : "0"))
        << " font ',9'\n";
    }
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
  h << "]'\nset key bottom right box\n";
  // Where each stage begins (tied, search, refine, target: front.json's
  // "stages"), a dotted line and its name, so that the jump after the tied
  // stage reads as what it is.
  if (const nlohmann::json* stages = Find(front, "stages");
      stages != nullptr && stages->is_array()) {
    int mark = 10;
    for (const nlohmann::json& st : *stages) {
      if (!st.is_object() || !st.contains("first") || !st["first"].is_number()) continue;
      const double first = st["first"].get<double>();
      const std::string name = st.value("name", std::string("stage"));
      if (first > 0)
        h << "set arrow " << mark << " from " << first << ", graph 0 to " << first
          << ", graph 1 nohead dt 3 lc rgb '#808080'\n";
      h << "set label " << mark << " " << GnuplotString(name) << " at " << first
        << ", graph 0.96 left offset 0.5,0 font ',9' tc rgb '#606060'\n";
      ++mark;
    }
  }
  h << (front.value("hypervolume", 0.0) > 0 ? "set yrange [0:*]\n" : "set yrange [0:1]\n")
    << "plot " << PathIn(context, d / "hypervolume.csv")
    << " every ::1 using 2:4 with linespoints pt 7 ps 0.5 lc rgb '#1f77b4' title 'hypervolume'\n"
    << "set output\n";
  set.scripts.push_back({"hypervolume.gp", h.str()});
  return set;
}

}  // namespace petune::cli::plots
