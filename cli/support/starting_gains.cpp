// Starting gains from a tuning spec (tune and pareto's --spec, for a problem
// file that leaves K_i or L_i out): the tuning wing's part of LoadProblem.
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "common.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/tuning/space.hpp"
#include "petune/tuning/spec.hpp"

namespace petune::cli {

Problem WithSpecStartingGains(Problem problem, const std::string& spec_file) {
  const tuning::TuningSpec spec = tuning::ParseTuningSpec(io::ReadJsonFile(spec_file), problem);
  std::vector<std::string> notes;
  problem = tuning::WithStartingGains(std::move(problem), spec.parameters, &notes);
  for (const std::string& note : notes) std::cerr << "petune: note: " << note << "\n";
  return problem;
}

}  // namespace petune::cli
