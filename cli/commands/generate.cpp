// `petune generate FAMILY -N N [options] [-o FILE]`: a problem file for a
// generated network (graph family, plant family, pole-placement gains;
// petune::generate, generate/).
//
// Exit status: 0 written; 2 bad input (RunGuarded).
#include <CLI/CLI.hpp>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common.hpp"
#include "petune/core/errors.hpp"
#include "petune/generate/network.hpp"
#include "petune/io/internal/files.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/io/run_outputs.hpp"

namespace petune::cli {
namespace {

struct GenerateArgs {
  std::string family;
  std::string plant = "second-order";
  std::string out;
  generate::NetworkOptions options;
};

// The library's errors name NetworkOptions' fields; the user typed options.
Problem GenerateNamingOptions(const generate::NetworkOptions& options) {
  static const std::map<std::string, std::string> kOptionOf = {{"followers", "-N"},
                                                               {"T", "--T"},
                                                               {"Ts", "--Ts"},
                                                               {"K_poles", "--K-poles"},
                                                               {"L_poles", "--L-poles"},
                                                               {"cross_edges", "--cross-edges"},
                                                               {"grid_columns", "--columns"},
                                                               {"small_world_k", "--k"},
                                                               {"rewire_probability", "--rewire"},
                                                               {"horizon", "--horizon"}};
  try {
    return generate::GenerateProblem(options);
  } catch (const InputError& e) {
    const auto it = kOptionOf.find(e.path());
    if (it == kOptionOf.end()) throw;
    throw InputError(it->second, std::string(e.what()).substr(e.path().size() + 2));
  }
}

int RunGenerate(GenerateArgs& args) {
  args.options.family = generate::ParseFamily(args.family, "FAMILY");
  args.options.plant = generate::ParsePlant(args.plant, "--plant");
  const Problem problem = GenerateNamingOptions(args.options);
  // The file must read back as this problem (ParseProblem validates it).
  const nlohmann::json document = io::ProblemToJson(problem);
  io::ParseProblem(document);
  const std::string text = io::ReadableJson(document);
  io::CheckJsonSize(args.out.empty() ? "the problem file" : "'" + args.out + "'", text.size());
  const std::string what = std::string(generate::ToString(args.options.family)) + ", " +
                           std::to_string(problem.system.N()) + " " +
                           generate::ToString(args.options.plant) + " followers, " +
                           std::to_string(problem.system.graph.edges.size()) + " edges, seed " +
                           std::to_string(args.options.seed);
  if (args.out.empty()) {
    std::cout << text;
  } else {
    WriteTextFile(args.out, text);
    std::cerr << "petune generate: " << what << " -> " << args.out << "\n";
  }
  return kExitOk;
}

}  // namespace

void RegisterGenerateCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<GenerateArgs>();
  generate::NetworkOptions& o = args->options;
  CLI::App* cmd = app.add_subcommand(
      "generate",
      "Write a problem file for a generated network: a graph family, N followers of a plant "
      "family, the paper's leader (to follower 1) and gains by pole placement");
  cmd->add_option("FAMILY", args->family,
                  "chain (1->2->...->N), ring (chain and N->1), tree (random tree, in-degree <= 2 "
                  "with --cross-edges), grid (edges right and down), small-world (directed "
                  "Watts-Strogatz)")
      ->required()
      ->check(CLI::IsMember(generate::FamilyNames()));
  cmd->add_option("-N,--followers", o.followers, "Number of followers (default 16)")
      ->check(CLI::Range(1, 100000000));
  cmd->add_option("--seed", o.seed, "Seed of every random choice: graph, plants, x0 (default 1)");
  cmd->add_option("--plant", args->plant,
                  "second-order (the paper's, damping in [-0.6, -0.1], default) or third-order "
                  "(companion form)")
      ->check(CLI::IsMember(generate::PlantNames()));
  cmd->add_option("--T", o.T, "PETM-A period T in s (design.T, eq:10-1; default 0.005)");
  cmd->add_option("--Ts", o.Ts, "Sensor period in s of every follower (eq:16-1; default: T)");
  cmd->add_option("--cross-edges", o.cross_edges,
                  "tree: extra edges, each to a follower of in-degree 1 (default N/16)")
      ->check(IntegerIn(0, 100000000, "INT"));
  cmd->add_option("--columns", o.grid_columns, "grid: columns, 1 to N (default ceil(sqrt(N)))")
      ->check(IntegerIn(1, 100000000, "INT"));
  cmd->add_option("--k", o.small_world_k,
                  "small-world: each follower hears its k ring predecessors, 1 to N - 1 "
                  "(default 2, or N - 1 if less)")
      ->check(IntegerIn(1, 100000000, "INT"));
  cmd->add_option("--rewire", o.rewire_probability,
                  "small-world: probability of redirecting an edge other than i-1 -> i "
                  "(default 0.2)");
  cmd->add_option("--K-poles", o.K_poles,
                  "Poles of A + B K, one per state, comma-separated (default -2,-3; third-order "
                  "-1.5,-2,-2.5)")
      ->delimiter(',');
  cmd->add_option("--L-poles", o.L_poles,
                  "Poles of A + L Cm, one per state, comma-separated (default -4,-5; third-order "
                  "-2,-2.5,-3)")
      ->delimiter(',');
  cmd->add_option("--horizon", o.horizon, "simulation.horizon in s (default 15)");
  cmd->add_option("-o,--output", args->out, "Output problem file (default: stdout)");
  cmd->callback([args, exit_code] { *exit_code = RunGuarded([&] { return RunGenerate(*args); }); });
}

}  // namespace petune::cli
