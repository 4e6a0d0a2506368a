// The figure of a tune directory: the objective of every evaluation, the
// best feasible value so far and the starting design's.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>

#include "petune/core/errors.hpp"
#include "petune/io/problem_io.hpp"
#include "plot_files.hpp"
#include "plot_gnuplot.hpp"

namespace petune::cli::plots {

namespace fs = std::filesystem;

namespace {

// history.csv's constraint columns: g1, g2, ...
bool IsConstraintColumn(const std::string& name) {
  return name.size() > 1 && name[0] == 'g' &&
         name.find_first_not_of("0123456789", 1) == std::string::npos;
}

}  // namespace

FigureSet TuneFigures(const fs::path& dir, const FigureContext& context) {
  const fs::path d = fs::absolute(dir).lexically_normal();
  const Csv history = ReadCsv(d / "history.csv");
  if (history.header.size() < 3 || history.header[0] != "index" || history.header[1] != "status" ||
      history.header[2] != "objective")
    throw InputError(history.file, "expected the columns index,status,objective,...");
  std::vector<size_t> g_columns;
  for (size_t c = 3; c < history.header.size(); ++c)
    if (IsConstraintColumn(history.header[c])) g_columns.push_back(c);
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
  double lowest = baseline.value_or(std::numeric_limits<double>::infinity());  // of all drawn
  size_t n_feasible = 0, n_infeasible = 0, n_failed = 0;
  for (size_t r = 0; r < history.rows.size(); ++r) {
    const double index = Number(history, r, 0);
    if (history.rows[r][1] != "ok") {
      ++n_failed;
      continue;
    }
    const double f = Number(history, r, 2);
    if (std::isfinite(f)) lowest = std::min(lowest, f);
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
  auto data = [&](const char* name) { return PathIn(context, context.fig_dir / name); };
  std::ostringstream f;
  f << SimpleHead(context, "progress", d, 900, 620) << "set title "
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
      // An objective no evaluation took below zero (messages, times) keeps
      // its axis from zero.
      const double bottom = lowest >= 0.0 ? std::max(0.0, low - 0.5 * span) : low - 0.5 * span;
      f << "set yrange [" << bottom << ":" << high + 1.5 * span << "]\n"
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
  f << "\nset output\n";
  set.scripts.push_back({"progress.gp", f.str()});
  return set;
}

}  // namespace petune::cli::plots
