// petune plot DIR [--format png|svg] [--out FIGDIR]
//
// Writes gnuplot scripts (*.gp) and the data they derive (events_petm_*.csv)
// into FIGDIR (default DIR/figures), then runs gnuplot on each script. Without
// gnuplot on PATH the scripts are still written and the command succeeds.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "common.hpp"
#include "petune/core/errors.hpp"
#include "plots.hpp"

namespace petune::cli {

namespace {

namespace fs = std::filesystem;

struct PlotArgs {
  std::string dir;
  std::string format = "png";
  std::string out_dir;  // empty: DIR/figures
};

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

// `text` single-quoted for /bin/sh.
std::string ShellQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

void WriteFile(const fs::path& file, const std::string& contents) {
  std::ofstream out(file, std::ios::binary);
  out << contents;
  out.close();
  if (!out) throw Error("cannot write '" + file.string() + "'");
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

int RunPlot(const PlotArgs& args) {
  plots::FigureContext context;
  context.format = args.format == "svg" ? plots::Format::kSvg : plots::Format::kPng;
  const fs::path dir(args.dir);
  context.fig_dir = fs::absolute(args.out_dir.empty() ? dir / "figures" : fs::path(args.out_dir))
                        .lexically_normal();
  const plots::FigureSet set = plots::PlanFigures(dir, context);

  std::error_code ec;
  fs::create_directories(context.fig_dir, ec);
  if (ec) {
    throw Error("cannot create directory '" + context.fig_dir.string() + "': " + ec.message());
  }
  for (const plots::OutputFile& file : set.data)
    WriteFile(context.fig_dir / file.name, file.contents);
  for (const plots::OutputFile& file : set.scripts) {
    WriteFile(context.fig_dir / file.name, file.contents);
  }
  const std::string figdir = context.fig_dir.string();

  const std::optional<fs::path> gnuplot = FindOnPath("gnuplot");
  if (!gnuplot) {
    // The suggested command, with the directory quoted for the shell when needed.
    const bool plain = figdir.find_first_not_of(
                           "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789/._-+") ==
                       std::string::npos;
    std::cerr << "petune: gnuplot not found: wrote the scripts and data to " << figdir
              << "; install gnuplot-nox and run gnuplot " << (plain ? figdir : ShellQuote(figdir))
              << "/*.gp\n";
    return kExitOk;
  }

  const char* extension = context.format == plots::Format::kSvg ? "svg" : "png";
  int failures = 0;
  std::string figures;
  for (const plots::OutputFile& file : set.scripts) {
    const fs::path script = context.fig_dir / file.name;
    const std::string stem = script.stem().string();
    const fs::path figure = context.fig_dir / (stem + "." + extension);
    fs::remove(figure, ec);
    const RunOutput run = Run(ShellQuote(gnuplot->string()) + " " + ShellQuote(script.string()));
    Relay(file.name, run.text);
    if (run.status != 0 || !fs::is_regular_file(figure, ec)) {
      std::cerr << "petune: gnuplot failed on " << script.string()
                << (run.status > 0 ? " (exit status " + std::to_string(run.status) + ")" : "")
                << "\n";
      ++failures;
      continue;
    }
    figures += (figures.empty() ? "" : ", ") + stem + "." + extension;
  }
  if (failures > 0) {
    throw Error(std::to_string(failures) + " of " + std::to_string(set.scripts.size()) +
                " figures failed; the scripts are in " + figdir);
  }
  std::cout << "plotted " << set.kind << " output " << set.source.string() << "\nwrote " << figdir
            << "/{" << figures << "} (scripts: *.gp)\n";
  return kExitOk;
}

}  // namespace

void RegisterPlotCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<PlotArgs>();
  CLI::App* cmd = app.add_subcommand(
      "plot",
      "Draw figures of an output directory with gnuplot: for `simulate --out DIR`, outputs vs "
      "the leader's reference, errors, event rasters, inter-event times and inputs. The "
      "gnuplot scripts and derived data are always written next to the figures.");
  cmd->add_option("DIR", args->dir, "Output directory of `petune simulate --out DIR`")->required();
  cmd->add_option("--format", args->format, "Figure format (default png)")
      ->check(CLI::IsMember({"png", "svg"}));
  cmd->add_option("--out", args->out_dir,
                  "Directory for the figures, scripts and data (default DIR/figures)");
  cmd->callback([args, exit_code] { *exit_code = RunGuarded([&] { return RunPlot(*args); }); });
}

}  // namespace petune::cli
