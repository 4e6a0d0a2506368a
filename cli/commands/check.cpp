// `petune check PROBLEM [--set NAME=VALUE]... [--json]`: the paper's
// assumptions and bounds for one design, and the verdict "certified".
//
// Exit status: 0 certified; 1 valid input but an assumption or bound fails;
// 2 bad input (RunGuarded).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common.hpp"
#include "petune/core/simulator.hpp"
#include "petune/objectives/certificate.hpp"
#include "petune/theory/theory.hpp"

namespace petune::cli {
namespace {

struct CheckArgs {
  ProblemArgs problem;
  bool json = false;
  std::string reading = "paper";
};

std::string Fmt(double x) {
  if (std::isnan(x)) return "-";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", x);
  return buffer;
}

std::string Percent(double fraction) {
  if (!std::isfinite(fraction)) return "-";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f %%", 100.0 * fraction);
  return buffer;
}

void PrintRows(std::ostream& os, const std::vector<theory::Check>& checks, bool bound) {
  int width = 5;
  for (const theory::Check& c : checks) width = std::max(width, static_cast<int>(c.label.size()));
  char line[512];
  std::snprintf(line, sizeof line, "  %-*s  %-8s  %-6s  %-12s  %s", width, "check", "follower",
                "result", "value", bound ? "limit         margin" : "limit");
  os << line << "\n";
  for (const theory::Check& c : checks) {
    const std::string who = c.follower == 0 ? "-" : std::to_string(c.follower);
    const char* result = c.passed ? "pass" : (c.required ? "FAIL" : "note");
    const std::string limit = Fmt(c.limit);
    std::snprintf(line, sizeof line, "  %-*s  %-8s  %-6s  %-12s  %-12s  %s", width, c.label.c_str(),
                  who.c_str(), result, Fmt(c.value).c_str(), limit.c_str(),
                  bound ? Percent(c.margin).c_str() : "");
    std::string text = line;
    text.erase(text.find_last_not_of(' ') + 1);
    os << text << "\n";
  }
}

void PrintReport(std::ostream& os, const std::string& file, const Problem& problem,
                 const theory::CertificationReport& r) {
  const theory::BoundsReport& b = r.bounds;
  os << "petune check " << file << "\n"
     << problem.system.N() << " followers, PETM-C " << (b.petm_c ? "on" : "off")
     << ", mu_max = " << Fmt(b.mu_max) << ", T = " << Fmt(b.T) << " s, T_max = " << Fmt(b.T_max)
     << " s\n\nAssumptions\n";
  PrintRows(os, r.assumptions.checks, false);
  os << "\nBounds\n";
  PrintRows(os, b.checks, true);
  if (!b.T_method.empty()) os << "  T_max: " << b.T_method << "\n";
  if (b.petm_c) {
    os << "\nUltimate bound (eq:phi8, " << theory::ToString(b.reading)
       << " reading; epsilon = " << Fmt(problem.theory.epsilon)
       << ", zeta1 = " << Fmt(problem.theory.zeta1) << ", zeta2 = " << Fmt(b.zeta2)
       << (problem.theory.derive_zeta2 ? " (derived)" : "")
       << ", zeta3 = " << Fmt(problem.theory.zeta3) << "): max_i phi_i8 = " << Fmt(b.phi8_max)
       << "\n";
  }
  std::vector<const theory::Check*> notes;
  for (const theory::Check& c : r.checks) {
    if (!c.required && !c.passed) notes.push_back(&c);
  }
  if (!notes.empty()) {
    os << "\nNotes\n";
    for (const theory::Check* c : notes) os << "  " << c->message << "\n";
  }
  const std::vector<theory::Check> failures = r.Failures();
  // The theory's verdict is the paper's; the simulator's step is numerics,
  // but a design `simulate` will report diverged must not pass unwarned
  // (issue 27, item 4).
  if (const std::string step = StepSizeWarning(problem); !step.empty())
    os << "\nNumerics\n  warning: " << step
       << "; `petune simulate` would diverge numerically at this step\n";
  // Designs the verdict allows that behave badly (issue 27, item 4).
  if (!r.warnings.empty()) {
    os << "\nWarnings\n";
    for (const std::string& w : r.warnings) os << "  warning: " << w << "\n";
  }
  if (r.certified) {
    os << "\nVerdict: certified\n";
  } else {
    os << "\nVerdict: NOT certified (" << failures.size() << " failed check"
       << (failures.size() == 1 ? "" : "s") << ")\n";
    for (const theory::Check& c : failures) os << "  " << c.message << "\n";
  }
}

// The --phi-reading values, from the theory's list.
std::vector<std::string> PhiReadingNames() {
  std::vector<std::string> names;
  for (const theory::PhiReading r : theory::kPhiReadings) names.emplace_back(theory::ToString(r));
  return names;
}

}  // namespace

void RegisterCheckCommand(CLI::App& app, int* exit_code) {
  CLI::App* command = app.add_subcommand(
      "check",
      "Check the paper's assumptions and bounds (T_max, Ts_max, phi_8) for a design; exit 0 "
      "when certified, 1 when not, 2 on bad input");
  auto args = std::make_shared<CheckArgs>();
  AddProblemArgs(command, &args->problem);
  command->add_flag("--json", args->json, "Print the report as one JSON object on stdout");
  command
      ->add_option("--phi-reading", args->reading,
                   "How eq:phi1..eq:phi8 are read: paper (reproduces the paper's 0.43, default), "
                   "printed (as typeset), derived (see docs/theory.md)")
      ->check(CLI::IsMember(PhiReadingNames()));
  command->callback([args, exit_code] {
    *exit_code = RunGuarded([&args] {
      const Problem problem = LoadProblem(args->problem);
      const theory::CertificationReport report =
          theory::Certify(problem, objectives::ParsePhiReading(args->reading, "--phi-reading"));
      if (args->json) {
        std::cout << objectives::CertificateToJson(problem, report, args->problem.file).dump(2)
                  << "\n";
      } else {
        PrintReport(std::cout, args->problem.file, problem, report);
      }
      return report.certified ? kExitOk : kExitFailed;
    });
  });
}

}  // namespace petune::cli
