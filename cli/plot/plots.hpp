// Figures of petune output directories, as gnuplot scripts plus the derived
// data they read (used by `petune plot`). Nothing here runs gnuplot or
// prints: the builders only read the directory and return file contents.
//
// Adding figures for a new kind of output directory: write a builder
// `FigureSet XxxFigures(const std::filesystem::path& dir, const
// FigureContext&)` in its own plot_xxx.cpp, a DirectoryKind and its files in
// DetectDirectory (plots.cpp).
//
// The scripts name every file relative to fig_dir and are run from there
// (`cd FIGDIR && gnuplot NAME.gp`), so a directory moved together with its
// figures can still be redrawn.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace petune::cli::plots {

enum class Format { kPng, kSvg };

// Where and how the figures are written.
struct FigureContext {
  std::filesystem::path fig_dir;  // absolute, normalised; scripts, data and figures go here
  Format format = Format::kPng;
};

// A file to write into fig_dir: `name` is relative to it.
struct OutputFile {
  std::string name;
  std::string contents;
};

// The scripts (one per figure, `<figure>.gp` drawing `<figure>.<format>`)
// and the data files they read.
struct FigureSet {
  std::string kind;              // e.g. "simulate"
  std::filesystem::path source;  // the directory the figures describe
  std::vector<OutputFile> data;
  std::vector<OutputFile> scripts;
};

// Figures of a `petune simulate --out DIR` directory (trajectories.csv,
// events.csv, summary.json, problem.json). Throws petune::InputError when a
// file is missing or malformed.
FigureSet SimulationFigures(const std::filesystem::path& dir, const FigureContext& context);

// Figures of a `petune pareto --out DIR` directory (front.csv, front.json,
// hypervolume.csv): the front with the knee and the starting design, and
// the hypervolume against evaluations.
FigureSet ParetoFigures(const std::filesystem::path& dir, const FigureContext& context);

// Figures of a `petune tune --out DIR` directory (history.csv, best.json,
// summary.json when present): the objective against evaluations with the
// best feasible value so far.
FigureSet TuneFigures(const std::filesystem::path& dir, const FigureContext& context);

// Figures of a `petune robustness --out DIR` directory (scenarios.csv):
// histograms of messages and convergence time over the scenarios, box plots
// per channel of the triggers and the smallest inter-event times.
FigureSet RobustnessFigures(const std::filesystem::path& dir, const FigureContext& context);

enum class DirectoryKind { kSimulate, kTune, kPareto, kRobustness };

// What kind of petune output `dir` is; nothing when it is none. Throws
// petune::InputError when `dir` is not a directory.
std::optional<DirectoryKind> DetectDirectory(const std::filesystem::path& dir);

// Detects what kind of petune output `dir` is and builds its own figures
// (not those of the designs a tune or pareto directory holds: `petune plot`
// simulates those). Throws petune::InputError (missing directory, unknown kind).
FigureSet PlanFigures(const std::filesystem::path& dir, const FigureContext& context);

// `text` as a single-quoted gnuplot string literal ('' escapes a quote).
std::string GnuplotString(const std::string& text);

}  // namespace petune::cli::plots
