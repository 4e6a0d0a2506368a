// `petune export SOURCE [--pick knee|best:METRIC|ID] [--format json|c-header|c] [-o OUT]`
//
// SOURCE is a pareto output directory (the picked front point), a tune one
// (its best.json; --pick best, the default there), a simulate output
// directory (its problem.json) or a problem file (e.g. `petune design --out`).
// json: a complete problem file of the design (`petune simulate` reproduces
// its metrics exactly), one matrix row per line, and, next to it,
// FILE.provenance.json (petune version, source, spec hash, seed, metrics,
// certificate margins); without -o the problem goes to stdout and the
// provenance is not written.
// c-header: the design constants, matrices, graph and options.
// c: the deployable controller (docs/deploy.md): OUT is a directory that
// receives petune_controller.h, petune_controller.c and petune_example.c.
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "common.hpp"
#include "petune/codegen/c_export.hpp"
#include "petune/core/errors.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/io/run_outputs.hpp"

namespace petune::cli {
namespace {

struct ExportArgs {
  std::string dir;
  std::optional<std::string> pick;  // pareto: knee (default); tune: best
  std::string format = "json";
  std::string out;
};

int RunExport(const ExportArgs& args) {
  const io::ExportSource source = io::LoadExportSource(args.dir, args.pick, PETUNE_VERSION);
  if (args.format == "c") {
    if (args.out.empty())
      throw InputError("-o", "--format c writes three files: give a directory with -o");
    const std::filesystem::path dir = CreateOutputDirectory(args.out, "-o");
    const codegen::ControllerSources c =
        codegen::ControllerC(io::ParseProblem(source.problem), source.provenance);
    WriteTextFile(dir / "petune_controller.h", c.header);
    WriteTextFile(dir / "petune_controller.c", c.source);
    WriteTextFile(dir / "petune_example.c", c.example);
    std::cerr << "petune export: " << Printable(source.what) << " -> " << Printable(args.out)
              << "/{petune_controller.h, petune_controller.c, petune_example.c}\n";
    return kExitOk;
  }
  std::string text;
  if (args.format == "json") {
    text = io::ReadableJson(source.problem);
  } else {
    text = codegen::DesignCHeader(io::ParseProblem(source.problem), source.provenance);
  }
  if (args.out.empty()) {
    std::cout << text;
  } else {
    WriteTextFile(args.out, text);
    if (args.format == "json")
      WriteTextFile(args.out + ".provenance.json", io::ReadableJson(source.provenance));
    std::cerr << "petune export: " << Printable(source.what) << " -> " << Printable(args.out)
              << "\n";
  }
  return kExitOk;
}

}  // namespace

void RegisterExportCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "export",
      "Export a design (pareto front point, tune result, simulate directory or problem file) "
      "as a problem file, a C header or a deployable C controller (docs/deploy.md)");
  cmd->add_option("SOURCE", args->dir,
                  "A petune pareto, tune or simulate output directory, or a problem file")
      ->required();
  cmd->add_option("--pick", args->pick,
                  "pareto: knee (default), best:METRIC or a point id; tune: best (default)");
  cmd->add_option("--format", args->format,
                  "json (default), c-header, or c (controller library + example; -o DIR)")
      ->check(CLI::IsMember({"json", "c-header", "c"}));
  cmd->add_option("-o,--output", args->out, "Output file (c: directory; default: stdout)");
  cmd->callback([args, exit_code] { *exit_code = RunGuarded([&] { return RunExport(*args); }); });
}

}  // namespace petune::cli
