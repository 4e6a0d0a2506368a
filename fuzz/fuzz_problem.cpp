// libFuzzer target for the problem file (DESIGN.md §5): ReadJsonFile,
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
#include <unistd.h>

#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "petune/core/errors.hpp"
#include "petune/core/model.hpp"
#include "petune/io/problem_io.hpp"

namespace {

using nlohmann::json;
using petune::Problem;
using petune::io::ParseProblem;
using petune::io::ProblemToJson;

std::string g_file;      // ReadJsonFile reads from a file: one per fuzzing process
bool g_verbose = false;  // PETUNE_FUZZ_VERBOSE=1: say what became of each input

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "petune_fuzz_problem: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

// Runs `action`; true when it completed, false on InputError, aborts on
// anything else.
template <typename Action>
bool OnlyInputError(const char* stage, Action&& action) {
  try {
    action();
    return true;
  } catch (const petune::InputError& error) {
    const std::string_view what = error.what();
    if (what.find_first_of("\n\r") != std::string_view::npos) {
      Fail(std::string(stage) + ": InputError message is not one line: " + error.what());
    }
    if (g_verbose) std::fprintf(stderr, "%s: InputError: %s\n", stage, error.what());
    return false;
  } catch (const std::exception& error) {
    Fail(std::string(stage) + ": exception other than InputError: " + error.what());
  } catch (...) {
    Fail(std::string(stage) + ": exception of unknown type");
  }
}

// --- bit-for-bit comparison of two problems ------------------------------

class Compare {
 public:
  void Number(double a, double b, const std::string& what) {
    if (std::bit_cast<std::uint64_t>(a) != std::bit_cast<std::uint64_t>(b)) Differ(what);
  }
  void Flag(bool a, bool b, const std::string& what) {
    if (a != b) Differ(what);
  }
  template <typename T>
  void Equal(const T& a, const T& b, const std::string& what) {
    if (!(a == b)) Differ(what);
  }
  void Matrix(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const std::string& what) {
    if (a.rows() != b.rows() || a.cols() != b.cols()) return Differ(what + " (shape)");
    for (Eigen::Index r = 0; r < a.rows(); ++r) {
      for (Eigen::Index c = 0; c < a.cols(); ++c) Number(a(r, c), b(r, c), what);
    }
  }

 private:
  static void Differ(const std::string& what) { Fail("round trip changed " + what); }
};

void ExpectIdentical(const Problem& a, const Problem& b) {
  Compare check;
  check.Matrix(a.system.leader.S, b.system.leader.S, "S");
  check.Matrix(a.system.leader.v0, b.system.leader.v0, "v0");
  check.Equal(a.system.followers.size(), b.system.followers.size(), "N");
  for (std::size_t i = 0; i < a.system.followers.size(); ++i) {
    const petune::FollowerModel &x = a.system.followers[i], &y = b.system.followers[i];
    const std::string f = "follower " + std::to_string(i + 1) + " ";
    check.Matrix(x.A, y.A, f + "A");
    check.Matrix(x.B, y.B, f + "B");
    check.Matrix(x.C, y.C, f + "C");
    check.Matrix(x.D, y.D, f + "D");
    check.Matrix(x.E, y.E, f + "E");
    check.Matrix(x.F, y.F, f + "F");
    check.Matrix(x.Cm, y.Cm, f + "Cm");
    check.Matrix(x.Dm, y.Dm, f + "Dm");
    check.Matrix(x.Fm, y.Fm, f + "Fm");
    check.Matrix(x.x0, y.x0, f + "x0");
  }
  check.Equal(a.system.graph.leader_to, b.system.graph.leader_to, "leader_to");
  check.Equal(a.system.graph.edges, b.system.graph.edges, "edges");

  check.Number(a.design.mu1, b.design.mu1, "mu1");
  check.Number(a.design.mu2, b.design.mu2, "mu2");
  check.Number(a.design.kappa, b.design.kappa, "kappa");
  check.Number(a.design.T, b.design.T, "T");
  check.Flag(a.design.petm_c, b.design.petm_c, "petm_c");
  check.Equal(a.design.followers.size(), b.design.followers.size(), "design.followers");
  for (std::size_t i = 0; i < a.design.followers.size(); ++i) {
    const petune::FollowerDesign &x = a.design.followers[i], &y = b.design.followers[i];
    const std::string f = "design " + std::to_string(i + 1) + " ";
    check.Matrix(x.K, y.K, f + "K");
    check.Matrix(x.L, y.L, f + "L");
    check.Number(x.sigma, y.sigma, f + "sigma");
    check.Number(x.rho, y.rho, f + "rho");
    check.Number(x.Ts, y.Ts, f + "Ts");
    check.Number(x.iota_S, y.iota_S, f + "iota_S");
    check.Number(x.gamma_S, y.gamma_S, f + "gamma_S");
    check.Number(x.iota_v, y.iota_v, f + "iota_v");
    check.Number(x.gamma_v, y.gamma_v, f + "gamma_v");
    check.Number(x.iota_psi, y.iota_psi, f + "iota_psi");
    check.Number(x.gamma_psi, y.gamma_psi, f + "gamma_psi");
    check.Number(x.iota_psi_bar, y.iota_psi_bar, f + "iota_psi_bar");
    check.Number(x.iota_omega, y.iota_omega, f + "iota_omega");
    check.Number(x.gamma_omega, y.gamma_omega, f + "gamma_omega");
    check.Number(x.iota_omega_bar, y.iota_omega_bar, f + "iota_omega_bar");
  }

  const petune::SimulationOptions &s = a.simulation, &t = b.simulation;
  check.Number(s.horizon, t.horizon, "horizon");
  check.Equal(s.trigger_rule, t.trigger_rule, "trigger_rule");
  check.Equal(s.observer_input, t.observer_input, "observer_input");
  check.Equal(s.petm_b_signal, t.petm_b_signal, "petm_b_signal");
  check.Number(s.max_step, t.max_step, "max_step");
  check.Number(s.convergence_tol, t.convergence_tol, "convergence_tol");
  check.Number(s.final_window, t.final_window, "final_window");
  check.Equal(s.initial.size(), t.initial.size(), "initial_estimates");
  for (std::size_t i = 0; i < s.initial.size(); ++i) {
    const std::string f = "initial " + std::to_string(i + 1) + " ";
    check.Matrix(s.initial[i].S_hat, t.initial[i].S_hat, f + "S_hat");
    check.Matrix(s.initial[i].v_hat, t.initial[i].v_hat, f + "v_hat");
    check.Matrix(s.initial[i].X_hat, t.initial[i].X_hat, f + "X_hat");
    check.Matrix(s.initial[i].U_hat, t.initial[i].U_hat, f + "U_hat");
    check.Matrix(s.initial[i].x_hat, t.initial[i].x_hat, f + "x_hat");
  }

  check.Number(a.theory.epsilon, b.theory.epsilon, "epsilon");
  check.Number(a.theory.zeta1, b.theory.zeta1, "zeta1");
  check.Number(a.theory.zeta2, b.theory.zeta2, "zeta2");
  check.Number(a.theory.zeta3, b.theory.zeta3, "zeta3");
  check.Flag(a.theory.derive_zeta2, b.theory.derive_zeta2, "derive_zeta2");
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
  // tmpfs by default: rewriting a file on ext4 at every input waits for the
  // disk (a truncated file is flushed on close).
  const char* dir = std::getenv("PETUNE_FUZZ_TMPDIR");
  if (dir == nullptr || *dir == '\0') dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  std::string pattern = std::string(dir) + "/petune_fuzz_problem.XXXXXX";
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
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = input.find('\0');
  const std::string_view file_text = input.substr(0, nul);
  const std::string_view overrides =
      nul == std::string_view::npos ? std::string_view() : input.substr(nul + 1);

  {
    std::ofstream out(g_file, std::ios::binary | std::ios::trunc);
    out.write(file_text.data(), static_cast<std::streamsize>(file_text.size()));
    if (!out) Fail("cannot write " + g_file);
  }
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
