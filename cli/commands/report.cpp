// petune report DIR [-o FILE]
//
// Writes the interactive report of a run directory again (docs/report.md):
// DIR/report.html, one self-contained page that opens offline. simulate,
// tune, pareto and robustness --out write it themselves; this command is
// for a directory written before, or a page to put elsewhere. In a tune or
// pareto directory the new page joins the run's output set (outputs.json).
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>

#include "common.hpp"
#include "petune/core/errors.hpp"
#include "petune/io/run_outputs.hpp"
#include "run_report.hpp"

namespace petune::cli {

namespace {

namespace fs = std::filesystem;

struct ReportArgs {
  std::string dir;
  std::string out;  // empty: DIR/report.html
};

int RunReport(const ReportArgs& args) {
  const fs::path dir(args.dir);
  const std::optional<report::RunKind> kind = report::DetectRun(dir);  // checks outputs.json
  if (!kind) report::BuildReport(dir, {});  // throws the InputError saying what DIR should be
  const fs::path own = dir / report::kReportFile;
  const bool in_set =
      args.out.empty() || fs::weakly_canonical(args.out) == fs::weakly_canonical(own);
  const std::string command = io::CheckRunOutputs(dir.string(), report::kReportFile);
  WrittenReport written;
  if (in_set && !command.empty()) {
    // The page replaces the set's own: the set is incomplete while it does.
    std::vector<std::string> files = io::RunOutputSet(dir.string(), report::kReportFile);
    if (std::find(files.begin(), files.end(), report::kReportFile) == files.end())
      files.push_back(report::kReportFile);
    io::BeginRunOutputs(dir.string(), command);
    written = WriteRunReport(dir, args.dir, kind, "");
    io::FinishRunOutputs(dir.string(), command, files);
  } else {
    written = WriteRunReport(dir, args.dir, kind, "", in_set ? fs::path() : fs::path(args.out));
  }
  std::cout << "wrote " << Printable(written.file.string()) << " (" << report::RunKindName(*kind)
            << " report, " << DescribeReport(written) << ")\n";
  return kExitOk;
}

}  // namespace

void RegisterReportCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "report",
      "Write the interactive report of an output directory again: DIR/report.html, one "
      "self-contained page that opens offline in a browser (docs/report.md). pareto: the front "
      "zoomed to the reference box (hover a point for its objectives, constraints and "
      "parameters; click it for its trigger counts, trajectories, events and export command; "
      "pin up to three to compare), the hypervolume over evaluations. tune: the progress and the "
      "starting and tuned designs side by side. simulate: trajectories and events. robustness: "
      "histograms, quantiles, failing scenarios. Every page: the run's warnings and provenance. "
      "simulate, tune, pareto and robustness --out write it themselves.");
  cmd->add_option("DIR", args->dir,
                  "Output directory of `petune simulate`, `petune tune`, `petune pareto` or "
                  "`petune robustness`")
      ->required();
  cmd->add_option("-o,--out", args->out, "Write the page here instead (default DIR/report.html)")
      ->type_name("FILE");
  cmd->callback([args, exit_code] { *exit_code = RunGuarded([&] { return RunReport(*args); }); });
}

}  // namespace petune::cli
