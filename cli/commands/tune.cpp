// `petune tune PROBLEM --spec SPEC --out DIR [--threads N] [--seed S] [--resume]`
// and `petune design PROBLEM [--spec SPEC]`.
//
// tune writes DIR/best.json (a complete problem file), DIR/history.csv,
// DIR/summary.json, DIR/report.md and DIR/run.sqlite (the journal; --resume
// continues it).
// Exit status: 0 a feasible design was found; 1 none feasible or
// interrupted (SIGINT; the journal stays consistent, resume with --resume);
// 2 bad input.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "common.hpp"
#include "mpi_run.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/metric_table.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/io/run_outputs.hpp"
#include "petune/search/internal/run_lock.hpp"
#include "petune/tuning/tuner.hpp"
#include "run_report.hpp"

namespace petune::cli {
namespace {

struct TuneArgs : SearchArgs {
  bool json = false;
};

// tune's progress: the best objective so far, the rate and the ETA.
void ShowProgress(ProgressLine& line, const tuning::Progress& p) {
  if (!line.Due(p.done >= p.budget)) return;
  char best[64] = "-";
  if (p.has_best)
    std::snprintf(best, sizeof best, "%.6g%s", p.best_objective,
                  p.best_feasible ? "" : " (infeasible)");
  char terminal[160], plain[160];
  std::snprintf(terminal, sizeof terminal, "best %s  %.0f eval/s  ETA %s", best, p.per_second,
                FormatClock(p.eta).c_str());
  std::snprintf(plain, sizeof plain, "best %s, %.0f eval/s, ETA %s", best, p.per_second,
                FormatClock(p.eta).c_str());
  line.Show(p.done, p.budget, terminal, plain);
}

int RunTune(const TuneArgs& args) {
  // First: a worker rank that fails on its input must still tell rank 0.
  const MpiRun mpi("tune", args);
  const Problem problem = LoadProblem(args.problem);
  const tuning::TuningSpec spec = tuning::ParseTuningSpec(io::ReadJsonFile(args.spec), problem);
  if (mpi.worker()) {
    // The same run as rank 0's up to its problem, then only evaluations: no
    // output directory, journal, progress or outputs.
    tuning::TuneOptions options;
    if (args.seed >= 0) options.seed = static_cast<std::uint64_t>(args.seed);
    if (args.budget > 0) options.budget = args.budget;
    options.cancel = SigintScope::Flag();
    options.backend = mpi.backend();
    const SigintScope sigint;
    tuning::Tune(problem, spec, options);
    return kExitOk;
  }
  const std::filesystem::path dir = CreateOutputDirectory(args.out, "--out");
  const tuning::RunDirectoryLock lock(dir.string(), "--out");  // one writer per directory

  tuning::TuneOptions options;
  options.backend = mpi.backend();
  options.threads = args.threads;
  options.journal_path = (dir / "run.sqlite").string();
  options.resume = args.resume;
  if (args.seed >= 0) options.seed = static_cast<std::uint64_t>(args.seed);
  if (args.budget > 0) options.budget = args.budget;
  options.stop = [] { return SigintScope::Interrupted(); };
  options.cancel = SigintScope::Flag();  // Ctrl-C reaches inside a simulation
  if (!args.resume) options.on_start = [dir] { io::RemoveRunOutputs(dir.string()); };
  tuning::TuneSummary s;
  {
    ProgressLine line("tune");  // ends its line however the run ends
    options.on_progress = [&](const tuning::Progress& p) { ShowProgress(line, p); };
    const SigintScope sigint;
    s = tuning::Tune(problem, spec, options);
  }

  if (const std::string line = mpi.Summary(); !line.empty())
    std::cerr << "petune: " << line << "\n";
  // One set: outputs.json says "incomplete" until the last file is in place;
  // a signal meanwhile waits for the set to be complete.
  const SigintScope writing;
  io::BeginRunOutputs(dir.string(), "tune");
  WriteTextFile(dir / "best.json", tuning::BestProblemJson(s).dump(2) + "\n");
  tuning::WriteHistoryCsv((dir / "history.csv").string(), s, spec);
  WriteTextFile(dir / "report.md", tuning::ReportMarkdown(s, spec));
  nlohmann::json summary = tuning::TuneSummaryJson(s, spec);
  summary["petune_version"] = PETUNE_VERSION;
  summary["command_line"] = ProcessCommandLine();  // for the report written again later
  WriteTextFile(dir / "summary.json", summary.dump(2) + "\n");
  WriteUnitsFile(dir);
  std::vector<std::string> outputs = {"best.json", "history.csv", "report.md", "summary.json",
                                      "units.json"};
  const std::optional<WrittenReport> page =
      TryWriteRunReport(dir, args.out, report::RunKind::kTune);
  if (page) outputs.push_back(report::kReportFile);
  io::FinishRunOutputs(dir.string(), "tune", outputs);
  if (SigintScope::Interrupted())
    std::cerr << "petune: interrupted while the outputs were written; they were completed first\n";
  const bool interrupted_writing = SigintScope::Interrupted();

  auto metric = [](const objectives::MetricValues& m, const std::string& k) {
    const auto it = m.find(k);
    return it == m.end() ? std::nan("") : it->second;
  };
  if (args.json) {
    // summary.json without the starting problem (the input), plus where it went.
    nlohmann::json j = summary;
    j.erase("problem");
    j["out"] = args.out;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << s.BriefReport() << "\n";
    if (!s.stages.empty())
      std::printf("stages (evaluations): %s\n", tuning::StagesText(s.stages, "-").c_str());
    if (!s.hint.empty()) std::cout << "hint: " << s.hint << "\n";
    for (const std::string& w : s.warnings)
      std::cerr << "petune: warning: best design: " << w << "\n";
    // "convergence_time 4.58 s", or "not converged" (it read "nan s").
    const auto convergence = [&](const objectives::MetricValues& m) {
      const double t = metric(m, MetricKey(MetricId::kConvergenceTime));
      char text[64];
      std::snprintf(text, sizeof text, "%g s", t);
      return std::isnan(t) ? std::string("not converged") : std::string(text);
    };
    std::printf("start: messages %g, convergence_time %s;  ",
                metric(s.baseline.metrics, MetricKey(MetricId::kMessages)),
                convergence(s.baseline.metrics).c_str());
    if (s.optimize.best_index < 0)
      std::printf("best: none yet (no evaluation was journalled)\n");
    else
      std::printf("best: messages %g, convergence_time %s\n",
                  metric(s.best.metrics, MetricKey(MetricId::kMessages)),
                  convergence(s.best.metrics).c_str());
    std::cout << "wrote " << Printable((dir / "best.json").string())
              << ", history.csv, summary.json, report.md, units.json, outputs.json, run.sqlite"
              << (page ? ", report.html" : "") << "\n";
    if (page)
      std::cout << "report: " << Printable(page->file.string()) << " (" << DescribeReport(*page)
                << ")\n";
  }
  if (s.status == tuning::TuneStatus::kStopped) {
    if (const std::string why = mpi.Failure(); !why.empty()) std::cerr << "petune: " << why << "\n";
    std::cerr << "petune: interrupted after " << s.optimize.evaluations
              << " evaluations; continue with --resume\n";
    return kExitFailed;
  }
  if (interrupted_writing) return kExitFailed;
  return s.best_feasible ? kExitOk : kExitFailed;
}

}  // namespace

void RegisterTuneCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<TuneArgs>();
  CLI::App* cmd = app.add_subcommand("tune", "Tune a design by simulation (spec: docs/tuning.md)");
  AddSearchArgs(cmd, args.get(), "Tuning spec (JSON)");
  cmd->add_flag("--json", args->json, "Print the result as one JSON object");
  cmd->callback([args, exit_code] { *exit_code = RunGuarded([&] { return RunTune(*args); }); });
}

}  // namespace petune::cli
