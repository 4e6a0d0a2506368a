// petune simulate PROBLEM [--set NAME=VALUE]... [--tol X] [--json] [--out DIR]
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "common.hpp"
#include "petune/core/channels.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/simulator.hpp"
#include "petune/io/choices.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/io/result_files.hpp"
#include "petune/theory/theory.hpp"
#include "run_report.hpp"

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

// The widths of the per-follower columns and of the total: at least 7 and
// 9, wider when a count needs it (a long horizon: 823093 broadcasts ran
// into the next column, issue 27 item 6), the same for every row.
struct CountWidths {
  int column = 7;
  int total = 9;
};
CountWidths WidthsFor(const SimulationResult& r) {
  CountWidths w;
  const auto digits = [](long long x) { return static_cast<int>(std::to_string(x).size()); };
  for (const ChannelInfo& info : Channels()) {
    long long total = 0;
    for (int c : r.channel(info.channel).counts) {
      w.column = std::max(w.column, digits(c) + 1);
      total += c;
    }
    w.total = std::max(w.total, digits(total) + 2);
  }
  return w;
}

void PrintCountsRow(std::ostream& os, const std::string& label, const std::vector<int>& counts,
                    bool enabled, const CountWidths& w) {
  os << std::left << std::setw(18) << label << std::right;
  long long total = 0;
  for (int c : counts) {
    if (enabled) {
      os << std::setw(w.column) << c;
    } else {
      os << std::setw(w.column) << "-";
    }
    total += c;
  }
  if (enabled) {
    os << std::setw(w.total) << total << "\n";
  } else {
    os << std::setw(w.total) << "off"
       << "\n";
  }
}

// Beyond this many followers a column per follower no longer fits a
// terminal: the rows give the spread over the followers instead (the JSON
// and --out keep every count).
constexpr int kMaxFollowerColumns = 12;

void PrintSpreadRow(std::ostream& os, const std::string& label, const std::vector<int>& counts,
                    bool enabled, const CountWidths& w) {
  os << std::left << std::setw(18) << label << std::right;
  if (!enabled || counts.empty()) {
    os << std::setw(w.column) << "-" << std::setw(w.column) << "-" << std::setw(w.column) << "-"
       << std::setw(12) << "-" << std::setw(w.total) << "off\n";
    return;
  }
  std::vector<int> sorted = counts;
  std::sort(sorted.begin(), sorted.end());
  const auto busiest = std::max_element(counts.begin(), counts.end());
  long long total = 0;
  for (int c : counts) total += c;
  os << std::setw(w.column) << sorted.front() << std::setw(w.column) << sorted[sorted.size() / 2]
     << std::setw(w.column) << *busiest << std::setw(12)
     << ("#" + std::to_string(busiest - counts.begin() + 1)) << std::setw(w.total) << total << "\n";
}

void PrintSummary(std::ostream& os, const Problem& p, const SimulationResult& r) {
  const int N = p.system.N();
  os << "petune simulate: " << N << " followers, nv = " << p.system.nv() << ", horizon "
     << p.simulation.horizon << " s, T = " << p.design.T << " s, " << ChannelName(Channel::kC)
     << " " << (Info(Channel::kC).active(p.design) ? "on" : "off") << ", "
     << ChannelName(Channel::kA) << " rule \"" << io::ToString(p.simulation.trigger_rule) << "\"\n";
  os << "status: " << SimulationStatusName(r.status);
  if (!r.message.empty()) os << " (" << r.message << ")";
  os << "\n\n";
  os << std::left << std::setw(18) << "triggers (t > 0)" << std::right;
  const bool per_follower = N <= kMaxFollowerColumns;
  const CountWidths w = WidthsFor(r);
  if (per_follower) {
    for (int i = 1; i <= N; ++i) os << std::setw(w.column) << ("#" + std::to_string(i));
  } else {
    os << std::setw(w.column) << "min" << std::setw(w.column) << "median" << std::setw(w.column)
       << "max" << std::setw(12) << "busiest";
  }
  os << std::setw(w.total) << "total"
     << "\n";
  for (const ChannelInfo& info : Channels())
    (per_follower ? PrintCountsRow : PrintSpreadRow)(
        os, std::string(info.row_label), r.channel(info.channel).counts, info.active(p.design), w);
  const int a_messages =
      r.messages - r.channel(Channel::kB).total() - r.channel(Channel::kC).total();
  os << "\nmessages          " << r.messages << "  (" << ChannelName(Channel::kA) << " "
     << a_messages << " = broadcasts x receivers, " << ChannelName(Channel::kB) << " "
     << r.channel(Channel::kB).total() << ", " << ChannelName(Channel::kC) << " "
     << r.channel(Channel::kC).total() << ")\n";
  const SimulationOptions& so = p.simulation;
  std::array<int, kChannelCount> lost{};
  int lost_total = 0;
  bool lossy = false, delayed = false;
  for (const ChannelInfo& info : Channels()) {
    for (int k : r.channel(info.channel).lost) lost[static_cast<int>(info.channel)] += k;
    lost_total += lost[static_cast<int>(info.channel)];
    lossy = lossy || LossProbability(info.channel, so) > 0;
    delayed = delayed || DelayBound(info.channel, so) > 0;
  }
  if (lossy) {
    os << "lost              " << lost_total << "  (";
    for (const ChannelInfo& info : Channels())
      os << (info.channel == Channel::kA ? "" : ", ") << info.name << " "
         << lost[static_cast<int>(info.channel)];
    os << "; delivered " << r.messages - lost_total << ")\n";
  }
  if (delayed) {
    os << "delays            ";
    for (const ChannelInfo& info : Channels())
      os << (info.channel == Channel::kA ? "" : ", ") << info.name << " "
         << Seconds(DelayBound(info.channel, so));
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
  // Channels that are on, by their key in capitals ("A 0.005 s, B ...").
  os << "min inter-event   ";
  for (const ChannelInfo& info : Channels()) {
    if (!info.active(p.design)) continue;
    os << (info.channel == Channel::kA ? "" : ", ")
       << static_cast<char>(std::toupper(static_cast<unsigned char>(info.key[0]))) << " "
       << Seconds(r.channel(info.channel).min_inter_event);
  }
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
  // The step's warning is check's (a run that diverges says so itself).
  for (const std::string& w : certificate.warnings) std::cerr << "petune: warning: " << w << "\n";
  for (const RoundOffWarning& w : result.warnings) {
    std::cerr << "petune: warning: " << w.Message() << "\n";
  }
  std::optional<WrittenReport> page;
  if (!args.out_dir.empty()) {
    // A signal now waits for the outputs: each is written atomically, and a
    // set half old, half new would be worse than a finished one.
    const SigintScope writing;
    io::WriteSimulationDirectory(args.out_dir, problem, result);
    WriteUnitsFile(args.out_dir);
    page = TryWriteRunReport(args.out_dir, args.out_dir, report::RunKind::kSimulate);
    if (SigintScope::Interrupted()) {
      std::cerr << "petune: interrupted while the outputs were written; they were completed first ("
                << Printable(args.out_dir) << ")\n";
      return kExitFailed;
    }
  }
  if (args.json) {
    nlohmann::json out = io::ResultToJson(problem, result);
    out["certified"] = certificate.certified;
    // The design's warnings first, as on stderr.
    nlohmann::json warnings = certificate.warnings;
    for (const nlohmann::json& w : out["warnings"]) warnings.push_back(w);
    out["warnings"] = std::move(warnings);
    std::cout << out.dump(2) << "\n";
  } else {
    PrintSummary(std::cout, problem, result);
    if (!args.out_dir.empty()) {
      std::cout << "\nwrote " << Printable(args.out_dir)
                << "/{trajectories.csv, events.csv, summary.json, problem.json, units.json"
                << (page ? ", report.html" : "") << "}\n";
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
                  "Write trajectories.csv, events.csv, summary.json, problem.json, units.json "
                  "and report.html (the interactive page, docs/report.md) to this directory "
                  "(created if needed)");
  cmd->callback([args, exit_code] { *exit_code = RunGuarded([&] { return RunSimulate(*args); }); });
}

}  // namespace petune::cli
