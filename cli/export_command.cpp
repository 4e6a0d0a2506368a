// `petune export DIR --pick knee|best:METRIC|ID [--format json|c-header] [-o FILE]`
//
// DIR is a pareto output directory (the picked front point) or a tune one
// (its best.json; --pick best, the default there).
// json: a complete problem file of the design (`petune simulate` reproduces
// its metrics exactly) and, next to it, FILE.provenance.json (petune
// version, spec hash, seed, metrics, certificate margins); without -o the
// problem goes to stdout and the provenance is not written.
// c-header: the design constants, one struct per follower.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "common.hpp"
#include "petune/core/errors.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/tuning/pareto.hpp"
#include "petune/tuning/tuner.hpp"

namespace petune::cli {
namespace {

struct ExportArgs {
  std::string dir;
  std::optional<std::string> pick;  // pareto: knee (default); tune: best
  std::string format = "json";
  std::string out;
};

int RunExport(const ExportArgs& args) {
  const std::filesystem::path dir(args.dir);
  nlohmann::json problem, provenance;
  std::string what;
  if (std::filesystem::exists(dir / "front.json")) {
    const nlohmann::json front = io::ReadJsonFile((dir / "front.json").string());
    const nlohmann::json& point = tuning::PickFrontPoint(front, args.pick.value_or("knee"));
    problem = tuning::PointProblemJson(front, point);
    provenance = tuning::PointProvenance(front, point, PETUNE_VERSION);
    what = "point #" + point["id"].dump();
  } else if (std::filesystem::exists(dir / "best.json") &&
             std::filesystem::exists(dir / "summary.json")) {
    if (args.pick && *args.pick != "best")
      throw InputError("--pick",
                       "a tune directory has one design: 'best' (got '" + *args.pick + "')");
    problem = io::ReadJsonFile((dir / "best.json").string());
    provenance =
        tuning::TuneProvenance(io::ReadJsonFile((dir / "summary.json").string()), PETUNE_VERSION);
    what = "the tuned design";
  } else {
    throw InputError("DIR", dir.string() +
                                ": not a petune pareto (front.json) or tune (best.json, "
                                "summary.json) output directory");
  }
  std::string text;
  if (args.format == "json") {
    text = problem.dump(2) + "\n";
  } else {
    text = tuning::DesignCHeader(io::ParseProblem(problem), provenance);
  }
  if (args.out.empty()) {
    std::cout << text;
  } else {
    WriteTextFile(args.out, text);
    if (args.format == "json")
      WriteTextFile(args.out + ".provenance.json", provenance.dump(2) + "\n");
    std::cerr << "petune export: " << what << " -> " << args.out << "\n";
  }
  return kExitOk;
}

}  // namespace

void RegisterExportCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "export",
      "Export a design of a pareto front or a tune run as a problem file or a C header "
      "(docs/pareto.md)");
  cmd->add_option("DIR", args->dir, "A petune pareto or tune output directory")->required();
  cmd->add_option("--pick", args->pick,
                  "pareto: knee (default), best:METRIC or a point id; tune: best (default)");
  cmd->add_option("--format", args->format, "json (default) or c-header")
      ->check(CLI::IsMember({"json", "c-header"}));
  cmd->add_option("-o,--output", args->out, "Output file (default: stdout)");
  cmd->callback([args, exit_code] { *exit_code = RunGuarded([&] { return RunExport(*args); }); });
}

}  // namespace petune::cli
