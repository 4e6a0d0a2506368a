// petune simulate PROBLEM [--set NAME=VALUE]... [--tol X] [--json] [--out DIR]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "common.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/simulator.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/io/result_files.hpp"
#include "petune/theory/theory.hpp"

namespace petune::cli {

namespace {

struct SimulateArgs {
  ProblemArgs problem;
  double tol = -1.0;  // < 0: the problem's simulation.convergence_tol
  bool json = false;
  std::string out_dir;
};

std::string Seconds(double t) {
  if (!std::isfinite(t)) return "-";
  std::ostringstream os;
  os << std::setprecision(4) << t << " s";
  return os.str();
}

void PrintCountsRow(std::ostream& os, const std::string& label, const std::vector<int>& counts,
                    bool enabled) {
  os << std::left << std::setw(18) << label << std::right;
  int total = 0;
  for (int c : counts) {
    if (enabled) {
      os << std::setw(7) << c;
    } else {
      os << std::setw(7) << "-";
    }
    total += c;
  }
  if (enabled) {
    os << std::setw(9) << total << "\n";
  } else {
    os << std::setw(9) << "off"
       << "\n";
  }
}

// Beyond this many followers a column per follower no longer fits a
// terminal: the rows give the spread over the followers instead (the JSON
// and --out keep every count).
constexpr int kMaxFollowerColumns = 12;

void PrintSpreadRow(std::ostream& os, const std::string& label, const std::vector<int>& counts,
                    bool enabled) {
  os << std::left << std::setw(18) << label << std::right;
  if (!enabled || counts.empty()) {
    os << std::setw(7) << "-" << std::setw(7) << "-" << std::setw(7) << "-" << std::setw(12) << "-"
       << std::setw(9) << "off\n";
    return;
  }
  std::vector<int> sorted = counts;
  std::sort(sorted.begin(), sorted.end());
  const auto busiest = std::max_element(counts.begin(), counts.end());
  int total = 0;
  for (int c : counts) total += c;
  os << std::setw(7) << sorted.front() << std::setw(7) << sorted[sorted.size() / 2] << std::setw(7)
     << *busiest << std::setw(12) << ("#" + std::to_string(busiest - counts.begin() + 1))
     << std::setw(9) << total << "\n";
}

void PrintSummary(std::ostream& os, const Problem& p, const SimulationResult& r) {
  const int N = p.system.N();
  const char* rule = p.simulation.trigger_rule == TriggerRule::kOr ? "or" : "and";
  os << "petune simulate: " << N << " followers, nv = " << p.system.nv() << ", horizon "
     << p.simulation.horizon << " s, T = " << p.design.T << " s, PETM-C "
     << (p.design.petm_c ? "on" : "off") << ", PETM-A rule \"" << rule << "\"\n";
  os << "status: " << SimulationStatusName(r.status);
  if (!r.message.empty()) os << " (" << r.message << ")";
  os << "\n\n";
  os << std::left << std::setw(18) << "triggers (t > 0)" << std::right;
  const bool per_follower = N <= kMaxFollowerColumns;
  if (per_follower) {
    for (int i = 1; i <= N; ++i) os << std::setw(7) << ("#" + std::to_string(i));
  } else {
    os << std::setw(7) << "min" << std::setw(7) << "median" << std::setw(7) << "max"
       << std::setw(12) << "busiest";
  }
  os << std::setw(9) << "total"
     << "\n";
  for (const ChannelInfo& info : Channels())
    (per_follower ? PrintCountsRow : PrintSpreadRow)(
        os, std::string(info.row_label), r.channel(info.channel).counts, info.active(p.design));
  const int a_messages =
      r.messages - r.channel(Channel::kB).total() - r.channel(Channel::kC).total();
  os << "\nmessages          " << r.messages << "  (PETM-A " << a_messages
     << " = broadcasts x receivers, PETM-B " << r.channel(Channel::kB).total() << ", PETM-C "
     << r.channel(Channel::kC).total() << ")\n";
  int lost_a = 0, lost_b = 0, lost_c = 0;
  for (int k : r.channel(Channel::kA).lost) lost_a += k;
  for (int k : r.channel(Channel::kB).lost) lost_b += k;
  for (int k : r.channel(Channel::kC).lost) lost_c += k;
  const SimulationOptions& so = p.simulation;
  if (so.loss_a > 0 || so.loss_b > 0 || so.loss_c > 0)
    os << "lost              " << lost_a + lost_b + lost_c << "  (PETM-A " << lost_a << ", PETM-B "
       << lost_b << ", PETM-C " << lost_c << "; delivered " << r.messages - lost_a - lost_b - lost_c
       << ")\n";
  if (so.delay_a > 0 || so.delay_b > 0 || so.delay_c > 0) {
    os << "delays            PETM-A " << Seconds(so.delay_a) << ", PETM-B " << Seconds(so.delay_b)
       << ", PETM-C " << Seconds(so.delay_c);
    if (so.delay_distribution == DelayDistribution::kUniform) {
      os << " (bounds: uniform in [0, bound], seed " << static_cast<long long>(so.delay_seed)
         << ")";
    } else {
      os << " (constant)";
    }
    os << "; a message takes effect at the receiver's first instant >= its arrival\n";
  }
  if (p.simulation.measurement_noise > 0)
    os << "measurement noise " << p.simulation.measurement_noise << " ("
       << (p.simulation.noise_distribution == NoiseDistribution::kUniform ? "uniform half-width"
                                                                          : "gaussian std. dev.")
       << ", seed " << static_cast<long long>(p.simulation.noise_seed) << ")\n";
  os << "convergence time  ";
  if (r.converged()) {
    os << Seconds(r.convergence_time);
  } else {
    os << "not converged";
  }
  os << "  (max_i |e_i| < " << p.simulation.convergence_tol << " until the horizon)\n";
  os << "final error       " << r.final_error << "  (max_i |e_i| over the last "
     << p.simulation.final_window << " s)\n";
  os << "IAE / ISE         " << r.iae << " / " << r.ise << "\n";
  os << "control effort    " << r.control_effort << "  (sum_i integral |u_i|^2 dt)\n";
  os << "min inter-event   A " << Seconds(r.channel(Channel::kA).min_inter_event) << ", B "
     << Seconds(r.channel(Channel::kB).min_inter_event);
  if (p.design.petm_c) os << ", C " << Seconds(r.channel(Channel::kC).min_inter_event);
  os << "\n";
}

int RunSimulate(const SimulateArgs& args) {
  Problem problem = LoadProblem(args.problem);
  if (args.tol >= 0.0) {
    if (!(args.tol > 0.0)) throw InputError("--tol", "must be > 0");
    problem.simulation.convergence_tol = args.tol;
  }
  // First: it refuses a run over the work limit (WorkLimitError, exit 2).
  const Simulator simulator(problem);
  // The paper's guarantees are a warning here, not a failure (`check` fails).
  const theory::CertificationReport certificate = theory::Certify(problem);
  if (!certificate.certified) {
    std::cerr << "petune: warning: design is not certified: " << certificate.BriefReport() << "\n";
  }
  RunOptions options;
  options.record_trajectories = !args.out_dir.empty();
  options.record_event_times = !args.out_dir.empty();
  options.cancel = SigintScope::Flag();
  SimulationResult result;
  {
    const SigintScope interrupt;  // Ctrl-C, SIGTERM, SIGHUP end the run, not the process
    result = simulator.Simulate(options);
  }
  if (result.status == SimulationStatus::kCancelled) {
    std::cerr << "petune: interrupted at t = " << result.end_time << " s of the "
              << problem.simulation.horizon << " s horizon; nothing written\n";
    return kExitFailed;
  }
  for (const RoundOffWarning& w : result.warnings) {
    std::cerr << "petune: warning: " << w.Message() << "\n";
  }
  if (!args.out_dir.empty()) {
    io::WriteSimulationDirectory(args.out_dir, problem, result);
    WriteUnitsFile(args.out_dir);
  }
  if (args.json) {
    nlohmann::json out = io::ResultToJson(problem, result);
    out["certified"] = certificate.certified;
    std::cout << out.dump(2) << "\n";
  } else {
    PrintSummary(std::cout, problem, result);
    if (!args.out_dir.empty()) {
      std::cout << "\nwrote " << args.out_dir
                << "/{trajectories.csv, events.csv, summary.json, problem.json}\n";
    }
  }
  return kExitOk;
}

}  // namespace

void RegisterSimulateCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Simulate a design: trigger counts per channel and follower, messages, convergence "
      "time, errors. Warns (does not fail) when the design is not certified.");
  AddProblemArgs(cmd, &args->problem);
  cmd->add_option("--tol", args->tol,
                  "Convergence tolerance on max_i |e_i| (default: simulation.convergence_tol, "
                  "0.02)");
  cmd->add_flag("--json", args->json, "Print one JSON object on stdout instead of the table");
  cmd->add_option("--out", args->out_dir,
                  "Write trajectories.csv, events.csv, summary.json, problem.json to this "
                  "directory (created if needed)");
  cmd->callback([args, exit_code] { *exit_code = RunGuarded([&] { return RunSimulate(*args); }); });
}

}  // namespace petune::cli
