// Which figures a directory gets. The figures themselves: plot_signals.cpp,
// plot_events.cpp (simulate), plot_tune.cpp, plot_pareto.cpp,
// plot_robustness.cpp; the files they
// read: plot_files.cpp, plot_simulation_data.cpp; the scripts' common parts:
// plot_gnuplot.cpp; metric labels: plot_labels.cpp.
#include "plots.hpp"

#include "petune/core/errors.hpp"
#include "petune/io/run_outputs.hpp"
#include "plot_files.hpp"
#include "plot_simulation.hpp"

namespace petune::cli::plots {

namespace fs = std::filesystem;

FigureSet SimulationFigures(const fs::path& dir, const FigureContext& context) {
  const SimulationData d = ReadSimulationData(dir);
  FigureSet set;
  set.kind = "simulate";
  set.source = d.dir;
  for (int ch : ChannelsWithEvents(d)) {
    set.data.push_back({ChannelFile(ch), ChannelEventsCsv(d, ch)});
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
  // A run directory's complete set says which run wrote it; an incomplete
  // one is refused (io::CheckRunOutputs).
  const std::string run = io::CheckRunOutputs(dir.string());
  if (run == "tune") return DirectoryKind::kTune;
  if (run == "pareto") return DirectoryKind::kPareto;
  if (IsFile(dir / "front.csv") && IsFile(dir / "front.json")) return DirectoryKind::kPareto;
  if (IsFile(dir / "history.csv") && IsFile(dir / "best.json")) return DirectoryKind::kTune;
  if (IsFile(dir / "trajectories.csv")) return DirectoryKind::kSimulate;
  if (IsFile(dir / "robustness.json") && IsFile(dir / "scenarios.csv"))
    return DirectoryKind::kRobustness;
  return std::nullopt;
}

FigureSet PlanFigures(const fs::path& dir, const FigureContext& context) {
  const std::optional<DirectoryKind> kind = DetectDirectory(dir);
  if (!kind) {
    throw InputError(dir.string(),
                     "not a petune output directory: expected the --out DIR of `petune "
                     "simulate` (trajectories.csv), `petune tune` (history.csv, best.json), "
                     "`petune pareto` (front.csv, front.json) or `petune robustness` "
                     "(robustness.json, scenarios.csv)");
  }
  switch (*kind) {
    case DirectoryKind::kPareto:
      return ParetoFigures(dir, context);
    case DirectoryKind::kTune:
      return TuneFigures(dir, context);
    case DirectoryKind::kRobustness:
      return RobustnessFigures(dir, context);
    case DirectoryKind::kSimulate:
      break;
  }
  return SimulationFigures(dir, context);
}

}  // namespace petune::cli::plots
