// petune plot DIR [--pick knee|best:METRIC|ID|none]... [--format png|svg] [--out FIGDIR]
//
// Writes gnuplot scripts (*.gp) and the data they derive into FIGDIR (default
// DIR/figures), then runs gnuplot on each script. For a tune or pareto
// directory it also simulates the chosen designs (tune: best.json; pareto:
// each --pick, default the knee) into FIGDIR/<label>/ — a complete simulate
// directory — and draws their figures there. Without gnuplot on PATH the
// scripts are still written and the command succeeds.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <vector>

#include "common.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/simulator.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/io/result_files.hpp"
#include "petune/io/run_outputs.hpp"
#include "petune/objectives/certificate.hpp"
#include "petune/report/report.hpp"
#include "petune/theory/theory.hpp"
#include "plots.hpp"

namespace petune::cli {

namespace {

namespace fs = std::filesystem;

struct PlotArgs {
  std::string dir;
  std::string format = "png";
  std::string out_dir;             // empty: DIR/figures
  std::vector<std::string> picks;  // pareto: empty = {"knee"}; "none": no design
};

// A design of a tune / pareto directory to simulate and draw.
struct PickedDesign {
  std::string label;        // subdirectory of FIGDIR: "knee", "best-messages", "point-17", "best"
  std::string description;  // for the summary line
  nlohmann::json problem;   // complete problem file
};

std::string Short(double value) {
  std::ostringstream os;
  os << std::setprecision(4) << value;
  return os.str();
}

std::string Label(const std::string& pick, const nlohmann::json& point) {
  if (pick == "knee") return "knee";
  if (pick.rfind("best:", 0) == 0) return "best-" + pick.substr(5);
  return "point-" + point.at("id").dump();
}

std::vector<PickedDesign> PickDesigns(const fs::path& dir, plots::DirectoryKind kind,
                                      const std::vector<std::string>& picks) {
  std::vector<PickedDesign> out;
  const bool none = std::find(picks.begin(), picks.end(), "none") != picks.end();
  if (none && picks.size() > 1) throw InputError("--pick", "'none' cannot be combined");
  if (kind == plots::DirectoryKind::kSimulate || kind == plots::DirectoryKind::kRobustness) {
    if (!picks.empty())
      throw InputError("--pick",
                       std::string("applies to tune and pareto directories, not to a ") +
                           (kind == plots::DirectoryKind::kSimulate ? "simulate" : "robustness") +
                           " one");
    return out;
  }
  if (none) return out;
  if (kind == plots::DirectoryKind::kTune) {
    for (const std::string& pick : picks)
      if (pick != "best")
        throw InputError("--pick", "a tune directory has one design: 'best' (got '" + pick + "')");
    out.push_back(
        {"best", "the tuned design (best.json)", io::ReadJsonFile((dir / "best.json").string())});
    return out;
  }
  const nlohmann::json front = io::ReadJsonFile((dir / "front.json").string());
  if (front.at("points").empty()) return out;  // nothing feasible: no design to draw
  std::vector<std::string> wanted = picks.empty() ? std::vector<std::string>{"knee"} : picks;
  for (const std::string& pick : wanted) {
    const nlohmann::json& point = io::PickFrontPoint(front, pick);
    std::string label = Label(pick, point);
    if (std::any_of(out.begin(), out.end(),
                    [&](const PickedDesign& d) { return d.label == label; }))
      continue;
    std::ostringstream description;
    description << "front point #" << point.at("id").dump() << " (" << pick << ":";
    for (const std::string& name : front.at("objectives").get<std::vector<std::string>>()) {
      const nlohmann::json& value = point.at("objectives").at(name);
      description << " " << name << " " << (value.is_number() ? Short(value.get<double>()) : "-");
    }
    description << ")";
    out.push_back({label, description.str(), io::PointProblemJson(front, point)});
  }
  return out;
}

// Simulates `design` with recording into `dir` (a complete simulate
// directory); returns the simulated metrics line.
std::string SimulateInto(const PickedDesign& design, const fs::path& dir) {
  const Problem problem = io::ParseProblem(design.problem);
  RunOptions options;
  options.record_trajectories = true;
  options.record_event_times = true;
  const SimulationResult result = Simulator(problem).Simulate(options);
  io::WriteSimulationDirectory(dir.string(), problem, result);
  // What `petune simulate` of the design warns of (issue 27, item 3): the
  // figures show the design, the warnings say what they do not.
  std::vector<std::string> warnings;
  try {
    warnings = objectives::DesignWarnings(problem, theory::Certify(problem), &result);
  } catch (const Error&) {
    for (const RoundOffWarning& w : result.warnings) warnings.push_back(w.Message());
  }
  for (const std::string& w : warnings)
    std::cerr << "petune: warning: " << design.label << ": " << Printable(w) << "\n";
  std::ostringstream os;
  os << "messages " << result.messages << ", convergence time "
     << (result.converged() ? Short(result.convergence_time) + " s" : std::string("not converged"));
  return os.str();
}

// The first executable `program` in $PATH.
std::optional<fs::path> FindOnPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return std::nullopt;
  std::istringstream entries(path);
  std::string entry;
  while (std::getline(entries, entry, ':')) {
    const fs::path candidate = fs::path(entry.empty() ? "." : entry) / program;
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
  }
  return std::nullopt;
}

struct RunOutput {
  int status = -1;   // exit status, -1 when it did not exit normally
  std::string text;  // stdout and stderr
};

RunOutput Run(const std::string& command) {
  RunOutput result;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) throw Error("cannot run: " + command);
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    result.text.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  if (status != -1 && WIFEXITED(status)) result.status = WEXITSTATUS(status);
  return result;
}

// Prints gnuplot's output, one "petune: gnuplot (script): line" per line.
void Relay(const std::string& script, const std::string& text) {
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (!line.empty()) std::cerr << "petune: gnuplot (" << script << "): " << line << "\n";
  }
}

void WriteSet(const plots::FigureSet& set, const fs::path& fig_dir) {
  std::error_code ec;
  fs::create_directories(fig_dir, ec);
  if (ec) throw Error("cannot create directory '" + fig_dir.string() + "': " + ec.message());
  for (const plots::OutputFile& file : set.data) WriteTextFile(fig_dir / file.name, file.contents);
  for (const plots::OutputFile& file : set.scripts)
    WriteTextFile(fig_dir / file.name, file.contents);
}

// Runs gnuplot on every script of `set`; returns the figure names drawn and
// counts the failures.
std::string Render(const fs::path& gnuplot, const plots::FigureSet& set, const fs::path& fig_dir,
                   const char* extension, int* failures) {
  std::error_code ec;
  std::string figures;
  for (const plots::OutputFile& file : set.scripts) {
    const fs::path script = fig_dir / file.name;
    const std::string stem = script.stem().string();
    const fs::path figure = fig_dir / (stem + "." + extension);
    fs::remove(figure, ec);
    // The scripts name their files relative to the figure directory.
    const RunOutput run =
        Run("cd " + report::ShellWord(fig_dir.string()) + " && " +
            report::ShellWord(gnuplot.string()) + " " + report::ShellWord(file.name));
    Relay(file.name, run.text);
    if (run.status != 0 || !fs::is_regular_file(figure, ec)) {
      std::cerr << "petune: gnuplot failed on " << script.string()
                << (run.status > 0 ? " (exit status " + std::to_string(run.status) + ")" : "")
                << "\n";
      ++*failures;
      continue;
    }
    figures += (figures.empty() ? "" : ", ") + stem + "." + extension;
  }
  return figures;
}

int RunPlot(const PlotArgs& args) {
  plots::FigureContext context;
  context.format = args.format == "svg" ? plots::Format::kSvg : plots::Format::kPng;
  const fs::path dir(args.dir);
  context.fig_dir = fs::absolute(args.out_dir.empty() ? dir / "figures" : fs::path(args.out_dir))
                        .lexically_normal();
  const plots::FigureSet set = plots::PlanFigures(dir, context);
  const std::vector<PickedDesign> designs =
      PickDesigns(dir, *plots::DetectDirectory(dir), args.picks);

  // The directory's own figures, then one simulate directory per design.
  struct Job {
    plots::FigureSet set;
    fs::path fig_dir;
    std::string what;
  };
  std::vector<Job> jobs;
  WriteSet(set, context.fig_dir);
  jobs.push_back(
      {set, context.fig_dir, Printable("plotted " + set.kind + " output " + set.source.string())});
  for (const PickedDesign& design : designs) {
    plots::FigureContext sub = context;
    sub.fig_dir = context.fig_dir / design.label;
    const std::string metrics = SimulateInto(design, sub.fig_dir);
    plots::FigureSet figures = plots::SimulationFigures(sub.fig_dir, sub);
    WriteSet(figures, sub.fig_dir);
    // Two lines, each made printable on its own (Printable escaped the
    // newline between them: "…s\\n  into …").
    jobs.push_back({std::move(figures), sub.fig_dir,
                    Printable("simulated " + design.description + ": " + metrics) + "\n  into " +
                        Printable(sub.fig_dir.string()) +
                        "/{trajectories.csv, events.csv, summary.json, "
                        "problem.json}"});
  }

  const std::optional<fs::path> gnuplot = FindOnPath("gnuplot");
  if (!gnuplot) {
    const std::string figdir = context.fig_dir.string();
    // The suggested command, with the directory quoted for the shell when needed.
    for (const Job& job : jobs) std::cout << job.what << "\n";
    std::cerr << "petune: gnuplot not found: wrote the scripts and data to " << figdir
              << (designs.empty() ? "" : " (and its subdirectories)")
              << "; install gnuplot-nox and, in that directory, run gnuplot on each *.gp (cd "
              << report::ShellWord(figdir) << " && for f in *.gp; do gnuplot \"$f\"; done)\n";
    return kExitOk;
  }

  const char* extension = context.format == plots::Format::kSvg ? "svg" : "png";
  int failures = 0;
  std::size_t scripts = 0;
  for (const Job& job : jobs) {
    const std::string figures = Render(*gnuplot, job.set, job.fig_dir, extension, &failures);
    scripts += job.set.scripts.size();
    std::cout << job.what << "\nwrote " << Printable(job.fig_dir.string()) << "/{" << figures
              << "} (scripts: *.gp)\n";
  }
  if (failures > 0) {
    throw Error(std::to_string(failures) + " of " + std::to_string(scripts) +
                " figures failed; the scripts are in " + context.fig_dir.string());
  }
  return kExitOk;
}

}  // namespace

void RegisterPlotCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<PlotArgs>();
  CLI::App* cmd = app.add_subcommand(
      "plot",
      "Draw figures of an output directory with gnuplot. simulate: outputs vs the leader's "
      "reference, errors, event rasters, inter-event times and inputs. tune: the progress of "
      "the objective, and the tuned design simulated and drawn. pareto: the front and the "
      "hypervolume, and the picked designs (default the knee) simulated and drawn. robustness: "
      "histograms of messages and convergence time over the scenarios, box plots per channel "
      "of the triggers and smallest inter-event times. The gnuplot scripts and derived data are "
      "always written next to the figures.");
  cmd->add_option("DIR", args->dir,
                  "Output directory of `petune simulate`, `petune tune`, `petune pareto` or "
                  "`petune robustness`")
      ->required();
  cmd->add_option("--pick", args->picks,
                  "pareto: the designs to simulate and draw, each knee, best:METRIC or a point "
                  "id (default knee; none for no design); tune: best. Repeatable")
      ->type_name("PICK")
      ->take_all()
      ->allow_extra_args(false);
  cmd->add_option("--format", args->format, "Figure format (default png)")
      ->check(CLI::IsMember({"png", "svg"}));
  cmd->add_option("--out", args->out_dir,
                  "Directory for the figures, scripts and data (default DIR/figures)");
  cmd->callback([args, exit_code] { *exit_code = RunGuarded([&] { return RunPlot(*args); }); });
}

}  // namespace petune::cli
