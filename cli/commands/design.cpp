// `petune design PROBLEM [--spec SPEC] [--out FILE] [--json]`: a certified
// design from the theory alone (Ipopt, no simulation): the largest
// guaranteed inter-event times at a required decay rate. FILE is a complete
// problem file, a starting point for `petune tune`, written only when the
// design succeeds. The problem file may leave out K and L (the design sets
// them). After a design it simulates the starting and the designed problem
// once each and prints their messages and convergence times side by side
// (the start only when it has its gains). Exit status: 0 designed and
// certified; 1 the design failed (why, on stderr; FILE not written); 2 bad
// input.
#include "petune/design/design.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "common.hpp"
#include "petune/core/errors.hpp"
#include "petune/io/problem_io.hpp"

namespace petune::cli {
namespace {

struct DesignArgs {
  ProblemArgs problem;
  std::string spec;
  std::string out;
  bool json = false;
};

int RunDesign(const DesignArgs& args) {
  const Problem problem = LoadProblem(args.problem);
  const design::DesignOptions options = args.spec.empty()
                                            ? design::DesignOptions{}
                                            : design::ParseDesignSpec(io::ReadJsonFile(args.spec));
  design::DesignSummary s = design::DesignFromTheory(problem, options);
  const nlohmann::json designed = io::ProblemToJson(s.problem);
  // A failed design is no starting point: FILE is written only on success.
  if (!args.out.empty() && s.success) {
    WriteTextFile(args.out, designed.dump(2) + "\n");
  }
  // What the design does to communication and convergence: one simulation of
  // the start (when the file gives its gains) and one of the result.
  design::SimulateStartAndDesign(problem, &s);
  if (args.json) {
    std::cout << design::DesignToJson(s).dump(2) << "\n";
  } else if (s.success) {
    std::cout << s.BriefReport() << "\n";
    std::printf("decay rate >= %g 1/s, periods at %g of their bounds: T = %.5g s\n",
                options.decay_rate, options.period_fraction, s.problem.design.T);
    for (std::size_t i = 0; i < s.Ts_max.size(); ++i) {
      // Without starting gains (left out of the file) there is no starting
      // bound: said in words ("Ts_max - ->" before, issue 27 item 6).
      if (i < s.Ts_max_start.size())
        std::printf("  follower %zu: Ts_max %.5g -> %.5g s, Ts = %.5g s\n", i + 1,
                    s.Ts_max_start[i], s.Ts_max[i], s.problem.design.followers[i].Ts);
      else
        std::printf("  follower %zu: Ts_max %.5g s (no starting gains to compare), Ts = %.5g s\n",
                    i + 1, s.Ts_max[i], s.problem.design.followers[i].Ts);
    }
    std::cout << "start: " << s.start_run.Describe() << ";  designed: " << s.run.Describe() << "\n";
    for (const std::string& w : s.run.warnings)
      std::cerr << "petune: warning: designed design: " << Printable(w) << "\n";
    if (!args.out.empty()) std::cout << "wrote " << Printable(args.out) << "\n";
  }
  if (!s.success) {
    std::cerr << "petune: design failed: " << InputError::OneLine(s.reason)
              << (args.out.empty() ? "" : "; " + args.out + " not written") << "\n";
    return kExitFailed;
  }
  return kExitOk;
}

}  // namespace

void RegisterDesignCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<DesignArgs>();
  CLI::App* cmd =
      app.add_subcommand("design",
                         "Certified design from the theory alone (Ipopt): largest guaranteed "
                         "inter-event times at a required decay rate");
  AddProblemArgs(cmd, &args->problem);
  args->problem.gains_computed = true;  // the design sets every K_i and L_i
  cmd->add_option("--spec", args->spec, "Design spec (JSON, docs/tuning.md)");
  cmd->add_option("--out", args->out, "Write the designed problem file here");
  cmd->add_flag("--json", args->json, "Print the result as one JSON object");
  cmd->callback([args, exit_code] { *exit_code = RunGuarded([&] { return RunDesign(*args); }); });
}

}  // namespace petune::cli
