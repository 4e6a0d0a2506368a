// petune robustness SOURCE --scenarios SPEC [--pick P] [--set NAME=VALUE]... [--count N] [--seed S]
//                          [--threads N] [--out DIR] [--json]
//
// A Monte-Carlo study of one design (docs/robustness.md): SOURCE is any
// design petune export reads (a problem file, a tune, pareto or simulate
// directory); SPEC a JSON file with a "scenarios" section (a tuning spec
// will do) or that section alone. Prints the distribution of messages,
// convergence time, errors and inter-event times over the scenarios; --out
// writes robustness.json, scenarios.csv, design.json and units.json.
#include "petune/objectives/robustness.hpp"

#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <vector>

#include "common.hpp"
#include "petune/core/errors.hpp"
#include "petune/io/choices.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/io/run_outputs.hpp"
#include "petune/objectives/scenario_spec.hpp"
#include "petune/objectives/units.hpp"
#include "run_report.hpp"

namespace petune::cli {
namespace {

struct RobustnessArgs {
  std::string source;
  std::optional<std::string> pick;
  std::vector<std::string> sets;
  std::string scenarios;
  std::optional<long long> count;
  std::optional<long long> seed;
  int threads = 0;
  std::string out;
  bool json = false;
};

std::string StatCell(double x) {
  if (std::isnan(x)) return "-";
  std::ostringstream os;
  os << std::setprecision(4) << x;
  return os.str();
}

void PrintTable(std::ostream& os, const objectives::RobustnessSummary& s) {
  os << std::left << std::setw(22) << "metric" << std::right;
  for (double q : s.levels) {
    std::ostringstream head;
    head << (q == 0 ? "min" : q == 1 ? "max" : "q" + StatCell(q));
    os << std::setw(10) << head.str();
  }
  os << std::setw(10) << "mean" << std::setw(10) << "undef."
     << "\n";
  for (const objectives::MetricDistribution& d : s.metrics) {
    const std::string unit = objectives::UnitOf(d.name);
    os << std::left << std::setw(22) << (unit.empty() ? d.name : d.name + " [" + unit + "]")
       << std::right;
    for (double v : d.quantiles) os << std::setw(10) << StatCell(v);
    os << std::setw(10) << StatCell(d.mean) << std::setw(10) << d.undefined << "\n";
  }
}

int RunRobustness(const RobustnessArgs& args) {
  io::ExportSource source = io::LoadExportSource(args.source, args.pick, PETUNE_VERSION);
  // --set applies to the design studied (e.g. measurement_noise, loss_b).
  for (const std::string& set : args.sets) io::ApplyOverride(source.problem, set);
  const Problem design = io::ParseProblem(source.problem);
  objectives::ScenarioFileOptions file;
  file.count = args.count;
  file.seed = args.seed;
  const objectives::ScenarioOptions scenarios =
      objectives::ReadScenarioFile(io::ReadJsonFile(args.scenarios), design, file);
  std::filesystem::path dir;
  if (!args.out.empty()) dir = CreateOutputDirectory(args.out, "--out");

  objectives::RobustnessOptions options;
  options.threads = args.threads;
  options.cancel = SigintScope::Flag();
  ProgressLine progress("robustness", "scenarios");
  options.progress = [&](std::int64_t done, std::int64_t total) {
    if (progress.Due(done == total)) progress.Show(done, total, "scenarios", "");
  };
  objectives::RobustnessSummary summary;
  try {
    const SigintScope interrupt;
    summary = objectives::StudyRobustness(design, scenarios, options);
  } catch (const Cancelled&) {
    std::cerr << "petune: interrupted; nothing written\n";
    return kExitFailed;
  }
  nlohmann::json j = objectives::RobustnessToJson(summary);
  j["design"] = source.what;
  j["source"] = args.source;
  j["scenario_seed"] = scenarios.seed;
  std::optional<WrittenReport> page;
  if (!dir.empty()) {
    j["command_line"] = ProcessCommandLine();  // for the report written again later
    WriteTextFile(dir / "robustness.json", j.dump(2) + "\n");
    WriteTextFile(dir / "scenarios.csv", objectives::ScenariosCsv(summary));
    WriteTextFile(dir / "design.json", io::ReadableJson(source.problem));
    WriteUnitsFile(dir);
    page = TryWriteRunReport(dir, args.out, report::RunKind::kRobustness);
  }
  if (args.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "petune robustness: " << source.what << "\n" << summary.BriefReport() << "\n";
    if (summary.worst_margin_T_scenario >= 0)
      std::cout << "worst certificate margins: margin_T " << StatCell(summary.worst_margin_T)
                << " (scenario " << summary.worst_margin_T_scenario << "), margin_Ts "
                << StatCell(summary.worst_margin_Ts) << " (scenario "
                << summary.worst_margin_Ts_scenario << ")\n";
    std::cout << "\n";
    PrintTable(std::cout, summary);
    if (!dir.empty())
      std::cout << "\nwrote " << Printable(args.out)
                << "/{robustness.json, scenarios.csv, design.json, units.json"
                << (page ? ", report.html" : "") << "}\n";
  }
  return kExitOk;
}

}  // namespace

void RegisterRobustnessCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<RobustnessArgs>();
  CLI::App* cmd = app.add_subcommand(
      "robustness",
      "Monte-Carlo study of one design over a scenario set (perturbed initial states, leader, "
      "plants A_i/B_i, S's frequency; with --set, noise, lost and delayed messages): quantiles of "
      "messages, convergence time, errors and "
      "inter-event times, the share that converges, each scenario certified on its own plant "
      "(docs/robustness.md)");
  cmd->add_option("SOURCE", args->source,
                  "The design: a problem file, or a petune tune, pareto or simulate directory")
      ->required();
  cmd->add_option("--scenarios", args->scenarios,
                  "JSON file with a \"scenarios\" section (a tuning spec will do) or that section "
                  "alone: count, seed, x0_spread, v0_spread, A/B_relative/absolute_spread, "
                  "S_frequency_spread (docs/tuning.md)")
      ->required();
  cmd->add_option("--pick", args->pick,
                  "pareto: knee (default), best:METRIC or a point id; tune: best (default)");
  cmd->add_option("--set", args->sets,
                  "Override a parameter of the design, NAME=VALUE (repeatable), e.g. --set "
                  "measurement_noise=0.01 --set loss_b=0.1; also loss_a, loss_c, delay_a, "
                  "delay_b, delay_c (s), delay_distribution=" +
                      io::JoinChoices<DelayDistribution>("|") +
                      ", the seeds noise_seed, loss_seed, delay_seed");
  cmd->add_option("--count", args->count, "Override the section's scenario count");
  cmd->add_option("--seed", args->seed, "Override the scenario seed");
  cmd->add_option("--threads", args->threads, "Worker threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--out", args->out,
                  "Write robustness.json, scenarios.csv, design.json, units.json and report.html "
                  "(the interactive page, docs/report.md) here");
  cmd->add_flag("--json", args->json, "Print robustness.json on stdout instead of the table");
  cmd->callback(
      [args, exit_code] { *exit_code = RunGuarded([&] { return RunRobustness(*args); }); });
}

}  // namespace petune::cli
