// `petune export DIR --pick knee|best:METRIC|ID [--format json|c-header] [-o FILE]`
//
// json: a complete problem file of the picked front point (`petune simulate`
// reproduces its metrics exactly) and, next to it, FILE.provenance.json
// (petune version, spec hash, seed, metrics, certificate margins); without
// -o the problem goes to stdout and the provenance is not written.
// c-header: the design constants, one struct per follower.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "common.hpp"
#include "petune/core/errors.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/tuning/pareto.hpp"

namespace petune::cli {
namespace {

struct ExportArgs {
  std::string dir;
  std::string pick = "knee";
  std::string format = "json";
  std::string out;
};

int RunExport(const ExportArgs& args) {
  const std::filesystem::path file = std::filesystem::path(args.dir) / "front.json";
  if (!std::filesystem::exists(file))
    throw InputError("DIR", file.string() + " not found (a petune pareto output directory)");
  const nlohmann::json front = io::ReadJsonFile(file.string());
  const nlohmann::json& point = tuning::PickFrontPoint(front, args.pick);
  const nlohmann::json problem = tuning::PointProblemJson(front, point);
  const nlohmann::json provenance = tuning::PointProvenance(front, point, PETUNE_VERSION);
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
    std::cerr << "petune export: point #" << point["id"] << " -> " << args.out << "\n";
  }
  return kExitOk;
}

}  // namespace

void RegisterExportCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd =
      app.add_subcommand("export", "Export a design of a pareto front (docs/pareto.md)");
  cmd->add_option("DIR", args->dir, "A petune pareto output directory")->required();
  cmd->add_option("--pick", args->pick, "knee (default), best:METRIC or a point id");
  cmd->add_option("--format", args->format, "json (default) or c-header")
      ->check(CLI::IsMember({"json", "c-header"}));
  cmd->add_option("-o,--output", args->out, "Output file (default: stdout)");
  cmd->callback([args, exit_code] { *exit_code = RunGuarded([&] { return RunExport(*args); }); });
}

}  // namespace petune::cli
