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
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/tuning/pareto.hpp"
#include "petune/tuning/space.hpp"
#include "petune/tuning/spec.hpp"

namespace {

std::string g_file;  // ReadJsonFile reads from a file: one per fuzzing process
bool g_verbose = false;

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "petune_fuzz_spec: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

// Runs `action`; true when it completed, false on petune::Error, aborts on
// anything else.
template <typename Action>
bool OnlyPetuneErrors(const char* stage, Action&& action) {
  try {
    action();
    return true;
  } catch (const petune::Error& error) {
    const std::string_view what = error.what();
    if (dynamic_cast<const petune::InputError*>(&error) != nullptr &&
        what.find_first_of("\n\r") != std::string_view::npos) {
      Fail(std::string(stage) + ": InputError message is not one line: " + error.what());
    }
    if (g_verbose) std::fprintf(stderr, "%s: %s\n", stage, error.what());
    return false;
  } catch (const std::exception& error) {
    Fail(std::string(stage) + ": exception other than petune::Error: " + error.what());
  } catch (...) {
    Fail(std::string(stage) + ": exception of unknown type");
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  const char* dir = std::getenv("PETUNE_FUZZ_TMPDIR");
  if (dir == nullptr || *dir == '\0') dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  std::string pattern = std::string(dir) + "/petune_fuzz_spec.XXXXXX";
  const int fd = mkstemp(pattern.data());
  if (fd < 0) Fail("cannot create a temporary file from " + pattern);
  close(fd);
  g_file = pattern;
  const char* verbose = std::getenv("PETUNE_FUZZ_VERBOSE");
  g_verbose = verbose != nullptr && *verbose != '\0' && *verbose != '0';
  std::atexit([] { std::remove(g_file.c_str()); });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  {
    std::ofstream out(g_file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out) Fail("cannot write " + g_file);
  }
  static const petune::Problem problem = petune::PaperExampleProblem();
  nlohmann::json document;
  if (!OnlyPetuneErrors("ReadJsonFile", [&] { document = petune::io::ReadJsonFile(g_file); })) {
    return 0;
  }
  petune::tuning::TuningSpec spec;
  if (!OnlyPetuneErrors("ParseTuningSpec",
                        [&] { spec = petune::tuning::ParseTuningSpec(document, problem); })) {
    return 0;
  }
  OnlyPetuneErrors("ParameterSpace", [&] {
    const petune::tuning::ParameterSpace space(problem, spec.parameters);
    (void)space.Decode(space.Initial());
  });
  if (!spec.pareto.is_null()) {
    OnlyPetuneErrors("ParseParetoSettings", [&] {
      (void)petune::tuning::ParseParetoSettings(spec.pareto, spec.objective.ObjectiveCount());
    });
  }
  return 0;
}
