// libFuzzer target for the tuning spec (docs/tuning.md, docs/pareto.md): the
// path of `petune tune/pareto --spec FILE` up to the run, against the
// paper's problem: ReadJsonFile, ParseTuningSpec, the parameter space (its
// starting point decoded into a problem) and the pareto section.
//
// Input: the text of a spec file.
//
// Properties (any violation aborts, and libFuzzer keeps the input): no
// crash, no sanitizer report, no exception other than petune::Error (the
// spec's errors are InputErrors; decoding a design may also fail
// numerically), and every InputError's message is one line.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "fuzz_support.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/tuning/pareto.hpp"
#include "petune/tuning/space.hpp"
#include "petune/tuning/spec.hpp"

namespace {

using petune_fuzz::Only;
std::string g_file;  // ReadJsonFile reads from a file: one per fuzzing process

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  g_file = petune_fuzz::TemporaryPath("petune_fuzz_spec", false);
  petune_fuzz::g_verbose = petune_fuzz::EnvironmentFlag("PETUNE_FUZZ_VERBOSE");
  std::atexit([] { std::remove(g_file.c_str()); });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  petune_fuzz::WriteInput(g_file, {reinterpret_cast<const char*>(data), size});
  static const petune::Problem problem = petune::PaperExampleProblem();
  nlohmann::json document;
  if (!Only<petune::Error>("ReadJsonFile", [&] { document = petune::io::ReadJsonFile(g_file); })) {
    return 0;
  }
  petune::tuning::TuningSpec spec;
  if (!Only<petune::Error>("ParseTuningSpec",
                           [&] { spec = petune::tuning::ParseTuningSpec(document, problem); })) {
    return 0;
  }
  Only<petune::Error>("ParameterSpace", [&] {
    const petune::tuning::ParameterSpace space(problem, spec.parameters);
    (void)space.Decode(space.Initial());
  });
  if (!spec.pareto.is_null()) {
    Only<petune::Error>("ParseParetoSettings", [&] {
      (void)petune::tuning::ParseParetoSettings(spec.pareto, spec.objective.ObjectiveCount());
    });
  }
  return 0;
}
