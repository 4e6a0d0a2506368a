// `petune pareto PROBLEM --spec SPEC --out DIR [--threads N] [--seed S] [--resume]`
//
// Multi-objective search (docs/pareto.md). Writes DIR/front.csv,
// DIR/front.json, DIR/hypervolume.csv and DIR/run.sqlite (the journal;
// --resume continues it). Exit status: 0 a front was found; 1 nothing
// feasible (the least-infeasible designs are reported) or interrupted; 2 bad
// input.
#include "petune/tuning/pareto.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "common.hpp"
#include "mpi_run.hpp"
#include "petune/core/errors.hpp"
#include "petune/io/internal/files.hpp"
#include "petune/io/internal/spec_values.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/io/run_outputs.hpp"
#include "petune/search/internal/run_lock.hpp"
#include "petune/tuning/simulation_problem.hpp"
#include "run_report.hpp"

namespace petune::cli {
namespace {

struct ParetoArgs : SearchArgs {
  std::vector<std::string> initial;      // --initial FILE...
  std::optional<std::string> reference;  // --reference 400,10 (given empty: an error)
  bool no_prune = false;
  bool json = false;
};

// "400,10" -> {400, 10}; every item a finite decimal number (5e-324 too).
std::vector<double> ParseReference(const std::string& text) {
  std::vector<double> out;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    const std::optional<double> v = io::spec_json::ParseDecimal(text.substr(pos, comma - pos));
    if (!v)
      throw InputError("--reference", "expected finite numbers separated by commas, e.g. 400,10" +
                                          std::string(text.empty() ? " (got an empty value)" : ""));
    out.push_back(*v);
    pos = comma + 1;
  }
  return out;
}

// evaluations.csv: every evaluation's status, feasibility (status ok and
// every constraint met) and objectives, for the report's view of every
// evaluated point (the journal holds them too, but only the search reads it).
void WriteEvaluationsCsv(const std::filesystem::path& file, const tuning::ParetoSummary& s) {
  const std::size_t nobj = s.objective_names.size();
  io::WriteFileAtomically(file.string(), [&](std::ostream& out) {
    out << "index,status,feasible";
    for (const std::string& name : s.objective_names) out << "," << name;
    out << "\n";
    char number[32];
    for (const auto& r : s.history) {
      const auto& fitness = r.detail.fitness;
      bool feasible = r.detail.evaluation.status == objectives::EvaluationStatus::kOk;
      for (std::size_t k = nobj; k < static_cast<std::size_t>(fitness.size()); ++k)
        feasible = feasible && fitness[k] <= 0;
      out << r.index << "," << objectives::EvaluationStatusName(r.detail.evaluation.status) << ","
          << (feasible ? 1 : 0);
      for (std::size_t k = 0; k < nobj; ++k) {
        std::snprintf(number, sizeof number, "%.9g",
                      k < static_cast<std::size_t>(fitness.size()) ? fitness[k] : std::nan(""));
        out << "," << number;
      }
      out << "\n";
    }
  });
}

// pareto's progress: generation, front size, hypervolume and the ETA.
void ShowProgress(ProgressLine& line, const tuning::ParetoProgress& p) {
  if (!line.Due()) return;
  char terminal[160], plain[160];
  std::snprintf(terminal, sizeof terminal, "gen %lld front %zu HV %.6g  ETA %s",
                static_cast<long long>(p.generation), p.front_size, p.hypervolume,
                FormatClock(p.eta).c_str());
  std::snprintf(plain, sizeof plain, "generation %lld, front %zu, hypervolume %.6g, ETA %s",
                static_cast<long long>(p.generation), p.front_size, p.hypervolume,
                FormatClock(p.eta).c_str());
  line.Show(p.done, p.budget, terminal, plain);
}

int RunPareto(const ParetoArgs& args) {
  // First: a worker rank that fails on its input must still tell rank 0.
  std::vector<std::string> inputs = args.initial;
  inputs.push_back(args.reference ? "reference " + *args.reference : "no reference");
  inputs.push_back(args.no_prune ? "no-prune" : "prune");
  const MpiRun mpi("pareto", args, inputs);
  const Problem problem = LoadProblem(args.problem);
  const tuning::TuningSpec spec = tuning::ParseTuningSpec(io::ReadJsonFile(args.spec), problem);
  const bool worker = mpi.worker();
  // A worker builds the same run as rank 0's up to its problem, then only
  // evaluates: no output directory, journal, progress or outputs.
  const std::filesystem::path dir =
      worker ? std::filesystem::path() : CreateOutputDirectory(args.out, "--out");
  std::optional<tuning::RunDirectoryLock> lock;  // one writer per directory
  if (!worker) lock.emplace(dir.string(), "--out");

  tuning::ParetoOptions options;
  options.backend = mpi.backend();
  options.threads = args.threads;
  options.journal_path = worker ? "" : (dir / "run.sqlite").string();
  options.resume = args.resume && !worker;
  if (args.seed >= 0) options.seed = static_cast<std::uint64_t>(args.seed);
  if (args.budget > 0) options.budget = args.budget;
  if (args.reference) options.reference = ParseReference(*args.reference);
  options.prune = !args.no_prune;
  options.stop = [] { return SigintScope::Interrupted(); };
  options.cancel = SigintScope::Flag();  // Ctrl-C reaches inside a simulation
  if (!args.resume && !worker) options.on_start = [dir] { io::RemoveRunOutputs(dir.string()); };
  for (const std::string& file : args.initial) {
    ProblemArgs initial;
    initial.file = file;
    options.initial_designs.push_back({file, LoadProblem(initial)});
  }
  if (worker) {
    const SigintScope sigint;
    tuning::RunPareto(problem, spec, options);
    return kExitOk;
  }
  tuning::ParetoSummary s;
  {
    ProgressLine line("pareto");  // ends its line however the run ends
    options.on_generation = [&](const tuning::ParetoProgress& p) { ShowProgress(line, p); };
    const SigintScope sigint;
    s = tuning::RunPareto(problem, spec, options);
  }
  if (const std::string line = mpi.Summary(); !line.empty())
    std::cerr << "petune: " << line << "\n";

  // One set: outputs.json says "incomplete" until the last file is in place;
  // a signal meanwhile waits for the set to be complete.
  const SigintScope writing;
  io::BeginRunOutputs(dir.string(), "pareto");
  nlohmann::json front = tuning::FrontJson(s, spec);
  front["petune_version"] = PETUNE_VERSION;
  front["command_line"] = ProcessCommandLine();  // for the report written again later
  WriteTextFile(dir / "front.json", front.dump(2) + "\n");
  tuning::WriteFrontCsv((dir / "front.csv").string(), s, spec);
  tuning::WriteHypervolumeCsv((dir / "hypervolume.csv").string(), s);
  WriteEvaluationsCsv(dir / "evaluations.csv", s);
  WriteTextFile(dir / "report.md", tuning::ParetoReportMarkdown(s, spec));
  WriteUnitsFile(dir);
  std::vector<std::string> outputs = {"front.json",      "front.csv", "hypervolume.csv",
                                      "evaluations.csv", "report.md", "units.json"};
  const std::optional<WrittenReport> page =
      TryWriteRunReport(dir, args.out, report::RunKind::kPareto);
  if (page) outputs.push_back(report::kReportFile);
  io::FinishRunOutputs(dir.string(), "pareto", outputs);
  if (SigintScope::Interrupted())
    std::cerr << "petune: interrupted while the outputs were written; they were completed first\n";
  const bool interrupted_writing = SigintScope::Interrupted();
  if (args.json) {
    nlohmann::json j = tuning::ParetoSummaryJson(s);
    j["petune_version"] = PETUNE_VERSION;
    j["output_directory"] = dir.string();
    std::cout << j.dump(2) << "\n";
    for (const std::string& note : s.notes) std::cerr << "petune: note: " << note << "\n";
    if (s.status == tuning::ParetoStatus::kStopped || interrupted_writing) return kExitFailed;
    return s.front.empty() ? kExitFailed : kExitOk;
  }

  std::cout << s.BriefReport() << "\n";
  for (const std::string& note : s.notes) std::cerr << "petune: note: " << note << "\n";
  std::printf("reference point (%s):", s.reference_rule.c_str());
  for (double r : s.reference) std::printf(" %g", r);
  if (!s.default_reference.empty() && s.default_reference != s.reference) {
    std::printf("; default rule (1.1 x the start):");
    for (double r : s.default_reference) std::printf(" %g", r);
    std::printf(", hypervolume %g",
                s.hypervolume.empty() ? 0.0 : s.hypervolume.back().hypervolume_default_rule);
  }
  if (!s.scope.empty())
    std::printf(
        "\nscope: %lld evaluations out of scope, %lld pruned (%.0f s of simulated time, "
        "about %.1f s of computing saved)",
        static_cast<long long>(s.out_of_scope), static_cast<long long>(s.pruned),
        s.pruned_simulated_time_saved, s.pruned_wall_time_saved);
  if (s.stages.size() > 1) {
    std::printf("\nstages (evaluations): %s", tuning::StagesText(s.stages, "-").c_str());
  }
  if (s.lag > 0) std::printf("\nevaluation: %s", tuning::EvaluationText(s.lag).c_str());
  std::printf("\nstarting design:");
  for (std::size_t k = 0; k < s.objective_names.size(); ++k)
    std::printf(" %s %g", s.objective_names[k].c_str(), s.baseline_objectives[k]);
  std::printf("\n");
  if (s.knee >= 0) {
    const tuning::ParetoPoint& k = s.front[static_cast<std::size_t>(s.knee)];
    std::printf("knee #%lld:", static_cast<long long>(k.id));
    for (std::size_t j = 0; j < s.objective_names.size(); ++j)
      std::printf(" %s %g", s.objective_names[j].c_str(), k.objectives[j]);
    std::printf("\n");
  }
  for (const auto& [label, id] : s.initial_points) {
    const auto& r = s.history[static_cast<std::size_t>(id)];
    std::printf("initial design %s (#%lld):", label.c_str(), static_cast<long long>(id));
    for (std::size_t j = 0; j < s.objective_names.size() && j < r.detail.fitness.size(); ++j)
      std::printf(" %s %g", s.objective_names[j].c_str(), r.detail.fitness[j]);
    const bool on_front =
        std::any_of(s.front.begin(), s.front.end(), [wanted = id](const tuning::ParetoPoint& p) {
          return p.id == wanted;  // clang 14: no binding capture
        });
    std::printf("%s\n", on_front ? " (on the front)" : "");
  }
  std::size_t dominating = 0;
  for (const tuning::ParetoPoint& p : s.front)
    if (tuning::Dominates(p.objectives, s.baseline_objectives)) ++dominating;
  std::printf("%zu of %zu front points dominate the starting design\n", dominating, s.front.size());
  if (s.front.empty()) {
    std::cout << "no feasible design (certified, converged and within the spec's constraints) "
                 "was found; the least infeasible:\n";
    const std::size_t nobj = s.objective_names.size();
    for (std::int64_t i : s.least_infeasible) {
      const auto& r = s.history[static_cast<std::size_t>(i)];
      std::printf("  #%lld %s", static_cast<long long>(i),
                  objectives::EvaluationStatusName(r.detail.evaluation.status));
      if (r.detail.evaluation.status == objectives::EvaluationStatus::kOk) {
        std::printf(", violates the constraints by %g (normalised)",
                    tuning::ConstraintViolation(r.detail.fitness, nobj));
      } else if (!r.detail.evaluation.reason.empty()) {
        std::printf(" (%s)", r.detail.evaluation.reason.c_str());
      }
      std::printf(":");
      for (std::size_t j = 0; j < nobj && j < r.detail.fitness.size(); ++j)
        std::printf(" %s %g", s.objective_names[j].c_str(), r.detail.fitness[j]);
      std::printf("\n");
    }
  }
  std::cout
      << "wrote " << Printable((dir / "front.csv").string())
      << ", front.json, hypervolume.csv, evaluations.csv, report.md, units.json, outputs.json, "
         "run.sqlite"
      << (page ? ", report.html" : "") << "\n";
  if (page)
    std::cout << "report: " << Printable(page->file.string()) << " (" << DescribeReport(*page)
              << ")\n";
  if (s.status == tuning::ParetoStatus::kStopped) {
    if (const std::string why = mpi.Failure(); !why.empty()) std::cerr << "petune: " << why << "\n";
    std::cerr << "petune: interrupted after " << s.evaluations
              << " evaluations; continue with --resume\n";
    return kExitFailed;
  }
  if (interrupted_writing) return kExitFailed;
  return s.front.empty() ? kExitFailed : kExitOk;
}

}  // namespace

void RegisterParetoCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<ParetoArgs>();
  CLI::App* cmd = app.add_subcommand(
      "pareto", "Multi-objective search: Pareto front, hypervolume, knee (docs/pareto.md)");
  AddSearchArgs(cmd, args.get(), "Tuning spec with a list of objectives (JSON)");
  cmd->add_option("--initial", args->initial,
                  "A known design (problem file of the same system, e.g. a tune run's "
                  "best.json) to put into the initial population; repeatable")
      ->type_name("FILE")
      ->check(CLI::ExistingFile)
      ->take_all()
      ->allow_extra_args(false);
  cmd->add_option("--reference", args->reference,
                  "Hypervolume reference point, one number per objective (e.g. 400,10); "
                  "overrides pareto.reference. Designs outside its box are out of scope")
      ->type_name("R1,R2[,R3]");
  cmd->add_flag("--json", args->json, "Print the run's summary as one JSON object");
  cmd->add_flag("--no-prune", args->no_prune,
                "Simulate out-of-scope designs to the horizon (the front is the same; "
                "for comparisons)");
  cmd->callback([args, exit_code] { *exit_code = RunGuarded([&] { return RunPareto(*args); }); });
}

}  // namespace petune::cli
