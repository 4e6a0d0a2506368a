// The installed package through its public API: the paper's example
// simulated (173 messages, the counts of the README), certified, and tuned
// for 50 evaluations from the installed examples/paper/tune.json. Exits 1
// with a message on the first check that fails.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/theory/theory.hpp"
#include "petune/tuning/spec.hpp"
#include "petune/tuning/tuner.hpp"

namespace {

int failures = 0;

void Expect(bool ok, const std::string& what) {
  std::printf("%s %s\n", ok ? "ok  " : "FAIL", what.c_str());
  if (!ok) ++failures;
}

}  // namespace

int main() {
  using petune::Channel;
  const std::string examples = PETUNE_EXAMPLES_DIR;

  // The paper's example, built in and from the installed problem file.
  const petune::Problem paper = petune::PaperExampleProblem();
  const petune::SimulationResult r = petune::Simulate(paper);
  Expect(r.messages == 173, "paper example: 173 messages (got " + std::to_string(r.messages) + ")");
  Expect(r.channel(Channel::kA).counts == std::vector<int>{17, 23, 23, 43},
         "PETM-A broadcasts 17 23 23 43");
  Expect(r.channel(Channel::kB).counts == std::vector<int>{27, 26, 19, 21},
         "PETM-B triggers 27 26 19 21");
  Expect(std::abs(r.convergence_time - 4.582) < 5e-4, "convergence time 4.582 s");
  const petune::Problem file = petune::io::LoadProblemFile(examples + "/paper/problem.json");
  Expect(petune::Simulate(file).messages == 173, "examples/paper/problem.json: 173 messages");

  // The theory: certified, T_max = 0.0535 s (eq:10-1), max φ_i8 = 0.4307.
  const petune::theory::CertificationReport c = petune::theory::Certify(paper);
  Expect(c.certified, "certified: " + c.BriefReport());
  Expect(std::abs(c.bounds.T_max - 0.0535) < 5e-4, "T_max = 0.0535 s");

  // 50 evaluations of docs/tuning.md's tuning spec (NLopt Subplex).
  const petune::tuning::TuningSpec spec = petune::tuning::ParseTuningSpec(
      petune::io::ReadJsonFile(examples + "/paper/tune.json"), paper);
  petune::tuning::TuneOptions options;
  options.threads = 1;
  options.budget = 50;
  int progress_calls = 0;
  options.on_progress = [&](const petune::tuning::Progress&) { ++progress_calls; };
  const petune::tuning::TuneSummary s = petune::tuning::Tune(paper, spec, options);
  // The budget bounds the evaluations (NLopt may stop one short of it).
  const auto evaluations = s.optimize.evaluations;
  Expect(evaluations > 0 && evaluations <= 50,
         "at most 50 evaluations (" + std::to_string(evaluations) + ")");
  Expect(progress_calls == evaluations && s.optimize.history.size() == std::size_t(evaluations),
         "a progress call and a history record per evaluation");
  Expect(s.baseline.metrics.at("messages") == 173.0, "baseline: 173 messages");
  Expect(s.best_feasible, "best design feasible");
  const double best = s.best.metrics.at("messages");
  Expect(best <= 173.0, "best messages <= 173 (" + std::to_string(best) + ")");
  Expect(s.best.metrics.at("convergence_time") <= s.baseline.metrics.at("convergence_time") + 1e-9,
         "best converges no later than the baseline");
  // best.json reproduces the reported metrics (a problem file, re-parsed).
  const petune::Problem tuned = petune::io::ParseProblem(petune::tuning::BestProblemJson(s));
  Expect(petune::Simulate(tuned).messages == static_cast<int>(best),
         "the tuned problem file reproduces its messages");
  Expect(petune::theory::Certify(tuned).certified, "the tuned design is certified");

  std::printf("%s\n", failures == 0 ? "all checks passed" : "checks failed");
  return failures == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
