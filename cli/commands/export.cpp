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
// receives petune_controller.h, petune_controller.c and petune_example.c;
// with --follower I one agent's library alone (no example); with
// --follower all every agent's in agent_K/, the units unit_K.c and
// petune_network.c, their closed loop. --real float: single precision.
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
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
  std::string follower;         // c: "" (the whole network), "all" or 1..N
  std::string real = "double";  // c: double or float
};

// --follower's follower (0-based), or -1 for "all".
int FollowerArgument(const std::string& text, int N) {
  if (text == "all") return -1;
  std::size_t used = 0;
  int k = 0;
  try {
    k = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || k < 1 || k > N)
    throw InputError("--follower", "'" + text + "' is not a follower: give 1 to " +
                                       std::to_string(N) + " or all");
  return k - 1;
}

int RunExport(const ExportArgs& args) {
  const io::ExportSource source = io::LoadExportSource(args.dir, args.pick, PETUNE_VERSION);
  if (args.format != "c" && (!args.follower.empty() || args.real != "double"))
    throw InputError(args.follower.empty() ? "--real" : "--follower",
                     "applies to --format c only");
  if (args.format == "c") {
    if (args.out.empty())
      throw InputError("-o", "--format c writes several files: give a directory with -o");
    const Problem problem = io::ParseProblem(source.problem);
    const codegen::CRealType real =
        args.real == "float" ? codegen::CRealType::kFloat : codegen::CRealType::kDouble;
    const int follower =
        args.follower.empty() ? -2 : FollowerArgument(args.follower, problem.system.N());
    if (real == codegen::CRealType::kFloat)
      for (const std::string& advice : codegen::FloatAdvice(problem))
        std::cerr << "petune export: warning: --real float: " << advice << "\n";
    // Generated before the directory is made: a bad problem leaves nothing behind.
    if (follower == -2) {
      const codegen::ControllerSources c = codegen::ControllerC(problem, source.provenance, real);
      const std::filesystem::path dir = CreateOutputDirectory(args.out, "-o");
      WriteTextFile(dir / "petune_controller.h", c.header);
      WriteTextFile(dir / "petune_controller.c", c.source);
      WriteTextFile(dir / "petune_example.c", c.example);
      std::cerr << "petune export: " << Printable(source.what) << " -> " << Printable(args.out)
                << "/{petune_controller.h, petune_controller.c, petune_example.c}\n";
    } else if (follower >= 0) {
      const codegen::ControllerSources c =
          codegen::AgentC(problem, source.provenance, follower, real);
      const std::filesystem::path dir = CreateOutputDirectory(args.out, "-o");
      WriteTextFile(dir / "petune_controller.h", c.header);
      WriteTextFile(dir / "petune_controller.c", c.source);
      std::cerr << "petune export: " << Printable(source.what) << " follower " << follower + 1
                << " -> " << Printable(args.out) << "/{petune_controller.h, petune_controller.c}\n";
    } else {
      const codegen::NetworkSources n = codegen::AgentsC(problem, source.provenance, real);
      const std::filesystem::path dir = CreateOutputDirectory(args.out, "-o");
      for (std::size_t k = 0; k < n.agents.size(); ++k) {
        const std::filesystem::path agent = dir / ("agent_" + std::to_string(k + 1));
        std::filesystem::create_directories(agent);
        WriteTextFile(agent / "petune_controller.h", n.agents[k].header);
        WriteTextFile(agent / "petune_controller.c", n.agents[k].source);
        WriteTextFile(dir / ("unit_" + std::to_string(k + 1) + ".c"), n.units[k]);
      }
      WriteTextFile(dir / "petune_units.h", n.units_header);
      WriteTextFile(dir / "petune_network.c", n.network);
      std::cerr << "petune export: " << Printable(source.what) << " -> " << Printable(args.out)
                << "/{agent_1..agent_" << n.agents.size() << "/petune_controller.{h,c}, unit_1..unit_"
                << n.agents.size() << ".c, petune_units.h, petune_network.c}\n";
    }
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
  cmd->add_option("--follower", args->follower,
                  "c: one agent's firmware, follower I (1-based) alone, stepping on its own "
                  "instants; or all: every agent as a unit with their closed loop "
                  "petune_network.c (docs/deploy.md, \"One agent\")");
  cmd->add_option("--real", args->real,
                  "c: double (default; reproduces simulate bit for bit) or float (single "
                  "precision: float constants, expf, sqrtf; for single-precision FPUs)")
      ->check(CLI::IsMember({"double", "float"}));
  cmd->callback([args, exit_code] { *exit_code = RunGuarded([&] { return RunExport(*args); }); });
}

}  // namespace petune::cli
