// The deployable C controller (`petune export --format c`, docs/deploy.md),
// verified against the simulator: the generated library and example program
// are built with `cc -std=c99 -Wall -Wextra -Werror -pedantic`, the closed
// loop is run, and every trigger instant of every channel and follower must
// equal the simulator's, and the errors e_i at every instant of the merged
// grid must agree within 1e-9. Bad input (NaN, Inf, huge values) is fed into
// the example's closed loop through hooks and must be rejected, held and
// reported (issue 31, item 6).
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <bit>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "petune/codegen/c_export.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/simulator.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/io/run_outputs.hpp"

namespace petune::codegen {
namespace {

using io::ExportSource;
using io::LoadExportSource;
using io::ReadableJson;

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kPaper = std::string(PETUNE_SOURCE_DIR) + "/examples/paper/problem.json";
const std::string kHetero = std::string(PETUNE_SOURCE_DIR) + "/examples/heterogeneous/problem.json";

struct Shell {
  int status = -1;
  std::string out;
};

Shell RunShell(const std::string& command) {
  Shell s;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return s;
  char buffer[4096];
  std::size_t got = 0;
  while ((got = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) s.out.append(buffer, got);
  const int raw = ::pclose(pipe);
  s.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return s;
}

// What the C program printed: trigger instants per channel and follower,
// and e_i per instant.
struct CRun {
  std::array<std::vector<std::vector<double>>, 3> times;
  std::map<double, std::vector<std::vector<double>>> errors;  // t -> e_i per follower
};

CRun Parse(const std::string& text, int N) {
  CRun r;
  for (auto& ch : r.times) ch.assign(static_cast<std::size_t>(N), {});
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::istringstream l(line);
    std::string tag;
    l >> tag;
    if (tag == "A" || tag == "B" || tag == "C") {
      int i = 0;
      double t = 0;
      l >> i >> t;
      r.times[static_cast<std::size_t>(tag[0] - 'A')][static_cast<std::size_t>(i - 1)].push_back(t);
    } else if (tag == "e") {
      double t = 0, x = 0;
      int i = 0;
      l >> t >> i;
      auto& row = r.errors[t];
      row.resize(static_cast<std::size_t>(N));
      while (l >> x) row[static_cast<std::size_t>(i - 1)].push_back(x);
    }
  }
  return r;
}

// Bad input (issue 31, item 6; docs/deploy.md "Bad input"). The example
// program is built with its calls of the controller's input functions
// renamed to the hooks below (-D on its compile line only), which pass them
// on, corrupted or skipped as the environment variable PETUNE_HOOK says:
// "KIND FOLLOWER T0 T1 VALUE" acts on FOLLOWER (1-based) at the instants in
// [T0, T1]. KIND: none; y (y_mi[0] := VALUE at the sensor), vbar (v_bar[0]
// at the sensor), skip_sensor (the sensor is not called: the sample never
// happened); b (the PETM-B message), skip_b (not delivered); a (v_hat[0] of
// the PETM-A messages FOLLOWER receives), a_S (S_hat[0][0]), skip_a (not
// delivered); leader (set_leader's v[0]), skip_leader (not called);
// init_leader (init's v0[0], then skip_leader in the window),
// init_fallback (init's v0 := v_hat_i(0), the documented fallback, then
// skip_leader). Each corrupted call prints "status KIND FOLLOWER T RETURN";
// at exit every follower prints "faults FOLLOWER CTRL_BITS CTRL_REJECTED
// SENSOR_BITS SENSOR_REJECTED SENSOR_IN_A_ROW" read through the API.
const char kHooks[] = R"C(#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "petune_controller.h"

static char kind[32] = "none";
static int who = 0;
static double t0 = 0.0, t1 = -1.0, bad = 0.0;
static int configured = 0;
static petune_controller_t *ctrls[PETUNE_N_FOLLOWERS];
static petune_sensor_t *sensors[PETUNE_N_FOLLOWERS];

static void report(void) {
  int i;
  for (i = 0; i < PETUNE_N_FOLLOWERS; ++i)
    printf("faults %d %u %lu %u %lu %lu\n", i + 1, petune_controller_faults(ctrls[i]),
           petune_controller_rejected(ctrls[i]), petune_sensor_faults(sensors[i]),
           petune_sensor_rejected(sensors[i]), petune_sensor_rejected_in_a_row(sensors[i]));
}

static void configure(void) {
  const char *spec = getenv("PETUNE_HOOK");
  char value[64];
  if (configured) return;
  configured = 1;
  if (spec != NULL && sscanf(spec, "%31s %d %lf %lf %63s", kind, &who, &t0, &t1, value) == 5)
    bad = strtod(value, NULL);
  atexit(report);
}

static int is(const char *k) { return strcmp(kind, k) == 0; }
static int on(int i, double t) { return i + 1 == who && t >= t0 - 1e-9 && t <= t1 + 1e-9; }

petune_status_t hook_init(petune_controller_t *c, int i, const double *v0,
                          petune_broadcast_t *msg) {
  double v[PETUNE_NV];
  petune_status_t st;
  int r;
  configure();
  ctrls[i] = c;
  for (r = 0; r < PETUNE_NV; ++r) v[r] = v0[r];
  if (i + 1 == who && is("init_fallback"))
    for (r = 0; r < PETUNE_NV; ++r) v[r] = petune_followers[i].v_hat0[r];
  if (i + 1 == who && is("init_leader")) v[0] = bad;
  st = petune_controller_init(c, i, v, msg);
  if (i + 1 == who && is("init_leader")) printf("status %s %d 0 %d\n", kind, i + 1, (int)st);
  return st;
}

petune_status_t hook_set_leader(petune_controller_t *c, const double *v) {
  double w[PETUNE_NV];
  petune_status_t st;
  int r;
  if (!on(c->index, c->t)) return petune_controller_set_leader(c, v);
  if (is("skip_leader") || is("init_leader") || is("init_fallback")) return PETUNE_OK;
  if (!is("leader")) return petune_controller_set_leader(c, v);
  for (r = 0; r < PETUNE_NV; ++r) w[r] = v[r];
  w[0] = bad;
  st = petune_controller_set_leader(c, w);
  printf("status %s %d %.17g %d\n", kind, c->index + 1, c->t, (int)st);
  return st;
}

petune_status_t hook_receive_a(petune_controller_t *c, const petune_broadcast_t *msg) {
  petune_broadcast_t m = *msg;
  petune_status_t st;
  if (!on(c->index, c->t) || !(is("a") || is("a_S") || is("skip_a")))
    return petune_controller_receive_a(c, msg);
  if (is("skip_a")) return PETUNE_OK;
  if (is("a")) m.v_hat[0] = bad;
  else m.S_hat[0][0] = bad;
  st = petune_controller_receive_a(c, &m);
  printf("status %s %d %.17g %d\n", kind, c->index + 1, c->t, (int)st);
  return st;
}

petune_status_t hook_receive_b(petune_controller_t *c, const double *msg) {
  double m[PETUNE_NY_MAX];
  petune_status_t st;
  int r;
  if (!on(c->index, c->t) || !(is("b") || is("skip_b"))) return petune_controller_receive_b(c, msg);
  if (is("skip_b")) return PETUNE_OK;
  for (r = 0; r < petune_followers[c->index].ny; ++r) m[r] = msg[r];
  m[0] = bad;
  st = petune_controller_receive_b(c, m);
  printf("status %s %d %.17g %d\n", kind, c->index + 1, c->t, (int)st);
  return st;
}

static int sensor_call(petune_sensor_t *s, int i, double t, const double *y_m, const double *v_bar,
                       double *msg, int init) {
  double y[PETUNE_NY_MAX], vb[PETUNE_NV];
  int r, st;
  if (!on(i, t) || !(is("y") || is("vbar") || is("skip_sensor")))
    return init ? petune_sensor_init(s, i, y_m, v_bar, msg)
                : petune_sensor_step(s, t, y_m, v_bar, msg);
  if (is("skip_sensor")) return 0;
  for (r = 0; r < petune_followers[i].ny; ++r) y[r] = y_m[r];
  if (v_bar != NULL)
    for (r = 0; r < PETUNE_NV; ++r) vb[r] = v_bar[r];
  if (is("y")) y[0] = bad;
  else vb[0] = bad;
  st = init ? petune_sensor_init(s, i, y, v_bar ? vb : NULL, msg)
            : petune_sensor_step(s, t, y, v_bar ? vb : NULL, msg);
  printf("status %s %d %.17g %d\n", kind, i + 1, t, st);
  return st;
}

int hook_sensor_init(petune_sensor_t *s, int i, const double *y_m, const double *v_bar,
                     double *msg) {
  sensors[i] = s;
  return sensor_call(s, i, 0.0, y_m, v_bar, msg, 1);
}

int hook_sensor_step(petune_sensor_t *s, double t, const double *y_m, const double *v_bar,
                     double *msg) {
  return sensor_call(s, s->index, t, y_m, v_bar, msg, 0);
}
)C";

// One run of the hooked example: the closed loop's lines (A|B|C triggers, e
// at every instant), the hooks' status lines, the faults read at the end.
struct HookedRun {
  int status = -1;
  std::string loop;
  std::vector<std::string> statuses;  // "KIND FOLLOWER T RETURN"
  struct Faults {
    unsigned controller = 0, sensor = 0;
    unsigned long controller_rejected = 0, sensor_rejected = 0, in_a_row = 0;
  };
  std::map<int, Faults> faults;  // by follower (1-based)
  std::string text;
};

// Whether the loop's output holds a non-finite number ("nan", "inf").
bool NonFinite(const std::string& loop) {
  return loop.find("nan") != std::string::npos || loop.find("inf") != std::string::npos;
}

// The trigger instants of follower i (1-based) on channel 'A', 'B' or 'C'.
std::vector<double> Triggers(const std::string& loop, char channel, int i) {
  std::vector<double> out;
  std::istringstream in(loop);
  for (std::string line; std::getline(in, line);) {
    std::istringstream l(line);
    std::string tag;
    int f = 0;
    double t = 0;
    if (l >> tag >> f >> t && tag.size() == 1 && tag[0] == channel && f == i) out.push_back(t);
  }
  return out;
}

// Issue 29: one agent's firmware, messages on the wire, single precision,
// warning-free builds and an emulated Cortex-M4F.

// The files of `--follower all` under d; the closed loop of the units built
// with `cc FLAGS` to d/loop.
std::string WriteUnits(const NetworkSources& n, const fs::path& d) {
  fs::create_directories(d);
  for (std::size_t k = 0; k < n.agents.size(); ++k) {
    const fs::path a = d / ("agent_" + std::to_string(k + 1));
    fs::create_directories(a);
    std::ofstream(a / "petune_controller.h") << n.agents[k].header;
    std::ofstream(a / "petune_controller.c") << n.agents[k].source;
    std::ofstream(d / ("unit_" + std::to_string(k + 1) + ".c")) << n.units[k];
  }
  std::ofstream(d / "petune_units.h") << n.units_header;
  std::ofstream(d / "petune_network.c") << n.network;
  return d.string();
}

void WriteLibrary(const ControllerSources& c, const fs::path& d) {
  fs::create_directories(d);
  std::ofstream(d / "petune_controller.h") << c.header;
  std::ofstream(d / "petune_controller.c") << c.source;
  if (!c.example.empty()) std::ofstream(d / "petune_example.c") << c.example;
}

const char kStrict[] =
    "-std=c99 -Wall -Wextra -Werror -pedantic -Wdouble-promotion -Wconversion ";

// clang as Debian's clang-14 installs it, or as `clang`; "" when neither.
std::string Clang() {
  for (const char* c : {"clang-14", "clang"})
    if (RunShell(std::string("command -v ") + c).status == 0) return c;
  return "";
}

class ExportC : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("petune_export_c_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static Problem Load(const std::string& file, const std::vector<std::string>& sets,
                      const json& initial = json()) {
    json doc = io::ReadJsonFile(file);
    for (const std::string& s : sets) io::ApplyOverride(doc, s);
    if (!initial.is_null()) doc["simulation"]["initial_estimates"] = initial;
    return io::ParseProblem(doc);
  }

  // Exports, builds with `flags`, runs; the program's output.
  std::string BuildAndRun(const Problem& problem, const std::string& name,
                          const std::string& flags) {
    const fs::path d = dir_ / name;
    fs::create_directories(d);
    const ControllerSources c = ControllerC(problem, json{{"source", "test " + name}});
    std::ofstream(d / "petune_controller.h") << c.header;
    std::ofstream(d / "petune_controller.c") << c.source;
    std::ofstream(d / "petune_example.c") << c.example;
    const std::string exe = (d / "loop").string();
    const Shell build =
        RunShell("cd " + d.string() + " && cc -std=c99 -Wall -Wextra -Werror -pedantic " + flags +
                 " petune_controller.c petune_example.c -lm -o " + exe);
    EXPECT_EQ(build.status, 0) << build.out;
    if (build.status != 0) return "";
    const Shell run = RunShell(exe);
    EXPECT_EQ(run.status, 0) << run.out.substr(0, 2000);
    return run.out;
  }

  struct Comparison {
    int channels_differing = 0;  // (channel, follower) pairs whose trigger instants differ
    std::string first_difference;
    int triggers = 0;  // trigger instants compared
    double worst = 0;  // max |e_C - e_sim| over the instants
    std::size_t matched = 0, instants = 0;
  };

  // The C program's output against the simulator on `problem`.
  // own_instants: the agent units print e_i only at their own instants, so
  // a follower without a row at an instant is not a difference.
  static Comparison Compare(const Problem& problem, const std::string& output,
                            bool own_instants = false) {
    const SimulationResult sim = Simulator(problem).Simulate();
    EXPECT_EQ(sim.status, SimulationStatus::kCompleted);
    const int N = problem.system.N();
    const CRun c = Parse(output, N);
    Comparison r;
    for (int ch = 0; ch < 3; ++ch) {
      for (int i = 0; i < N; ++i) {
        const auto& want =
            sim.events[static_cast<std::size_t>(ch)].times[static_cast<std::size_t>(i)];
        const auto& got = c.times[static_cast<std::size_t>(ch)][static_cast<std::size_t>(i)];
        r.triggers += static_cast<int>(want.size());
        if (got != want) {
          if (r.channels_differing++ == 0)
            r.first_difference = std::string(ChannelName(static_cast<Channel>(ch))) + " follower " +
                                 std::to_string(i + 1) + ": " + std::to_string(got.size()) +
                                 " triggers in C, " + std::to_string(want.size()) + " simulated";
        }
      }
    }
    // e_i at every instant of the merged grid (the simulator's samples at
    // those instants are taken after the instant's events, as the C's).
    const Trajectories& tr = sim.trajectories;
    r.instants = c.errors.size();
    for (std::size_t k = 0; k < tr.t.size(); ++k) {
      const auto it = c.errors.find(tr.t[k]);
      if (it == c.errors.end()) continue;
      ++r.matched;
      for (int i = 0; i < N; ++i) {
        const auto& e = it->second[static_cast<std::size_t>(i)];
        const Eigen::MatrixXd& want = tr.e[static_cast<std::size_t>(i)];
        if (own_instants && e.empty()) continue;
        if (static_cast<Eigen::Index>(e.size()) != want.rows()) {
          r.worst = std::numeric_limits<double>::infinity();
          continue;
        }
        for (std::size_t q = 0; q < e.size(); ++q)
          r.worst = std::max(r.worst, std::abs(e[q] - want(static_cast<Eigen::Index>(q),
                                                           static_cast<Eigen::Index>(k))));
      }
    }
    return r;
  }

  // Exports `problem`, runs it in C and checks it against the simulator.
  void Check(const std::string& name, const Problem& problem, const std::string& flags = "-O2") {
    const std::string out = BuildAndRun(problem, name, flags);
    if (out.empty()) return;
    const Comparison r = Compare(problem, out);
    EXPECT_EQ(r.channels_differing, 0) << r.first_difference;
    EXPECT_GT(r.triggers, 0);
    EXPECT_EQ(r.matched, r.instants) << "C instants the simulator does not have";
    // Every instant of the merged grid, and t = 0.
    EXPECT_GE(
        r.instants,
        static_cast<std::size_t>(std::floor(problem.simulation.horizon / problem.design.T)) + 1);
    EXPECT_LT(r.worst, 1e-9);
    std::printf(
        "[ %s ] %d trigger instants identical: %s; max |e_C - e_simulator| = %.3g over %zu "
        "instants\n",
        name.c_str(), r.triggers, r.channels_differing == 0 ? "yes" : "NO", r.worst, r.matched);
  }

  // Exports `problem` and builds the example with the bad-input hooks
  // (kHooks); the executable.
  std::string BuildHooked(const Problem& problem, const std::string& name) {
    const fs::path d = dir_ / name;
    fs::create_directories(d);
    const ControllerSources c = ControllerC(problem, json{{"source", "test " + name}});
    std::ofstream(d / "petune_controller.h") << c.header;
    std::ofstream(d / "petune_controller.c") << c.source;
    std::ofstream(d / "petune_example.c") << c.example;
    std::ofstream(d / "hooks.c") << kHooks;
    const std::string cc = "cc -std=c99 -Wall -Wextra -Werror -pedantic -O2 -c ";
    std::string rename;
    for (const char* f : {"init", "set_leader", "receive_a", "receive_b"})
      rename += std::string(" -Dpetune_controller_") + f + "=hook_" + f;
    for (const char* f : {"init", "step"})
      rename += std::string(" -Dpetune_sensor_") + f + "=hook_sensor_" + f;
    const Shell build = RunShell("cd " + d.string() + " && " + cc + "petune_controller.c && " + cc +
                                 "hooks.c && " + cc + rename + " petune_example.c && cc " +
                                 "petune_controller.o hooks.o petune_example.o -lm -o loop");
    EXPECT_EQ(build.status, 0) << build.out;
    return build.status == 0 ? (d / "loop").string() : "";
  }

  static HookedRun RunHooked(const std::string& exe, const std::string& spec, int N = 4) {
    HookedRun r;
    if (exe.empty()) return r;
    const Shell run = RunShell("PETUNE_HOOK='" + spec + "' " + exe);
    r.status = run.status;
    r.text = run.out;
    std::istringstream in(run.out);
    for (std::string line; std::getline(in, line);) {
      std::istringstream l(line);
      std::string tag;
      l >> tag;
      if (tag == "A" || tag == "B" || tag == "C" || tag == "e") {
        r.loop += line + "\n";
      } else if (tag == "status") {
        r.statuses.push_back(line.substr(7));
      } else if (tag == "faults") {
        int i = 0;
        HookedRun::Faults f;
        l >> i >> f.controller >> f.controller_rejected >> f.sensor >> f.sensor_rejected >>
            f.in_a_row;
        r.faults[i] = f;
      }
    }
    EXPECT_FALSE(r.loop.empty()) << spec << ":\n" << run.out.substr(0, 2000);
    EXPECT_EQ(r.faults.size(), static_cast<std::size_t>(N))
        << spec << ":\n"
        << run.out.substr(run.out.size() > 2000 ? run.out.size() - 2000 : 0);
    return r;
  }

  fs::path dir_;
};

TEST_F(ExportC, PaperExampleMatchesSimulator) { Check("paper", Load(kPaper, {})); }

TEST_F(ExportC, PaperExamplePetmCMatchesSimulator) {
  Check("paper_petm_c", Load(kPaper, {"petm_c=true"}));
}

TEST_F(ExportC, HeterogeneousExampleMatchesSimulator) { Check("heterogeneous", Load(kHetero, {})); }

TEST_F(ExportC, OutputBasedPetmBMatchesSimulator) {
  Check("petm_b_output", Load(kPaper, {"petm_b_signal=output"}));
}

// The other options that change the controller: the "and" rule, x̂ driven by
// ω with PETM-C, the floors ῑ_ψ, ῑ_ω, initial estimates, and sensor periods
// that differ from T and from each other (a merged grid of non-commensurate
// instants).
TEST_F(ExportC, OptionsMatchSimulator) {
  const json initial = {{"v_hat", {0.3, -0.2}},
                        {"x_hat", {0.05, -0.1}},
                        {"S_hat", {{0.0, 0.5}, {-0.5, 0.0}}},
                        {"X_hat", {{0.1, 0.0}, {0.0, 0.1}}},
                        {"U_hat", {{0.2, -0.1}}}};
  Check("options_c",
        Load(kPaper,
             {"petm_c=true", "trigger_rule=and", "observer_input=omega", "iota_psi_bar=0.001",
              "iota_omega_bar=0.001", "Ts.2=0.013", "Ts.3=0.007", "sigma.4=0.5"},
             initial));
  Check("options_b",
        Load(kHetero, {"petm_b_signal=output", "trigger_rule=and", "Ts.2=0.011", "horizon=8"}));
}

// The model terms the examples leave at zero: E_i v (eq:2-1), the
// feedthroughs D_i u, Dm_i u and Fm_i v (eq:2, eq:2-2), σ ≠ 1 (eq:11, eq:12).
TEST_F(ExportC, FeedthroughAndLeaderTermsMatchSimulator) {
  json doc = io::ReadJsonFile(kPaper);
  for (json& f : doc["system"]["followers"]) {
    f["E"] = {{0.0, 0.0}, {0.2, -0.1}};
    f["D"] = {{0.1}};
    f["Dm"] = {{0.05}};
    f["Fm"] = {{0.1, 0.05}};
  }
  doc["design"]["sigma"] = 0.8;
  doc["design"]["rho"] = 0.9;
  const Problem plain = io::ParseProblem(doc);
  Check("feedthrough", plain);
  io::ApplyOverride(doc, "petm_c=true");
  io::ApplyOverride(doc, "iota_omega_bar=0.001");
  Check("feedthrough_petm_c", io::ParseProblem(doc));
}

// Bad input (issue 31, item 6). A measurement that is NaN, +-Inf, 1e308 or
// beyond PETUNE_INPUT_LIMIT is rejected: the run is, bit for bit, the run in
// which that sample was never taken (the hooks skip the sensor call), on
// PETM-B on psi_i and on y_mi (with PETM-C); the outputs stay finite, the
// sensor's fault bit and count read set, the next good samples go on (the
// reference has PETM-B events after the bad instant), and nothing else is
// flagged. The same for a bad v_bar given to the sensor and for a bad PETM-B
// message at the controller (the reference: not delivered).
TEST_F(ExportC, NonFiniteMeasurementIsRejectedAndHeld) {
  for (const std::string& variant : {std::string("psi"), std::string("output")}) {
    SCOPED_TRACE(variant);
    const Problem problem =
        variant == "psi" ? Load(kPaper, {}) : Load(kPaper, {"petm_b_signal=output", "petm_c=true"});
    const std::string exe = BuildHooked(problem, "bad_y_" + variant);
    if (exe.empty()) return;
    HookedRun clean = RunHooked(exe, "none 0 0 -1 0");
    EXPECT_FALSE(NonFinite(clean.loop));
    // An instant at which follower 2's sensor transmits in the clean run, so
    // that skipping the sample changes the run.
    const std::vector<double> b2 = Triggers(clean.loop, 'B', 2);
    double t_bad = -1;
    for (double t : b2)
      if (t >= 0.5) {
        t_bad = t;
        break;
      }
    ASSERT_GT(t_bad, 0) << "follower 2 has no PETM-B event after 0.5 s";
    char window[64];
    std::snprintf(window, sizeof window, " 2 %.17g %.17g ", t_bad, t_bad);
    HookedRun skipped = RunHooked(exe, "skip_sensor" + std::string(window) + "0");
    EXPECT_NE(skipped.loop, clean.loop) << "skipping the sample changes nothing: a weak test";
    EXPECT_FALSE(NonFinite(skipped.loop));
    const std::vector<double> b2_skipped = Triggers(skipped.loop, 'B', 2);
    EXPECT_TRUE(!b2_skipped.empty() && b2_skipped.back() > t_bad + 0.1);
    std::vector<std::string> kinds = {"y"};
    if (variant == "psi") kinds.push_back("vbar");
    for (const std::string& kind : kinds) {
      for (const char* value : {"nan", "inf", "-inf", "1e308", "-1e308", "2e8"}) {
        SCOPED_TRACE(kind + " = " + value);
        HookedRun bad = RunHooked(exe, kind + window + value);
        EXPECT_EQ(bad.loop, skipped.loop);
        EXPECT_FALSE(NonFinite(bad.loop));
        ASSERT_EQ(bad.statuses.size(), 1u);
        EXPECT_EQ(bad.statuses[0].substr(bad.statuses[0].rfind(' ')), " 0");  // nothing sent
        EXPECT_EQ(bad.status, 2) << "the example reports the fault";
        EXPECT_NE(bad.text.find("fault 2 controller 0x0 0 sensor"), std::string::npos);
        for (const auto& [i, f] : bad.faults) {
          EXPECT_EQ(f.controller, 0u) << i;
          EXPECT_EQ(f.controller_rejected, 0u) << i;
          EXPECT_EQ(f.sensor, i == 2 ? (kind == "y" ? 0x8u : 0x10u) : 0u) << i;
          EXPECT_EQ(f.sensor_rejected, i == 2 ? 1u : 0u) << i;
          EXPECT_EQ(f.in_a_row, 0u) << i << ": the later good samples were accepted";
        }
      }
    }
    // Within the limit a value is a measurement like any other: sent, no fault.
    HookedRun large = RunHooked(exe, "y" + std::string(window) + "5e7");
    ASSERT_EQ(large.statuses.size(), 1u);
    EXPECT_EQ(large.statuses[0].substr(large.statuses[0].rfind(' ')), " 1");
    EXPECT_EQ(large.faults[2].sensor, 0u);
    EXPECT_EQ(large.faults[2].sensor_rejected, 0u);
    // A bad PETM-B message at the controller: as if it had not arrived.
    HookedRun lost = RunHooked(exe, "skip_b" + std::string(window) + "0");
    EXPECT_FALSE(NonFinite(lost.loop));
    for (const char* value : {"nan", "inf", "1e308"}) {
      SCOPED_TRACE(std::string("b = ") + value);
      HookedRun bad = RunHooked(exe, "b" + std::string(window) + value);
      EXPECT_EQ(bad.loop, lost.loop);
      EXPECT_FALSE(NonFinite(bad.loop));
      ASSERT_EQ(bad.statuses.size(), 1u);
      EXPECT_EQ(bad.statuses[0].substr(bad.statuses[0].rfind(' ')), " -2");  // PETUNE_REJECTED
      EXPECT_EQ(bad.faults[2].controller, 0x4u);
      EXPECT_EQ(bad.faults[2].controller_rejected, 1u);
      EXPECT_EQ(bad.faults[2].sensor, 0u);
    }
  }
}

// A sensor stuck at NaN: every sample is rejected and counted, never
// silently. Stuck over [1, 3] s the run equals the one without those
// samples, the fault bit reads set, the count equals the corrupted calls the
// hooks made, and the first good sample after the window continues (in a row
// back to 0). Stuck to the end, the in-a-row count equals every sample since
// 1 s. Stuck from t = 0: the initial sample is not sent, and the first good
// one is, whatever the threshold.
TEST_F(ExportC, StuckNaNSensorRaisesTheFault) {
  const Problem problem = Load(kPaper, {});
  const std::string exe = BuildHooked(problem, "stuck");
  if (exe.empty()) return;
  HookedRun clean = RunHooked(exe, "none 0 0 -1 0");
  std::size_t silenced = 0;
  for (double t : Triggers(clean.loop, 'B', 2)) silenced += (t >= 1 && t <= 3) ? 1 : 0;
  EXPECT_GT(silenced, 0u) << "follower 2's PETM-B is silent over [1, 3] anyway: a weak test";

  HookedRun skipped = RunHooked(exe, "skip_sensor 2 1 3 0");
  HookedRun stuck = RunHooked(exe, "y 2 1 3 nan");
  EXPECT_EQ(stuck.loop, skipped.loop);
  EXPECT_FALSE(NonFinite(stuck.loop));
  EXPECT_GT(stuck.statuses.size(), 100u);   // Ts = 0.01 s over 2 s
  EXPECT_EQ(stuck.faults[2].sensor, 0x8u);  // PETUNE_FAULT_MEASUREMENT
  EXPECT_EQ(stuck.faults[2].sensor_rejected, stuck.statuses.size());
  EXPECT_EQ(stuck.faults[2].in_a_row, 0u);
  const std::vector<double> after = Triggers(stuck.loop, 'B', 2);
  EXPECT_TRUE(!after.empty() && after.back() > 3) << "PETM-B after the sensor recovered";

  HookedRun forever = RunHooked(exe, "y 2 1 1e9 nan");
  EXPECT_FALSE(NonFinite(forever.loop));
  EXPECT_EQ(forever.faults[2].sensor, 0x8u);
  EXPECT_GT(forever.statuses.size(), stuck.statuses.size());
  EXPECT_EQ(forever.faults[2].sensor_rejected, forever.statuses.size());
  EXPECT_EQ(forever.faults[2].in_a_row, forever.statuses.size());
  for (double t : Triggers(forever.loop, 'B', 2)) EXPECT_LT(t, 1) << "sent while stuck";

  HookedRun from_start = RunHooked(exe, "y 2 0 0.5 nan");
  EXPECT_FALSE(NonFinite(from_start.loop));
  ASSERT_FALSE(from_start.statuses.empty());
  EXPECT_EQ(from_start.statuses[0], "y 2 0 0");  // sensor_init: rejected, nothing sent
  EXPECT_EQ(from_start.faults[2].sensor, 0x8u);
  EXPECT_EQ(from_start.faults[2].sensor_rejected, from_start.statuses.size());
  const std::vector<double> first = Triggers(from_start.loop, 'B', 2);
  ASSERT_FALSE(first.empty());
  EXPECT_NEAR(first[0], 0.51, 1e-9) << "the first good sample is sent";
}

// A bad leader state (NaN, Inf, 1e308) is rejected at set_leader, where the
// controller goes on with its own copy of v: the run equals the one in which
// set_leader was not called over the window. At init, a bad v0 starts the
// copy at v_hat_i(0): the run equals the one initialised with v_hat_i(0)
// (and differs from the clean run: the copy matters for 0.5 s). The status
// is PETUNE_REJECTED and PETUNE_FAULT_LEADER reads set.
TEST_F(ExportC, NaNLeaderStateIsRejected) {
  const Problem problem = Load(kPaper, {});
  const std::string exe = BuildHooked(problem, "leader");
  if (exe.empty()) return;
  HookedRun clean = RunHooked(exe, "none 0 0 -1 0");
  HookedRun skipped = RunHooked(exe, "skip_leader 1 2 2.5 0");
  EXPECT_FALSE(NonFinite(skipped.loop));
  for (const char* value : {"nan", "inf", "-1e308"}) {
    SCOPED_TRACE(value);
    HookedRun bad = RunHooked(exe, std::string("leader 1 2 2.5 ") + value);
    EXPECT_EQ(bad.loop, skipped.loop);
    EXPECT_FALSE(NonFinite(bad.loop));
    EXPECT_GT(bad.statuses.size(), 40u);
    for (const std::string& st : bad.statuses) EXPECT_EQ(st.substr(st.rfind(' ')), " -2") << st;
    EXPECT_EQ(bad.faults[1].controller, 0x1u);  // PETUNE_FAULT_LEADER
    EXPECT_EQ(bad.faults[1].controller_rejected, bad.statuses.size());
    for (int i = 2; i <= 4; ++i) EXPECT_EQ(bad.faults[i].controller, 0u) << i;
  }
  HookedRun fallback = RunHooked(exe, "init_fallback 1 0 0.5 0");
  EXPECT_NE(fallback.loop, clean.loop);
  for (const char* value : {"nan", "inf", "1e308"}) {
    SCOPED_TRACE(std::string("init ") + value);
    HookedRun bad = RunHooked(exe, std::string("init_leader 1 0 0.5 ") + value);
    EXPECT_EQ(bad.loop, fallback.loop);
    EXPECT_FALSE(NonFinite(bad.loop));
    ASSERT_EQ(bad.statuses.size(), 1u);
    EXPECT_EQ(bad.statuses[0], "init_leader 1 0 -2");
    EXPECT_EQ(bad.faults[1].controller, 0x1u);
    EXPECT_EQ(bad.faults[1].controller_rejected, 1u);
  }
}

// A bad PETM-A message (v_hat_j or S_hat_j non-finite or huge) is a lost
// message: the run equals the one in which it was not delivered, the NaN does
// not spread to the receiver's out-neighbours, and only the receiver's
// PETUNE_FAULT_BROADCAST reads set.
TEST_F(ExportC, NonFiniteBroadcastIsRejectedLikeALostMessage) {
  const Problem problem = Load(kPaper, {});
  const std::string exe = BuildHooked(problem, "broadcast");
  if (exe.empty()) return;
  HookedRun clean = RunHooked(exe, "none 0 0 -1 0");
  HookedRun lost = RunHooked(exe, "skip_a 2 0.5 2 0");
  EXPECT_NE(lost.loop, clean.loop) << "no message to follower 2 in [0.5, 2] s: a weak test";
  EXPECT_FALSE(NonFinite(lost.loop));
  for (const std::string& kind : {std::string("a"), std::string("a_S")}) {
    for (const char* value : {"nan", "-inf", "1e308"}) {
      SCOPED_TRACE(kind + " = " + value);
      HookedRun bad = RunHooked(exe, kind + " 2 0.5 2 " + value);
      EXPECT_EQ(bad.loop, lost.loop);
      EXPECT_FALSE(NonFinite(bad.loop));
      ASSERT_FALSE(bad.statuses.empty());
      for (const std::string& st : bad.statuses) EXPECT_EQ(st.substr(st.rfind(' ')), " -2") << st;
      EXPECT_EQ(bad.faults[2].controller, 0x2u);  // PETUNE_FAULT_BROADCAST
      EXPECT_EQ(bad.faults[2].controller_rejected, bad.statuses.size());
      for (int i : {1, 3, 4}) EXPECT_EQ(bad.faults[i].controller, 0u) << i;
    }
  }
}

// The same code under AddressSanitizer and UndefinedBehaviorSanitizer, when
// the compiler has them.
TEST_F(ExportC, SanitizedBuildMatchesSimulator) {
  const fs::path probe = dir_ / "probe.c";
  std::ofstream(probe) << "int main(void) { return 0; }\n";
  const std::string san = "-O1 -g -fsanitize=address,undefined -fno-sanitize-recover=all";
  if (RunShell("cc " + san + " " + probe.string() + " -o " + (dir_ / "probe").string()).status !=
          0 ||
      RunShell((dir_ / "probe").string()).status != 0)
    GTEST_SKIP() << "cc has no -fsanitize=address,undefined here";
  Check("sanitized_heterogeneous", Load(kHetero, {"petm_c=true"}), san);
}

// The comparison is sharp: code exported with half the RK4 step (a change
// docs/simulator.md#numerics measures at ~1e-8 on e_i) or with one threshold changed by 1 %
// is told apart from the simulator.
TEST_F(ExportC, ComparisonDetectsADifferentController) {
  const Problem problem = Load(kPaper, {});
  const std::string finer = BuildAndRun(Load(kPaper, {"max_step=0.005"}), "finer", "-O2");
  const Comparison a = Compare(problem, finer);
  EXPECT_TRUE(a.channels_differing > 0 || a.worst > 1e-9) << a.worst;
  const std::string other = BuildAndRun(Load(kPaper, {"iota_psi.2=2.02"}), "iota", "-O2");
  const Comparison b = Compare(problem, other);
  EXPECT_GT(b.channels_differing, 0);
  std::printf(
      "[ sensitivity ] max_step/2: %d channels differ, max |de| = %.3g; iota_psi.2 +1%%: "
      "%d channels differ\n",
      a.channels_differing, a.worst, b.channels_differing);
}

// docs/deploy.md's one-agent skeleton compiles against an export, with
// PETM-C off and on (the platform's functions declared as stubs).
TEST_F(ExportC, DeployDocSkeletonCompiles) {
  // The one-agent wiring of docs/deploy.md against an agent's library, with
  // the platform's functions of tests/codegen/cortex_m4/agent_stubs.h.
  std::ifstream doc(std::string(PETUNE_SOURCE_DIR) + "/docs/deploy.md");
  const std::string text((std::istreambuf_iterator<char>(doc)), {});
  const std::size_t begin = text.find("static petune_controller_t ctrl;");
  ASSERT_NE(begin, std::string::npos);
  const std::string code = text.substr(begin, text.find("```", begin) - begin);
  const std::string board = std::string(PETUNE_SOURCE_DIR) + "/tests/codegen/cortex_m4";
  for (const char* petm_c : {"false", "true"}) {
    for (const CRealType real : {CRealType::kDouble, CRealType::kFloat}) {
      const fs::path d = dir_ / (std::string("skeleton_") + petm_c +
                                 (real == CRealType::kFloat ? "_float" : "_double"));
      WriteLibrary(
          AgentC(Load(kPaper, {std::string("petm_c=") + petm_c}), json::object(), 1, real), d);
      std::ofstream(d / "agent.c") << "#include \"agent_stubs.h\"\n" << code;
      const Shell cc = RunShell("cd " + d.string() + " && cc " + kStrict + "-O2 -I. -I" + board +
                                " petune_controller.c agent.c " + board +
                                "/agent_stubs.c -lm -o agent && ./agent");
      EXPECT_EQ(cc.status, 0) << cc.out;
    }
  }
}

TEST_F(ExportC, InvalidProblemIsAnInputErrorNamingTheField) {
  Problem p = Load(kPaper, {});
  p.design.T = -1;
  try {
    ControllerC(p, json::object());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "design.T");
  }
}

TEST_F(ExportC, ReadableJsonKeepsRowsOnOneLine) {
  const json doc = io::ReadJsonFile(kPaper);
  const std::string text = ReadableJson(doc);
  EXPECT_EQ(json::parse(text), doc);
  EXPECT_NE(text.find("\"S\": [\n"), std::string::npos) << text.substr(0, 400);
  EXPECT_NE(text.find("[0, 1],\n"), std::string::npos) << text.substr(0, 400);
  EXPECT_NE(text.find("\"v0\": [0.9, -0.5]"), std::string::npos);
}

TEST_F(ExportC, ExportSources) {
  // A plain problem file: complete, with every value explicit.
  const ExportSource file = LoadExportSource(kPaper, std::nullopt, "test");
  EXPECT_EQ(io::ParseProblem(file.problem).design.T, 0.01);
  EXPECT_TRUE(file.problem["design"].contains("followers"));
  EXPECT_THROW(LoadExportSource(kPaper, std::string("knee"), "test"), InputError);
  // A simulate output directory: its problem.json, metrics as provenance.
  const fs::path sim = dir_ / "sim";
  fs::create_directories(sim);
  std::ofstream(sim / "problem.json") << file.problem.dump();
  std::ofstream(sim / "summary.json") << json{{"metrics", {{"messages", 173}}}}.dump();
  const ExportSource s = LoadExportSource(sim.string(), std::nullopt, "test");
  EXPECT_EQ(s.problem, file.problem);
  EXPECT_EQ(s.provenance["metrics"]["messages"], 173);
  EXPECT_THROW(LoadExportSource((dir_ / "nothing").string(), std::nullopt, "test"), InputError);
  // The c-header names the options and carries the provenance.
  const std::string header = DesignCHeader(io::ParseProblem(file.problem), s.provenance);
  EXPECT_NE(header.find("#define PETUNE_TRIGGER_RULE_AND 0"), std::string::npos);
  EXPECT_NE(header.find("messages = 173"), std::string::npos);
  EXPECT_NE(header.find("petune_edges[4][2] = {{1, 2}, {1, 3}, {2, 4}, {3, 4}}"),
            std::string::npos);
  // ... and compiles cleanly, for a heterogeneous system too.
  for (const std::string& problem_file : {kPaper, kHetero}) {
    const fs::path h = dir_ / "design.h";
    std::ofstream(h) << DesignCHeader(io::LoadProblemFile(problem_file), s.provenance);
    const Shell cc =
        RunShell("cc -std=c99 -Wall -Wextra -Werror -pedantic -fsyntax-only -x c " + h.string());
    EXPECT_EQ(cc.status, 0) << cc.out;
  }
}


// The trigger count of every channel and follower of a C run.
int Triggers(const CRun& r) {
  int n = 0;
  for (const auto& channel : r.times)
    for (const auto& follower : channel) n += static_cast<int>(follower.size());
  return n;
}

TEST_F(ExportC, WarningFreeAtEveryOptimisationLevel) {
  // Every kind of generated file (the network, float, one agent, the units
  // and their loop), with PETM-C, on followers of different dimensions.
  const Problem p = Load(kHetero, {"petm_c=true"});
  WriteLibrary(ControllerC(p, json::object()), dir_ / "net");
  WriteLibrary(ControllerC(p, json::object(), CRealType::kFloat), dir_ / "netf");
  WriteUnits(AgentsC(p, json::object(), CRealType::kFloat), dir_ / "unitsf");
  // unit_1.c includes agent 1's float library; the network's double library
  // and the float example cover the rest of the text.
  const std::string files =
      "net/petune_controller.c netf/petune_example.c unitsf/unit_1.c unitsf/petune_network.c";
  std::vector<std::string> compilers = {"gcc"};
  const std::string clang = Clang();
  if (!clang.empty()) compilers.push_back(clang);
  else std::printf("[ warnings ] no clang: gcc only (scripts/install-deps.sh installs clang-14)\n");
  // Every (compiler, level, file), two at a time; a failure prints its command.
  std::string jobs;
  for (const std::string& cc : compilers)
    for (const char* level : {"-O0", "-O2", "-Os", "-O3"})
      for (std::istringstream in(files); in;) {
        std::string f;
        if (in >> f) jobs += cc + " " + kStrict + level + " -c " + f + " -o /dev/null\n";
      }
  std::ofstream(dir_ / "jobs.txt") << jobs;
  const Shell build = RunShell("cd " + dir_.string() +
                               " && xargs -P 2 -I CMD sh -c 'CMD || { echo FAILED: CMD; exit 255; }'"
                               " < jobs.txt");
  EXPECT_EQ(build.status, 0) << build.out.substr(0, 3000);
  EXPECT_EQ(build.out.find("FAILED"), std::string::npos) << build.out.substr(0, 3000);
}

TEST_F(ExportC, PetmAFloorsMatchSimulator) {
  // iota_S_bar, iota_v_bar in the exported thresholds, as in the simulator's.
  const Problem floored = Load(kPaper, {"iota_S_bar=1e-4", "iota_v_bar=2e-4"});
  Check("floors", floored);
  const SimulationResult bare = Simulator(Load(kPaper, {})).Simulate();
  EXPECT_LT(Simulator(floored).Simulate().channel(Channel::kA).total(),
            bare.channel(Channel::kA).total());
}

// The wire format against an independent encoding: the bytes a C program
// packs must be exactly these, and unpack must give back every bit.
std::string LittleEndianHex(std::uint64_t bits, int bytes) {
  std::string out;
  char b[3];
  for (int k = 0; k < bytes; ++k) {
    std::snprintf(b, sizeof b, "%02x", static_cast<unsigned>((bits >> (8 * k)) & 0xFFu));
    out += b;
  }
  return out;
}

const char kWireTest[] = R"C(#include <stdio.h>
#include <string.h>
#include "petune_controller.h"

static void hex(const char *what, const unsigned char *b, size_t n) {
  size_t k;
  printf("%s ", what);
  for (k = 0; k < n; ++k) printf("%02x", b[k]);
  printf("\n");
}

/* value k: (k + 1) / 4 with alternating sign, exact in float and double */
static petune_real_t value(int k) {
  const petune_real_t x = (petune_real_t)(k + 1) * (petune_real_t)0.25;
  return k % 2 ? -x : x;
}

int main(void) {
  petune_broadcast_t m, back;
  unsigned char buf[PETUNE_BROADCAST_BYTES], small[PETUNE_SAMPLE_BYTES_MAX];
  petune_real_t vals[PETUNE_NY_MAX], got[PETUNE_NY_MAX];
  unsigned long seq = 0;
  size_t n;
  int r, c, from = -1, same;
  m.from = 3;
  for (r = 0; r < PETUNE_NV; ++r) {
    for (c = 0; c < PETUNE_NV; ++c) m.S_hat[r][c] = value(r * PETUNE_NV + c);
    m.v_hat[r] = value(PETUNE_NV * PETUNE_NV + r);
  }
  n = petune_pack_broadcast(&m, 0x01020304ul, buf);
  printf("size %u %d\n", (unsigned)n, (int)PETUNE_BROADCAST_BYTES);
  hex("broadcast", buf, n);
  r = petune_unpack_broadcast(buf, n, &back, &seq);
  same = memcmp(&back.S_hat, &m.S_hat, sizeof m.S_hat) == 0 &&
         memcmp(&back.v_hat, &m.v_hat, sizeof m.v_hat) == 0;
  printf("unpack %d %d %lu %d\n", r, back.from, seq, same);
  printf("short %d\n", petune_unpack_broadcast(buf, n - 1, &back, &seq));
  printf("long %d\n", petune_unpack_broadcast(buf, n + 1, &back, &seq));
  buf[0] = PETUNE_KIND_SAMPLE;
  printf("kind %d\n", petune_unpack_broadcast(buf, n, &back, &seq));
  buf[0] = PETUNE_KIND_BROADCAST;
  buf[1] = (unsigned char)(12 - PETUNE_REAL_BYTES);
  printf("width %d\n", petune_unpack_broadcast(buf, n, &back, &seq));
  for (r = 0; r < PETUNE_NY_MAX; ++r) vals[r] = value(10 + r);
  n = petune_pack_sample(258, 7ul, vals, PETUNE_NY_MAX, small);
  hex("sample", small, n);
  r = petune_unpack_sample(small, n, PETUNE_NY_MAX, &from, &seq, got);
  printf("sample_unpack %d %d %lu %d\n", r, from, seq, memcmp(got, vals, sizeof got) == 0);
  printf("as_input %d\n", petune_unpack_input(small, n, PETUNE_NY_MAX, &from, &seq, got));
  n = petune_pack_input(1, 0xFFFFFFFFul, vals, 1, small);
  hex("input", small, n);
  return 0;
}
)C";

TEST_F(ExportC, PackUnpackRoundTripsBitForBit) {
  const Problem p = Load(kHetero, {});  // nv = 2, ny = 1 .. 2
  for (const bool single : {false, true}) {
    const fs::path d = dir_ / (single ? "wire_float" : "wire_double");
    WriteLibrary(ControllerC(p, json::object(), single ? CRealType::kFloat : CRealType::kDouble),
                 d);
    std::ofstream(d / "wire.c") << kWireTest;
    const Shell build = RunShell("cd " + d.string() + " && cc " + kStrict +
                                 "-O2 petune_controller.c wire.c -lm -o wire && ./wire");
    ASSERT_EQ(build.status, 0) << build.out;
    const int width = single ? 4 : 8;
    const auto bits = [&](int k) -> std::uint64_t {
      const double x = (k + 1) * 0.25 * (k % 2 ? -1 : 1);
      return single ? std::bit_cast<std::uint32_t>(static_cast<float>(x))
                    : std::bit_cast<std::uint64_t>(x);
    };
    const int nv = 2, ny = 2;
    std::string broadcast = "01" + LittleEndianHex(static_cast<std::uint64_t>(width), 1) +
                            "0300" + "04030201";
    for (int k = 0; k < nv * nv + nv; ++k) broadcast += LittleEndianHex(bits(k), width);
    std::string sample = "02" + LittleEndianHex(static_cast<std::uint64_t>(width), 1) + "0201" +
                         "07000000";
    for (int k = 0; k < ny; ++k) sample += LittleEndianHex(bits(10 + k), width);
    const std::string input = "03" + LittleEndianHex(static_cast<std::uint64_t>(width), 1) +
                              "0100" + "ffffffff" + LittleEndianHex(bits(10), width);
    const std::string size = std::to_string(8 + (nv * nv + nv) * width);
    const std::string want = "size " + size + " " + size + "\nbroadcast " + broadcast +
                             "\nunpack 0 3 16909060 1\nshort -3\nlong -3\nkind -3\nwidth -3\n"
                             "sample " + sample + "\nsample_unpack 0 258 7 1\nas_input -3\n"
                             "input " + input + "\n";
    EXPECT_EQ(build.out, want) << (single ? "float" : "double");
  }
}

TEST_F(ExportC, AgentLibraryHoldsOnlyItsOwnTables) {
  const Problem p = Load(kPaper, {});
  const ControllerSources a = AgentC(p, json::object(), 3);  // follower 4: in-neighbours 2, 3
  EXPECT_TRUE(a.example.empty());
  EXPECT_NE(a.header.find("#define PETUNE_N_LOCAL 1 "), std::string::npos);
  EXPECT_NE(a.header.find("#define PETUNE_AGENT_ID 3 "), std::string::npos);
  EXPECT_NE(a.header.find("#define PETUNE_IN_MAX 2 "), std::string::npos);
  std::size_t entries = 0;
  for (std::size_t at = a.source.find("{/* follower "); at != std::string::npos;
       at = a.source.find("{/* follower ", at + 1))
    ++entries;
  EXPECT_EQ(entries, 1u);
  EXPECT_NE(a.source.find(".id = 3, "), std::string::npos);
  EXPECT_NE(a.source.find(".in = {1, 2}"), std::string::npos);
  // Follower 1's damping (-0.3) is not in follower 4's firmware; its own (-0.4) is.
  EXPECT_EQ(a.source.find("-0.3}"), std::string::npos);
  EXPECT_NE(a.source.find("-0.4}"), std::string::npos);
  for (const int bad : {-1, 4}) {
    try {
      AgentC(p, json::object(), bad);
      ADD_FAILURE() << "no error for follower index " << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(e.path(), "--follower");
    }
  }
}

TEST_F(ExportC, AgentUnitsOverPackedMessagesMatchSimulator) {
  // N separately compiled agent units that exchange only packed bytes, each
  // stepping on its own instants: with T = Ts_i (both examples) the merged
  // grid, so bit for bit the simulator's.
  struct Case {
    std::string name;
    Problem problem;
    bool own;  // periods differ: the agents' own instants are not the merged grid
  };
  std::vector<Case> cases = {{"units_paper", Load(kPaper, {}), false},
                             {"units_hetero_petm_c", Load(kHetero, {"petm_c=true"}), false}};
  // Periods of 10, 5, 2.5 and 6.67 ms: each agent integrates its own
  // intervals, the merged-grid simulator splits them at the others'
  // instants; the trigger instants stay identical (measured: e_i within 8e-8).
  Problem mixed = Load(kPaper, {});
  const double periods[] = {0.01, 0.005, 0.0025, 0.02 / 3};
  for (int i = 0; i < 4; ++i) mixed.design.followers[static_cast<std::size_t>(i)].Ts = periods[i];
  cases.push_back({"units_own_instants", mixed, true});
  for (const Case& c : cases) {
    const std::string d = WriteUnits(AgentsC(c.problem, json::object()), dir_ / c.name);
    const Shell run = RunShell("cd " + d + " && cc " + kStrict +
                               "-O2 unit_*.c petune_network.c -lm -o loop && ./loop");
    ASSERT_EQ(run.status, 0) << run.out.substr(0, 2000);
    const Comparison r = Compare(c.problem, run.out, c.own);
    EXPECT_EQ(r.channels_differing, 0) << c.name << ": " << r.first_difference;
    EXPECT_GT(r.triggers, 0);
    EXPECT_EQ(r.matched, r.instants) << c.name << ": instants the simulator does not have";
    EXPECT_LT(r.worst, c.own ? 1e-6 : 1e-9) << c.name;
    std::printf("[ %s ] %d trigger instants identical: %s; max |e_C - e_simulator| = %.3g\n",
                c.name.c_str(), r.triggers, r.channels_differing == 0 ? "yes" : "NO", r.worst);
  }
}

// The float closed loop against the double simulation: the documented
// tolerance (docs/deploy.md, "Single precision") on the trigger count and
// on e_i. Without floors, the thresholds 2 e^-t come within float's
// round-off after 10 to 12 s, and from then on the float run's decisions
// part from the double one's (a few more or fewer triggers).
constexpr double kFloatCountTolerance = 0.06;  // |count_float / count_double - 1|
constexpr double kFloatErrorTolerance = 1e-4;  // max |e_float - e_double| (measured 3e-6)

struct FloatDeviation {
  int count_double = 0, count_float = 0;
  double worst = 0;
};

FloatDeviation FloatAgainstDouble(const Problem& problem, const std::string& output) {
  const SimulationResult sim = Simulator(problem).Simulate();
  FloatDeviation d;
  for (const Channel ch : {Channel::kA, Channel::kB, Channel::kC})
    d.count_double += sim.channel(ch).total();
  const CRun c = Parse(output, problem.system.N());
  d.count_float = Triggers(c);
  const Trajectories& tr = sim.trajectories;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    // Float instants are float multiples of T: match to the nearest grid time.
    const auto it = c.errors.lower_bound(tr.t[k] - 1e-5);
    if (it == c.errors.end() || std::abs(it->first - tr.t[k]) > 1e-5) continue;
    for (std::size_t i = 0; i < it->second.size(); ++i)
      for (std::size_t q = 0; q < it->second[i].size(); ++q)
        d.worst = std::max(d.worst, std::abs(it->second[i][q] -
                                             tr.e[i](static_cast<Eigen::Index>(q),
                                                     static_cast<Eigen::Index>(k))));
  }
  return d;
}

void ExpectWithinFloatTolerance(const std::string& name, const Problem& problem,
                                const std::string& output) {
  const FloatDeviation d = FloatAgainstDouble(problem, output);
  const double relative = d.count_float / static_cast<double>(d.count_double) - 1.0;
  EXPECT_LE(std::abs(relative), kFloatCountTolerance)
      << name << ": " << d.count_float << " float triggers, " << d.count_double << " double";
  EXPECT_LT(d.worst, kFloatErrorTolerance) << name;
  std::printf("[ %s ] triggers float %d, double %d (%+.1f %%); max |e_float - e_double| = %.3g\n",
              name.c_str(), d.count_float, d.count_double, 100.0 * relative, d.worst);
}

TEST_F(ExportC, FloatClosedLoopStaysNearTheDoubleSimulation) {
  for (const auto& [name, problem] :
       std::vector<std::pair<std::string, Problem>>{{"float_paper", Load(kPaper, {})},
                                                    {"float_hetero", Load(kHetero, {})}}) {
    const fs::path d = dir_ / name;
    WriteLibrary(ControllerC(problem, json::object(), CRealType::kFloat), d);
    const Shell run = RunShell("cd " + d.string() + " && cc " + kStrict +
                               "-O2 petune_controller.c petune_example.c -lm -o loop && ./loop");
    ASSERT_EQ(run.status, 0) << run.out.substr(0, 2000);
    ExpectWithinFloatTolerance(name, problem, run.out);
  }
  // Constants beyond float's range are refused, naming the option.
  Problem huge = Load(kPaper, {});
  huge.design.followers[0].iota_psi = 1e39;
  EXPECT_THROW(ControllerC(huge, json::object(), CRealType::kFloat), InputError);
}

TEST_F(ExportC, FloatAdviceNamesTheFloorsAThresholdNeeds) {
  // The paper's thresholds 2 e^-t reach 1e-4 x |v0| (1.03e-4) at t = ln(2 / 1.03e-4) = 9.87 s.
  const std::vector<std::string> bare = FloatAdvice(Load(kPaper, {}));
  ASSERT_EQ(bare.size(), 3u);  // PETM-A S and v, PETM-B; PETM-C is off
  EXPECT_NE(bare[0].find("iota_S_bar"), std::string::npos) << bare[0];
  EXPECT_NE(bare[0].find("t = 9.87 s"), std::string::npos) << bare[0];
  EXPECT_NE(bare[2].find("iota_psi_bar"), std::string::npos) << bare[2];
  // Floors above the level, or a horizon before the crossing: nothing to say.
  EXPECT_TRUE(FloatAdvice(Load(kPaper, {"iota_S_bar=2e-4", "iota_v_bar=2e-4", "iota_psi_bar=2e-4"}))
                  .empty());
  EXPECT_TRUE(FloatAdvice(Load(kPaper, {"horizon=9.8"})).empty());
  // One follower without its floor is named alone; PETM-C counts when on.
  const std::vector<std::string> one =
      FloatAdvice(Load(kPaper, {"iota_S_bar=2e-4", "iota_v_bar=2e-4", "iota_psi_bar=2e-4",
                                "iota_psi_bar.3=0", "petm_c=true"}));
  ASSERT_EQ(one.size(), 2u);
  EXPECT_NE(one[0].find("follower 3 "), std::string::npos) << one[0];
  EXPECT_NE(one[1].find("PETM-C"), std::string::npos) << one[1];
  // float's resolution of t at a long horizon.
  const std::vector<std::string> long_run =
      FloatAdvice(Load(kPaper, {"iota_S_bar=1", "iota_v_bar=1", "iota_psi_bar=1", "horizon=2000"}));
  ASSERT_EQ(long_run.size(), 1u);
  EXPECT_NE(long_run[0].find("time: float resolves"), std::string::npos) << long_run[0];
}

// The closed loop on an emulated Cortex-M4F (QEMU mps2-an386, output by
// semihosting), cross-compiled as firmware is: -Os, hard float.
TEST_F(ExportC, CortexM4FRunsTheAgentUnitsOnQemu) {
  for (const char* tool : {"arm-none-eabi-gcc", "arm-none-eabi-nm", "qemu-system-arm"})
    if (RunShell(std::string("command -v ") + tool).status != 0)
      GTEST_SKIP() << tool << " not found: scripts/install-deps.sh installs gcc-arm-none-eabi, "
                              "libnewlib-arm-none-eabi and qemu-system-arm";
  const std::string board = std::string(PETUNE_SOURCE_DIR) + "/tests/codegen/cortex_m4";
  const std::string arm = "arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 "
                          "-mfloat-abi=hard -Os -std=c99 -Wall -Wextra -Werror ";
  const std::string link = board + "/startup.c -T " + board +
                           "/mps2_an386.ld --specs=rdimon.specs -nostartfiles -lm -o loop.elf";
  // Bounded: a run that does not finish is killed (the loop takes < 3 s).
  const std::string qemu =
      "timeout 60 qemu-system-arm -M mps2-an386 -nographic -monitor none -serial none "
      "-semihosting-config enable=on,target=native -kernel loop.elf";
  struct Case {
    std::string name;
    Problem problem;
    CRealType real;
  };
  const std::vector<Case> cases = {{"m4_paper_double", Load(kPaper, {}), CRealType::kDouble},
                                   {"m4_paper_float", Load(kPaper, {}), CRealType::kFloat},
                                   {"m4_hetero_float", Load(kHetero, {}), CRealType::kFloat}};
  for (const Case& c : cases) {
    const std::string d = WriteUnits(AgentsC(c.problem, json::object(), c.real), dir_ / c.name);
    const Shell build = RunShell("cd " + d + " && " + arm + "unit_*.c petune_network.c " + link);
    ASSERT_EQ(build.status, 0) << c.name << ":\n" << build.out.substr(0, 3000);
    const Shell run = RunShell("cd " + d + " && " + qemu);
    ASSERT_EQ(run.status, 0) << c.name << ":\n" << run.out.substr(0, 2000);
    ASSERT_NE(run.out.find("exit 0\n"), std::string::npos) << run.out.substr(0, 2000);
    if (c.real == CRealType::kDouble) {
      const Comparison r = Compare(c.problem, run.out);
      EXPECT_EQ(r.channels_differing, 0) << c.name << ": " << r.first_difference;
      EXPECT_LT(r.worst, 1e-9) << c.name;
      std::printf("[ %s ] %d trigger instants identical to the simulator's: %s\n",
                  c.name.c_str(), r.triggers, r.channels_differing == 0 ? "yes" : "NO");
    } else {
      ExpectWithinFloatTolerance(c.name, c.problem, run.out);
    }
  }
  // One agent's float firmware (the wiring of docs/deploy.md with stub
  // peripherals) links no double-precision routine.
  std::ifstream doc(std::string(PETUNE_SOURCE_DIR) + "/docs/deploy.md");
  const std::string text((std::istreambuf_iterator<char>(doc)), {});
  const std::size_t begin = text.find("static petune_controller_t ctrl;");
  ASSERT_NE(begin, std::string::npos);
  const fs::path fw = dir_ / "m4_firmware";
  WriteLibrary(AgentC(Load(kPaper, {}), json::object(), 3, CRealType::kFloat), fw);
  std::ofstream(fw / "agent.c") << "#include \"agent_stubs.h\"\n"
                                << text.substr(begin, text.find("```", begin) - begin);
  const Shell firmware = RunShell(
      "cd " + fw.string() + " && " + arm + "-I. -I" + board +
      " -ffunction-sections -fdata-sections -Wl,--gc-sections petune_controller.c agent.c " +
      board + "/agent_stubs.c --specs=nano.specs --specs=nosys.specs -lm -o fw.elf && " +
      "arm-none-eabi-nm fw.elf > symbols.txt && grep -c ' __aeabi_d' symbols.txt || true");
  ASSERT_FALSE(firmware.out.empty());
  EXPECT_EQ(firmware.out, "0\n") << "double-precision routines linked:\n" << firmware.out;
}

}  // namespace
}  // namespace petune::codegen
