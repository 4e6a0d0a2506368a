// Starting gains from a tuning spec (tune and pareto's --spec, for a problem
// file that leaves K_i or L_i out): the tuning wing's part of LoadProblem.
#include <algorithm>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "common.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/tuning/space.hpp"
#include "petune/tuning/spec.hpp"

namespace petune::cli {

namespace {

// Whether the problem file gives `gain` ("K", "L") for follower i (0-based):
// the shared value in `design`, or the follower's entry.
bool GainInFile(const nlohmann::json& document, std::size_t i, const std::string& gain) {
  const nlohmann::json* design = document.contains("design") ? &document["design"] : nullptr;
  if (design == nullptr || !design->is_object()) return false;
  if (design->contains(gain)) return true;
  if (!design->contains("followers")) return false;
  const nlohmann::json& f = (*design)["followers"];
  if (f.is_object()) return f.contains(gain);
  return f.is_array() && i < f.size() && f[i].is_object() && f[i].contains(gain);
}

// Whether a free parameter of the spec sets `gain` for follower i (1-based).
bool SpecFrees(const tuning::TuningSpec& spec, int who, const std::string& gain) {
  for (const tuning::FreeParameter& p : spec.parameters)
    if (tuning::DesignQuantity(p) == gain &&
        (p.followers.empty() ||
         std::find(p.followers.begin(), p.followers.end(), who) != p.followers.end()))
      return true;
  return false;
}

}  // namespace

Problem WithSpecStartingGains(Problem problem, const std::string& spec_file,
                              const nlohmann::json& document) {
  const tuning::TuningSpec spec = tuning::ParseTuningSpec(io::ReadJsonFile(spec_file), problem);
  // One start for every follower the file leaves a gain out for (issue 27,
  // item 6): a follower of the paper's plant got the paper's gain from the
  // parser and started there silently while the others started mid-box.
  const std::vector<io::MissingGain> missing = io::MissingGains(problem);
  for (const bool observer : {false, true}) {
    const std::string gain = observer ? "L" : "K";
    if (std::none_of(missing.begin(), missing.end(),
                     [&](const io::MissingGain& g) { return g.observer == observer; }))
      continue;
    for (std::size_t i = 0; i < problem.design.followers.size(); ++i) {
      FollowerDesign& fd = problem.design.followers[i];
      Eigen::MatrixXd& value = observer ? fd.L : fd.K;
      if (value.size() > 0 && !GainInFile(document, i, gain) &&
          SpecFrees(spec, static_cast<int>(i) + 1, gain))
        value.resize(0, 0);  // missing: started from the spec below, with a note
    }
  }
  std::vector<std::string> notes;
  problem = tuning::WithStartingGains(std::move(problem), spec.parameters, &notes);
  for (const std::string& note : notes) std::cerr << "petune: note: " << note << "\n";
  return problem;
}

}  // namespace petune::cli
