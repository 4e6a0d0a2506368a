// libFuzzer target for the problem file (docs/design.md §5): ReadJsonFile,
// ApplyOverride (`--set NAME=VALUE`) and ParseProblem, the code every command
// runs on user input.
//
// Input: the text of a problem file, optionally followed by override
// assignments, each after a NUL byte ("...}\0sigma.3=0.5\0T=0.02").
//
// Properties (any violation aborts, and libFuzzer keeps the input):
//  * no crash, no sanitizer report, no other exception than petune::InputError
//    (problem_io.hpp: every error of the file and of --set is an InputError,
//    whose message is one line);
//  * a rejected override leaves the document as it was;
//  * a problem that parses round-trips through ProblemToJson / ParseProblem
//    identically (doubles compared by their bits), also through JSON text, and
//    ProblemToJson of the result is the same document again.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fuzz_support.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/model.hpp"
#include "petune/io/problem_io.hpp"
#include "problem_compare.hpp"

namespace {

using nlohmann::json;
using petune::Problem;
using petune::io::ParseProblem;
using petune::io::ProblemToJson;

using petune_fuzz::Fail;
using petune_fuzz::g_verbose;
std::string g_file;  // ReadJsonFile reads from a file: one per fuzzing process

template <typename Action>
bool OnlyInputError(const char* stage, Action&& action) {
  return petune_fuzz::Only<petune::InputError>(stage, std::forward<Action>(action));
}

// Aborts when the round trip changed any field (problem_compare.hpp, the
// field list the io tests use too).
void ExpectIdentical(const Problem& a, const Problem& b) {
  const std::vector<std::string> differences = petune::io::testing::Differences(a, b);
  if (!differences.empty()) Fail("round trip changed " + differences.front());
}

// A parsed problem must come back from its own export, directly and as text.
void CheckRoundTrip(const Problem& problem) {
  const json exported = ProblemToJson(problem);
  const std::string text = exported.dump(2);
  Problem again, from_text;
  if (!OnlyInputError("ParseProblem(ProblemToJson(p))", [&] { again = ParseProblem(exported); })) {
    Fail("ParseProblem rejects ProblemToJson of a parsed problem:\n" + text);
  }
  ExpectIdentical(problem, again);
  if (!OnlyInputError("ParseProblem(text of ProblemToJson(p))",
                      [&] { from_text = ParseProblem(json::parse(text)); })) {
    Fail("ParseProblem rejects the text of ProblemToJson of a parsed problem:\n" + text);
  }
  ExpectIdentical(problem, from_text);
  if (ProblemToJson(again).dump(2) != text) Fail("ProblemToJson is not a fixed point:\n" + text);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  g_file = petune_fuzz::TemporaryPath("petune_fuzz_problem", false);
  petune_fuzz::g_verbose = petune_fuzz::EnvironmentFlag("PETUNE_FUZZ_VERBOSE");
  std::atexit([] { std::remove(g_file.c_str()); });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = input.find('\0');
  const std::string_view file_text = input.substr(0, nul);
  const std::string_view overrides =
      nul == std::string_view::npos ? std::string_view() : input.substr(nul + 1);

  petune_fuzz::WriteInput(g_file, file_text);
  json document;
  if (!OnlyInputError("ReadJsonFile", [&] { document = petune::io::ReadJsonFile(g_file); })) {
    return 0;
  }

  std::size_t begin = 0;
  while (begin < overrides.size()) {
    std::size_t end = overrides.find('\0', begin);
    if (end == std::string_view::npos) end = overrides.size();
    const std::string assignment(overrides.substr(begin, end - begin));
    begin = end + 1;
    const json before = document;
    if (!OnlyInputError("ApplyOverride",
                        [&] { petune::io::ApplyOverride(document, assignment); }) &&
        document != before) {
      Fail("a rejected override changed the document: " + assignment);
    }
  }

  Problem problem;
  if (!OnlyInputError("ParseProblem", [&] { problem = ParseProblem(document); })) {
    return 0;
  }
  CheckRoundTrip(problem);
  if (g_verbose) std::fprintf(stderr, "parsed; the round trip is exact\n");
  return 0;
}
