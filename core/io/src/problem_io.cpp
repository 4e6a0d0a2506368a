// The problem file (docs/design.md §5) <-> petune::Problem, and `--set` overrides.
//
// Strict by design: unknown keys, wrong JSON types, ragged matrices and
// non-finite numbers are errors naming the JSON path, because a typo that
// silently fell back to a default would make a tuning run meaningless.
// Paths use 0-based array indices as in the JSON text ("system.followers[2]"
// is follower 3); `--set NAME.k` uses the 1-based follower number k.
//
// Defaults (model.hpp): design / simulation / theory values are the paper's.
// A follower's E, D, Dm, Fm default to zero matrices of the right size. K and
// L default to the paper's K = [-5 -5], L = [-5; -5] only for followers shaped
// like the paper's (n = 2, m = 1, ny = 1); any other follower must give them.
#include "petune/io/problem_io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <regex>
#include <set>
#include <span>
#include <string_view>
#include <system_error>
#include <utility>

#include "petune/core/errors.hpp"
#include "petune/io/parameters.hpp"

namespace petune::io {
namespace {

using nlohmann::json;

// ---------------------------------------------------------------------------
// Paths and errors

std::string Join(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

std::string Indexed(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

[[noreturn]] void Fail(const std::string& path, const std::string& message) {
  throw InputError(path, message);
}

// Appended piece by piece: GCC 12 gives a false -Wrestrict on "'" + std::string.
std::string Quoted(std::string_view text) {
  std::string quoted = "'";
  quoted += text;
  quoted += '\'';
  return quoted;
}

// For messages: never throws, even on invalid UTF-8 in a string.
std::string SafeDump(const json& value) {
  return value.dump(-1, ' ', false, json::error_handler_t::replace);
}

// 1-based line and column of a 0-based byte offset in `text`.
std::pair<std::size_t, std::size_t> LineAndColumn(const std::string& text, std::size_t offset) {
  offset = std::min(offset, text.size());
  const auto begin = text.begin();
  const auto line = 1 + static_cast<std::size_t>(std::count(begin, begin + offset, '\n'));
  const std::size_t line_start = offset == 0 ? std::string::npos : text.rfind('\n', offset - 1);
  const std::size_t column = line_start == std::string::npos ? offset + 1 : offset - line_start;
  return {line, column};
}

[[noreturn]] void FailInText(const std::string& file, const std::string& text, std::size_t offset,
                             const std::string& detail) {
  const auto [line, column] = LineAndColumn(text, offset);
  throw InputError("", file + ": line " + std::to_string(line) + ", column " +
                           std::to_string(column) + ": invalid JSON: " + detail);
}

// nlohmann's what() is "[json.exception.NAME.ID] DETAIL"; keep DETAIL, and
// drop its "parse error at line L, column C: " prefix (we compute our own).
std::string ExceptionDetail(const std::string& what) {
  std::string detail = what;
  if (detail.rfind("[json.exception.", 0) == 0) {
    const std::size_t end = detail.find("] ");
    if (end != std::string::npos) detail = detail.substr(end + 2);
  }
  if (detail.rfind("parse error", 0) == 0) {
    const std::size_t colon = detail.find(": ");
    if (colon != std::string::npos) detail = detail.substr(colon + 2);
  }
  return detail;
}

// ---------------------------------------------------------------------------
// Key sets, derived from the parameter table so the file and --set agree

std::vector<std::string_view> NamesInScope(ParameterScope scope) {
  std::vector<std::string_view> names;
  for (const Parameter& parameter : Parameters()) {
    if (parameter.scope == scope) names.push_back(parameter.name);
  }
  return names;
}

std::vector<std::string_view> DesignKeys() {
  std::vector<std::string_view> keys = NamesInScope(ParameterScope::kDesignShared);
  const std::vector<std::string_view> per_follower = NamesInScope(ParameterScope::kPerFollower);
  keys.insert(keys.end(), per_follower.begin(), per_follower.end());
  keys.push_back("followers");
  return keys;
}

std::vector<std::string_view> SimulationKeys() {
  std::vector<std::string_view> keys = NamesInScope(ParameterScope::kSimulation);
  keys.push_back("initial_estimates");
  return keys;
}

constexpr std::string_view kTopLevelKeys[] = {"system", "design", "simulation", "theory"};
constexpr std::string_view kSystemKeys[] = {"leader", "followers", "graph"};
constexpr std::string_view kLeaderKeys[] = {"S", "v0"};
constexpr std::string_view kFollowerKeys[] = {"A", "B", "C", "D", "E", "F", "Cm", "Dm", "Fm", "x0"};
constexpr std::string_view kGraphKeys[] = {"leader_to", "edges"};
constexpr std::string_view kInitialEstimateKeys[] = {"S_hat", "v_hat", "X_hat", "U_hat", "x_hat"};

// The enum spellings of the file (also written by ProblemToJson).
constexpr std::pair<std::string_view, TriggerRule> kTriggerRules[] = {{"or", TriggerRule::kOr},
                                                                      {"and", TriggerRule::kAnd}};
constexpr std::pair<std::string_view, ObserverInput> kObserverInputs[] = {
    {"applied", ObserverInput::kApplied}, {"omega", ObserverInput::kOmega}};
constexpr std::pair<std::string_view, PetmBSignal> kPetmBSignals[] = {
    {"psi", PetmBSignal::kPsi}, {"output", PetmBSignal::kOutput}};

template <typename Enum, std::size_t Count>
std::string_view ChoiceName(const std::pair<std::string_view, Enum> (&choices)[Count], Enum value) {
  for (const auto& [name, choice] : choices) {
    if (choice == value) return name;
  }
  return choices[0].first;
}

// ---------------------------------------------------------------------------
// Reading JSON values (never lets a nlohmann type_error escape)

const json* Find(const json& object, std::string_view key) {
  const auto it = object.find(std::string(key));
  return it == object.end() ? nullptr : &*it;
}

const json& Require(const json& object, const std::string& path, std::string_view key) {
  const json* value = Find(object, key);
  if (value == nullptr) Fail(Join(path, key), "required");
  return *value;
}

void RequireObject(const json& value, const std::string& path) {
  if (!value.is_object()) {
    Fail(path, std::string("expected an object, got ") + value.type_name());
  }
}

// Unknown keys are errors, with the closest allowed names as a hint.
void CheckKeys(const json& object, const std::string& path,
               std::span<const std::string_view> allowed) {
  for (const auto& item : object.items()) {
    const std::string& key = item.key();
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    const std::vector<std::string> close = ClosestNames(key, allowed);
    std::string message = "unknown key";
    if (!close.empty()) {
      message += " (did you mean " + JoinNames(close) + "?)";
    } else {
      message +=
          " (allowed here: " + JoinNames(std::vector<std::string>(allowed.begin(), allowed.end())) +
          ")";
    }
    Fail(Join(path, key), message);  // InputError escapes control characters
  }
}

double ReadNumber(const json& value, const std::string& path) {
  if (!value.is_number()) Fail(path, std::string("expected a number, got ") + value.type_name());
  const double number = value.get<double>();
  if (!std::isfinite(number)) Fail(path, "expected a finite number, got " + SafeDump(value));
  return number;
}

bool ReadBool(const json& value, const std::string& path) {
  if (!value.is_boolean()) {
    Fail(path, std::string("expected true or false, got ") + value.type_name());
  }
  return value.get<bool>();
}

// A follower number in the graph: an integer JSON token (2, not 2.0 or "2").
int ReadFollowerNumber(const json& value, const std::string& path) {
  if (!value.is_number_integer()) {
    Fail(path, std::string("expected an integer follower number, got ") +
                   (value.is_number() ? SafeDump(value) : value.type_name()));
  }
  constexpr auto kMax = static_cast<std::int64_t>(std::numeric_limits<int>::max());
  if (value.is_number_unsigned()) {
    const auto number = value.get<std::uint64_t>();
    if (number > static_cast<std::uint64_t>(kMax)) Fail(path, "follower number out of range");
    return static_cast<int>(number);
  }
  const auto number = value.get<std::int64_t>();
  if (number < -kMax || number > kMax) Fail(path, "follower number out of range");
  return static_cast<int>(number);
}

template <typename Enum, std::size_t Count>
Enum ReadChoice(const json& value, const std::string& path,
                const std::pair<std::string_view, Enum> (&choices)[Count]) {
  std::string expected;
  for (const auto& [name, choice] : choices) {
    if (value.is_string() && value.get_ref<const std::string&>() == name) return choice;
    expected += (expected.empty() ? "\"" : " or \"") + std::string(name) + "\"";
  }
  Fail(path, "expected " + expected + ", got " +
                 (value.is_string() ? SafeDump(value) : std::string(value.type_name())));
}

// Row-major nested arrays; [] is the 0x0 matrix (Validate rejects it where a
// dimension must be at least 1).
Eigen::MatrixXd ReadMatrix(const json& value, const std::string& path) {
  if (!value.is_array()) {
    Fail(path,
         std::string("expected a matrix (array of rows, e.g. [[1, 0]]), got ") + value.type_name());
  }
  const std::size_t rows = value.size();
  if (rows == 0) return Eigen::MatrixXd(0, 0);
  for (std::size_t r = 0; r < rows; ++r) {
    if (value[r].is_array()) continue;
    if (value[r].is_number()) {
      Fail(path, "expected a matrix (array of rows, e.g. [[1, 0]]), got a flat array");
    }
    Fail(Indexed(path, r),
         std::string("expected a row (array of numbers), got ") + value[r].type_name());
  }
  const std::size_t cols = value[0].size();
  Eigen::MatrixXd matrix(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  for (std::size_t r = 0; r < rows; ++r) {
    const json& row = value[r];
    if (row.size() != cols) {
      Fail(Indexed(path, r), "ragged matrix: row of length " + std::to_string(row.size()) +
                                 ", but row 0 has length " + std::to_string(cols));
    }
    for (std::size_t c = 0; c < cols; ++c) {
      matrix(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) =
          ReadNumber(row[c], Indexed(Indexed(path, r), c));
    }
  }
  return matrix;
}

Eigen::VectorXd ReadVector(const json& value, const std::string& path) {
  if (!value.is_array()) {
    Fail(path, std::string("expected a vector (flat array of numbers), got ") + value.type_name());
  }
  Eigen::VectorXd vector(static_cast<Eigen::Index>(value.size()));
  for (std::size_t k = 0; k < value.size(); ++k) {
    if (value[k].is_array()) {
      Fail(path, "expected a vector (flat array of numbers, e.g. [0.2, 0.3]), got nested arrays");
    }
    vector(static_cast<Eigen::Index>(k)) = ReadNumber(value[k], Indexed(path, k));
  }
  return vector;
}

Eigen::MatrixXd ReadMatrixOr(const json& object, const std::string& path, std::string_view key,
                             Eigen::MatrixXd fallback) {
  const json* value = Find(object, key);
  return value == nullptr ? fallback : ReadMatrix(*value, Join(path, key));
}

// One object for all followers, or an array with one object per follower.
// Returns (entry, path) per follower.
std::vector<std::pair<const json*, std::string>> PerFollowerEntries(const json& value,
                                                                    const std::string& path,
                                                                    std::size_t follower_count) {
  std::vector<std::pair<const json*, std::string>> entries;
  if (value.is_object()) {
    entries.assign(follower_count, {&value, path});
  } else if (value.is_array()) {
    if (value.size() != follower_count) {
      Fail(path, "expected " + std::to_string(follower_count) +
                     " entries (one per follower), got " + std::to_string(value.size()));
    }
    for (std::size_t i = 0; i < follower_count; ++i) {
      RequireObject(value[i], Indexed(path, i));
      entries.emplace_back(&value[i], Indexed(path, i));
    }
  } else {
    Fail(path, "expected an object (for all followers) or an array of " +
                   std::to_string(follower_count) + " objects, got " + value.type_name());
  }
  return entries;
}

// ---------------------------------------------------------------------------
// Sections

LeaderModel ParseLeader(const json& value, const std::string& path) {
  RequireObject(value, path);
  CheckKeys(value, path, kLeaderKeys);
  LeaderModel leader;
  leader.S = ReadMatrix(Require(value, path, "S"), Join(path, "S"));
  leader.v0 = ReadVector(Require(value, path, "v0"), Join(path, "v0"));
  return leader;
}

FollowerModel ParseFollower(const json& value, const std::string& path, Eigen::Index nv) {
  RequireObject(value, path);
  CheckKeys(value, path, kFollowerKeys);
  FollowerModel f;
  f.A = ReadMatrix(Require(value, path, "A"), Join(path, "A"));
  f.B = ReadMatrix(Require(value, path, "B"), Join(path, "B"));
  f.C = ReadMatrix(Require(value, path, "C"), Join(path, "C"));
  f.F = ReadMatrix(Require(value, path, "F"), Join(path, "F"));
  f.Cm = ReadMatrix(Require(value, path, "Cm"), Join(path, "Cm"));
  f.x0 = ReadVector(Require(value, path, "x0"), Join(path, "x0"));
  // Zero defaults sized from the given matrices; Validate reports mismatches.
  f.D = ReadMatrixOr(value, path, "D", Eigen::MatrixXd::Zero(f.ne(), f.m()));
  f.E = ReadMatrixOr(value, path, "E", Eigen::MatrixXd::Zero(f.n(), nv));
  f.Dm = ReadMatrixOr(value, path, "Dm", Eigen::MatrixXd::Zero(f.ny(), f.m()));
  f.Fm = ReadMatrixOr(value, path, "Fm", Eigen::MatrixXd::Zero(f.ny(), nv));
  return f;
}

Graph ParseGraph(const json& value, const std::string& path) {
  RequireObject(value, path);
  CheckKeys(value, path, kGraphKeys);
  Graph graph;
  const std::string leader_path = Join(path, "leader_to");
  const json& leader_to = Require(value, path, "leader_to");
  if (!leader_to.is_array()) {
    Fail(leader_path,
         std::string("expected an array of follower numbers, got ") + leader_to.type_name());
  }
  for (std::size_t k = 0; k < leader_to.size(); ++k) {
    graph.leader_to.push_back(ReadFollowerNumber(leader_to[k], Indexed(leader_path, k)));
  }
  // A graph may have no follower-to-follower edges (e.g. N = 1).
  if (const json* edges = Find(value, "edges")) {
    const std::string edges_path = Join(path, "edges");
    if (!edges->is_array()) {
      Fail(edges_path, std::string("expected an array of [j, i] pairs, got ") + edges->type_name());
    }
    for (std::size_t k = 0; k < edges->size(); ++k) {
      const json& edge = (*edges)[k];
      const std::string edge_path = Indexed(edges_path, k);
      if (!edge.is_array() || edge.size() != 2) {
        Fail(edge_path, "expected a pair [j, i] (follower i receives from j), got " +
                            (edge.is_array() ? std::to_string(edge.size()) + " entries"
                                             : std::string(edge.type_name())));
      }
      graph.edges.push_back({ReadFollowerNumber(edge[0], Indexed(edge_path, 0)),
                             ReadFollowerNumber(edge[1], Indexed(edge_path, 1))});
    }
  }
  return graph;
}

System ParseSystem(const json& value, const std::string& path) {
  RequireObject(value, path);
  CheckKeys(value, path, kSystemKeys);
  System system;
  system.leader = ParseLeader(Require(value, path, "leader"), Join(path, "leader"));
  const std::string followers_path = Join(path, "followers");
  const json& followers = Require(value, path, "followers");
  if (!followers.is_array()) {
    Fail(followers_path,
         std::string("expected an array of follower objects, got ") + followers.type_name());
  }
  // Checked here, not only in Validate: the per-follower sections need N >= 1.
  if (followers.empty()) Fail(followers_path, "at least one follower is required");
  for (std::size_t i = 0; i < followers.size(); ++i) {
    system.followers.push_back(
        ParseFollower(followers[i], Indexed(followers_path, i), system.nv()));
  }
  system.graph = ParseGraph(Require(value, path, "graph"), Join(path, "graph"));
  return system;
}

// The per-follower parameters present in `object` override `design`.
void ReadFollowerParameters(const json& object, const std::string& path, FollowerDesign& design,
                            bool& has_K, bool& has_L) {
  for (const Parameter& parameter : Parameters()) {
    if (parameter.scope != ParameterScope::kPerFollower) continue;
    const json* value = Find(object, parameter.name);
    if (value == nullptr) continue;
    const std::string value_path = Join(path, parameter.name);
    if (parameter.follower_number != nullptr) {
      design.*parameter.follower_number = ReadNumber(*value, value_path);
    } else if (parameter.follower_matrix != nullptr) {
      design.*parameter.follower_matrix = ReadMatrix(*value, value_path);
      (parameter.follower_matrix == &FollowerDesign::K ? has_K : has_L) = true;
    }
  }
}

// The paper's K and L fit only followers of its shape.
void DefaultGains(const FollowerModel& follower, FollowerDesign& design, bool has_K, bool has_L,
                  const std::string& path) {
  if (has_K && has_L) return;
  const bool paper_shaped = follower.n() == 2 && follower.m() == 1 && follower.ny() == 1;
  if (!paper_shaped) {
    Fail(Join(path, has_K ? "L" : "K"),
         "required (the paper's default fits only followers with n = 2, m = 1, ny = 1; this one "
         "has n = " +
             std::to_string(follower.n()) + ", m = " + std::to_string(follower.m()) +
             ", ny = " + std::to_string(follower.ny()) + ")");
  }
  if (!has_K) design.K = (Eigen::MatrixXd(1, 2) << -5, -5).finished();
  if (!has_L) design.L = (Eigen::MatrixXd(2, 1) << -5, -5).finished();
}

Design ParseDesign(const json* value, const System& system) {
  const std::string path = "design";
  Design design;
  FollowerDesign shared;  // model.hpp defaults, then design.NAME
  bool shared_K = false, shared_L = false;
  std::vector<std::pair<const json*, std::string>> entries(system.followers.size(), {nullptr, ""});
  if (value != nullptr) {
    RequireObject(*value, path);
    CheckKeys(*value, path, DesignKeys());
    for (const Parameter& parameter : Parameters()) {
      if (parameter.scope != ParameterScope::kDesignShared) continue;
      const json* item = Find(*value, parameter.name);
      if (item == nullptr) continue;
      if (parameter.design_number != nullptr) {
        design.*parameter.design_number = ReadNumber(*item, Join(path, parameter.name));
      } else if (parameter.design_flag != nullptr) {
        design.*parameter.design_flag = ReadBool(*item, Join(path, parameter.name));
      }
    }
    ReadFollowerParameters(*value, path, shared, shared_K, shared_L);
    if (const json* followers = Find(*value, "followers")) {
      entries = PerFollowerEntries(*followers, Join(path, "followers"), system.followers.size());
    }
  }
  for (std::size_t i = 0; i < system.followers.size(); ++i) {
    FollowerDesign follower = shared;
    bool has_K = shared_K, has_L = shared_L;
    const auto& [entry, entry_path] = entries[i];
    if (entry != nullptr) {
      for (std::string_view shared_name : NamesInScope(ParameterScope::kDesignShared)) {
        if (Find(*entry, shared_name) != nullptr) {
          Fail(Join(entry_path, shared_name), "shared by all followers; set it as design." +
                                                  std::string(shared_name) + " instead");
        }
      }
      CheckKeys(*entry, entry_path, NamesInScope(ParameterScope::kPerFollower));
      ReadFollowerParameters(*entry, entry_path, follower, has_K, has_L);
    }
    DefaultGains(system.followers[i], follower, has_K, has_L, Indexed("design.followers", i));
    design.followers.push_back(std::move(follower));
  }
  return design;
}

// An empty estimate ([] or [[]], [[], []], ...) means zero; it is kept as
// 0x0, the form ProblemToJson omits, so that the round trip is exact.
Eigen::MatrixXd ReadEstimateMatrix(const json& value, const std::string& path) {
  Eigen::MatrixXd matrix = ReadMatrix(value, path);
  if (matrix.size() == 0) matrix.resize(0, 0);
  return matrix;
}

InitialEstimates ParseInitialEstimates(const json& value, const std::string& path) {
  RequireObject(value, path);
  CheckKeys(value, path, kInitialEstimateKeys);
  // A missing entry stays empty, meaning zero (model.hpp).
  InitialEstimates estimates;
  if (const json* item = Find(value, "S_hat"))
    estimates.S_hat = ReadEstimateMatrix(*item, Join(path, "S_hat"));
  if (const json* item = Find(value, "v_hat"))
    estimates.v_hat = ReadVector(*item, Join(path, "v_hat"));
  if (const json* item = Find(value, "X_hat"))
    estimates.X_hat = ReadEstimateMatrix(*item, Join(path, "X_hat"));
  if (const json* item = Find(value, "U_hat"))
    estimates.U_hat = ReadEstimateMatrix(*item, Join(path, "U_hat"));
  if (const json* item = Find(value, "x_hat"))
    estimates.x_hat = ReadVector(*item, Join(path, "x_hat"));
  return estimates;
}

SimulationOptions ParseSimulation(const json* value, std::size_t follower_count) {
  const std::string path = "simulation";
  SimulationOptions simulation;
  if (value == nullptr) return simulation;
  RequireObject(*value, path);
  CheckKeys(*value, path, SimulationKeys());
  for (const Parameter& parameter : Parameters()) {
    if (parameter.scope != ParameterScope::kSimulation || parameter.simulation_number == nullptr) {
      continue;
    }
    if (const json* item = Find(*value, parameter.name)) {
      simulation.*parameter.simulation_number = ReadNumber(*item, Join(path, parameter.name));
    }
  }
  if (const json* item = Find(*value, "trigger_rule")) {
    simulation.trigger_rule = ReadChoice(*item, Join(path, "trigger_rule"), kTriggerRules);
  }
  if (const json* item = Find(*value, "observer_input")) {
    simulation.observer_input = ReadChoice(*item, Join(path, "observer_input"), kObserverInputs);
  }
  if (const json* item = Find(*value, "petm_b_signal")) {
    simulation.petm_b_signal = ReadChoice(*item, Join(path, "petm_b_signal"), kPetmBSignals);
  }
  if (const json* item = Find(*value, "initial_estimates")) {
    for (const auto& [entry, entry_path] :
         PerFollowerEntries(*item, Join(path, "initial_estimates"), follower_count)) {
      simulation.initial.push_back(ParseInitialEstimates(*entry, entry_path));
    }
  }
  return simulation;
}

TheoryOptions ParseTheory(const json* value) {
  const std::string path = "theory";
  TheoryOptions theory;
  if (value == nullptr) return theory;
  RequireObject(*value, path);
  CheckKeys(*value, path, NamesInScope(ParameterScope::kTheory));
  for (const Parameter& parameter : Parameters()) {
    if (parameter.scope != ParameterScope::kTheory) continue;
    const json* item = Find(*value, parameter.name);
    if (item == nullptr) continue;
    if (parameter.theory_number != nullptr) {
      theory.*parameter.theory_number = ReadNumber(*item, Join(path, parameter.name));
    } else if (parameter.theory_flag != nullptr) {
      theory.*parameter.theory_flag = ReadBool(*item, Join(path, parameter.name));
    }
  }
  return theory;
}

Problem ParseProblemStructure(const json& document) {
  if (!document.is_object()) {
    Fail("", std::string("a problem file must be a JSON object, got ") + document.type_name());
  }
  CheckKeys(document, "", kTopLevelKeys);
  Problem problem;
  problem.system = ParseSystem(Require(document, "", "system"), "system");
  problem.design = ParseDesign(Find(document, "design"), problem.system);
  problem.simulation =
      ParseSimulation(Find(document, "simulation"), problem.system.followers.size());
  problem.theory = ParseTheory(Find(document, "theory"));
  return problem;
}

// ---------------------------------------------------------------------------
// Writing

json MatrixToJson(const Eigen::MatrixXd& matrix) {
  json rows = json::array();
  for (Eigen::Index r = 0; r < matrix.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < matrix.cols(); ++c) row.push_back(matrix(r, c));
    rows.push_back(std::move(row));
  }
  return rows;
}

json VectorToJson(const Eigen::VectorXd& vector) {
  json entries = json::array();
  for (Eigen::Index k = 0; k < vector.size(); ++k) entries.push_back(vector(k));
  return entries;
}

json FollowerDesignToJson(const FollowerDesign& design) {
  json entry = json::object();
  for (const Parameter& parameter : Parameters()) {
    if (parameter.follower_number != nullptr) {
      entry[std::string(parameter.name)] = design.*parameter.follower_number;
    } else if (parameter.follower_matrix != nullptr) {
      entry[std::string(parameter.name)] = MatrixToJson(design.*parameter.follower_matrix);
    }
  }
  return entry;
}

// NaN / infinity have no JSON spelling: null says "not available".
json NumberOrNull(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

// ---------------------------------------------------------------------------
// Overrides

json& SectionForOverride(json& document, std::string_view name) {
  json& section = document[std::string(name)];
  if (section.is_null()) section = json::object();
  if (!section.is_object()) {
    Fail("--set", "cannot apply: '" + std::string(name) + "' in the problem file is not an object");
  }
  return section;
}

std::size_t FollowerCountForOverride(const json& document, const std::string& target) {
  const json* system = Find(document, "system");
  const json* followers =
      system != nullptr && system->is_object() ? Find(*system, "followers") : nullptr;
  if (followers == nullptr || !followers->is_array()) {
    Fail("--set", Quoted(target) + " needs system.followers (an array) to count the followers");
  }
  return followers->size();
}

// design.followers as an array of N objects (expanding the one-object form),
// so that one follower's entry can be changed.
json& FollowerEntriesForOverride(json& design, std::size_t follower_count) {
  json& followers = design["followers"];
  if (followers.is_null()) {
    followers = json::array();
    for (std::size_t i = 0; i < follower_count; ++i) followers.push_back(json::object());
  } else if (followers.is_object()) {
    const json shared = followers;
    followers = json::array();
    for (std::size_t i = 0; i < follower_count; ++i) followers.push_back(shared);
  } else if (!followers.is_array() || followers.size() != follower_count) {
    Fail("--set", "cannot apply: design.followers must be one object or an array of " +
                      std::to_string(follower_count) + " objects");
  }
  for (const json& entry : followers) {
    if (!entry.is_object()) Fail("--set", "cannot apply: design.followers has a non-object entry");
  }
  return followers;
}

// `sigma` or `sigma.3`: the name and the optional 1-based follower number.
std::pair<std::string, std::optional<std::size_t>> SplitTarget(const std::string& target) {
  const std::size_t dot = target.find('.');
  if (dot == std::string::npos) return {target, std::nullopt};
  const std::string suffix = target.substr(dot + 1);
  const bool digits_only =
      !suffix.empty() && suffix.size() <= 9 &&
      std::all_of(suffix.begin(), suffix.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (!digits_only) {
    Fail("--set", Quoted(target) + ": expected NAME or NAME.k with k a follower number");
  }
  return {target.substr(0, dot), static_cast<std::size_t>(std::stoul(suffix))};
}

std::string ParameterHint(const std::string& name) {
  const std::vector<std::string> close = ClosestNames(name);
  return close.empty() ? "" : " (did you mean " + JoinNames(close) + "?)";
}

// Validate names follower i's effective value ("design.followers[1].sigma").
// Point instead at where the file sets it: the entry itself, the one-object
// form ("design.followers.sigma") or the shared value ("design.sigma").
std::string PathInFile(const json& document, const std::string& path) {
  static const std::regex kPerFollowerPath(
      R"(^(design\.followers|simulation\.initial_estimates)\[(\d+)\]\.(\w+)$)");
  std::smatch match;
  if (!std::regex_match(path, match, kPerFollowerPath)) return path;
  const std::string section = match[1].str(), key = match[3].str();
  const std::size_t index = std::stoul(match[2].str());
  const bool in_design = section == "design.followers";
  const json* parent = Find(document, in_design ? "design" : "simulation");
  if (parent == nullptr || !parent->is_object()) return path;
  const json* entries = Find(*parent, in_design ? "followers" : "initial_estimates");
  if (entries != nullptr && entries->is_array() && index < entries->size() &&
      (*entries)[index].is_object() && Find((*entries)[index], key) != nullptr) {
    return path;
  }
  if (entries != nullptr && entries->is_object()) {
    if (Find(*entries, key) != nullptr || !in_design) return Join(section, key);
  }
  if (in_design && Find(*parent, key) != nullptr) return Join("design", key);
  return path;
}

// ---------------------------------------------------------------------------
// Reading files

// The whole of a regular file of at most kMaxJsonFileBytes. Opened without
// blocking and checked with fstat on the open descriptor: a FIFO would block
// the read for ever and /dev/zero would never end.
std::string ReadTextFile(const std::string& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const std::error_code open_error(errno, std::generic_category());
    throw InputError("", "cannot open " + Quoted(file) + ": " + open_error.message());
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat status {};
  if (::fstat(fd, &status) != 0) {
    const std::error_code stat_error(errno, std::generic_category());
    throw InputError("", "cannot read " + Quoted(file) + ": " + stat_error.message());
  }
  if (S_ISDIR(status.st_mode)) {
    throw InputError("", "cannot open " + Quoted(file) + ": Is a directory");
  }
  if (!S_ISREG(status.st_mode)) {
    const char* kind = S_ISFIFO(status.st_mode)   ? "a FIFO"
                       : S_ISCHR(status.st_mode)  ? "a character device"
                       : S_ISBLK(status.st_mode)  ? "a block device"
                       : S_ISSOCK(status.st_mode) ? "a socket"
                                                  : "not a regular file";
    throw InputError(
        "", "cannot read " + Quoted(file) + ": " + kind + " (a JSON file must be a regular file)");
  }
  const auto too_large = [&] {
    return InputError("", "cannot read " + Quoted(file) + ": larger than " +
                              std::to_string(kMaxJsonFileBytes >> 20) + " MiB");
  };
  if (static_cast<std::uintmax_t>(status.st_size) > kMaxJsonFileBytes) throw too_large();
  std::string text(static_cast<std::size_t>(status.st_size), '\0');
  std::size_t size = 0;
  // Until end of file, however the size changes meanwhile (one byte past
  // the cap proves it too large).
  for (;;) {
    if (size == text.size()) {
      if (text.size() > kMaxJsonFileBytes) throw too_large();
      text.resize(std::min<std::size_t>(kMaxJsonFileBytes + 1, 2 * text.size() + 4096));
    }
    const ssize_t got = ::read(fd, text.data() + size, text.size() - size);
    if (got < 0) {
      if (errno == EINTR) continue;
      const std::error_code read_error(errno, std::generic_category());
      throw InputError("", "cannot read " + Quoted(file) + ": " + read_error.message());
    }
    if (got == 0) break;
    size += static_cast<std::size_t>(got);
  }
  if (size > kMaxJsonFileBytes) throw too_large();
  text.resize(size);
  return text;
}

// Thrown by DuplicateKeyCheck (inside nlohmann's parser), turned into an
// InputError by ReadJsonFile.
struct DuplicateKey {
  std::string path;
};

// A parser callback that fails on the second occurrence of a key in one
// object, naming its path ("system.leader.S", "parameters[2].name"); nlohmann
// itself keeps the last value silently.
class DuplicateKeyCheck {
 public:
  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        stack_->push_back({false, 0, {}, {}});
        break;
      case json::parse_event_t::array_start:
        stack_->push_back({true, 0, {}, {}});
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        stack_->pop_back();
        Advance();
        break;
      case json::parse_event_t::key: {
        Frame& object = stack_->back();
        object.key = parsed.get<std::string>();
        if (!object.keys.insert(object.key).second) throw DuplicateKey{Path()};
        break;
      }
      case json::parse_event_t::value:
        Advance();
        break;
    }
    return true;
  }

 private:
  struct Frame {
    bool array;
    std::size_t index;           // arrays: of the element being read
    std::set<std::string> keys;  // objects: the keys so far
    std::string key;             // objects: of the member being read
  };
  // A value of an array is complete: the next one has the next index.
  void Advance() {
    if (!stack_->empty() && stack_->back().array) ++stack_->back().index;
  }
  std::string Path() const {
    std::string path;
    for (const Frame& frame : *stack_) {
      path = frame.array ? Indexed(path, frame.index) : Join(path, frame.key);
    }
    return path;
  }
  // Shared: nlohmann copies the callback.
  std::shared_ptr<std::vector<Frame>> stack_ = std::make_shared<std::vector<Frame>>();
};

}  // namespace

Problem ParseProblem(const nlohmann::json& document) {
  Problem problem;
  try {
    problem = ParseProblemStructure(document);
  } catch (const json::exception& error) {
    // The readers above check types first; this is a safety net so that no
    // nlohmann exception ever reaches the caller.
    throw InputError("", "malformed problem document: " + ExceptionDetail(error.what()));
  }
  const std::vector<ValidationIssue> issues = Validate(problem);
  if (!issues.empty()) {
    throw InputError(PathInFile(document, issues.front().path), issues.front().message);
  }
  return problem;
}

nlohmann::json ReadJsonFile(const std::string& file) {
  const std::string text = ReadTextFile(file);
  try {
    return json::parse(text, DuplicateKeyCheck());
  } catch (const json::parse_error& error) {
    // error.byte is the 1-based position of the last character read.
    FailInText(file, text, error.byte > 0 ? error.byte - 1 : 0, ExceptionDetail(error.what()));
  } catch (const json::out_of_range& error) {
    // "number overflow parsing '1e999'" carries no position: find the literal.
    const std::string detail = ExceptionDetail(error.what());
    const std::size_t open = detail.find('\'');
    const std::size_t close = detail.rfind('\'');
    if (open != std::string::npos && close > open + 1) {
      const std::size_t offset = text.find(detail.substr(open + 1, close - open - 1));
      if (offset != std::string::npos) FailInText(file, text, offset, detail);
    }
    throw InputError("", file + ": invalid JSON: " + detail);
  } catch (const DuplicateKey& error) {
    throw InputError(
        error.path, "duplicate key in " + file + " (JSON would keep only the last value silently)");
  } catch (const json::exception& error) {
    throw InputError("", file + ": invalid JSON: " + ExceptionDetail(error.what()));
  }
}

Problem LoadProblemFile(const std::string& file) { return ParseProblem(ReadJsonFile(file)); }

nlohmann::json ProblemToJson(const Problem& problem) {
  json document = json::object();

  json& system = document["system"];
  system["leader"] = {{"S", MatrixToJson(problem.system.leader.S)},
                      {"v0", VectorToJson(problem.system.leader.v0)}};
  json followers = json::array();
  for (const FollowerModel& f : problem.system.followers) {
    followers.push_back({{"A", MatrixToJson(f.A)},
                         {"B", MatrixToJson(f.B)},
                         {"C", MatrixToJson(f.C)},
                         {"D", MatrixToJson(f.D)},
                         {"E", MatrixToJson(f.E)},
                         {"F", MatrixToJson(f.F)},
                         {"Cm", MatrixToJson(f.Cm)},
                         {"Dm", MatrixToJson(f.Dm)},
                         {"Fm", MatrixToJson(f.Fm)},
                         {"x0", VectorToJson(f.x0)}});
  }
  system["followers"] = std::move(followers);
  json edges = json::array();
  for (const auto& [j, i] : problem.system.graph.edges) edges.push_back({j, i});
  system["graph"] = {{"leader_to", problem.system.graph.leader_to}, {"edges", std::move(edges)}};

  json& design = document["design"];
  design = json::object();
  for (const Parameter& parameter : Parameters()) {
    if (parameter.design_number != nullptr) {
      design[std::string(parameter.name)] = problem.design.*parameter.design_number;
    } else if (parameter.design_flag != nullptr) {
      design[std::string(parameter.name)] = problem.design.*parameter.design_flag;
    }
  }
  json follower_designs = json::array();
  for (const FollowerDesign& follower : problem.design.followers) {
    follower_designs.push_back(FollowerDesignToJson(follower));
  }
  design["followers"] = std::move(follower_designs);

  json& simulation = document["simulation"];
  simulation = json::object();
  for (const Parameter& parameter : Parameters()) {
    if (parameter.simulation_number != nullptr) {
      simulation[std::string(parameter.name)] = problem.simulation.*parameter.simulation_number;
    }
  }
  simulation["trigger_rule"] =
      std::string(ChoiceName(kTriggerRules, problem.simulation.trigger_rule));
  simulation["observer_input"] =
      std::string(ChoiceName(kObserverInputs, problem.simulation.observer_input));
  simulation["petm_b_signal"] =
      std::string(ChoiceName(kPetmBSignals, problem.simulation.petm_b_signal));
  // Omitted when empty (= all zero); an empty matrix inside an entry is
  // omitted too, so the round trip keeps "empty" as "empty".
  if (!problem.simulation.initial.empty()) {
    json initial = json::array();
    for (const InitialEstimates& estimates : problem.simulation.initial) {
      json entry = json::object();
      if (estimates.S_hat.size() != 0) entry["S_hat"] = MatrixToJson(estimates.S_hat);
      if (estimates.v_hat.size() != 0) entry["v_hat"] = VectorToJson(estimates.v_hat);
      if (estimates.X_hat.size() != 0) entry["X_hat"] = MatrixToJson(estimates.X_hat);
      if (estimates.U_hat.size() != 0) entry["U_hat"] = MatrixToJson(estimates.U_hat);
      if (estimates.x_hat.size() != 0) entry["x_hat"] = VectorToJson(estimates.x_hat);
      initial.push_back(std::move(entry));
    }
    simulation["initial_estimates"] = std::move(initial);
  }

  json& theory = document["theory"];
  theory = json::object();
  for (const Parameter& parameter : Parameters()) {
    if (parameter.theory_number != nullptr) {
      theory[std::string(parameter.name)] = problem.theory.*parameter.theory_number;
    } else if (parameter.theory_flag != nullptr) {
      theory[std::string(parameter.name)] = problem.theory.*parameter.theory_flag;
    }
  }
  return document;
}

void ApplyOverride(nlohmann::json& document, const std::string& assignment) {
  const std::size_t equals = assignment.find('=');
  if (equals == std::string::npos) {
    Fail("--set", "expected NAME=VALUE, got " + Quoted(assignment));
  }
  const std::string target = assignment.substr(0, equals);
  const std::string text = assignment.substr(equals + 1);
  if (target.empty()) Fail("--set", "missing parameter name in " + Quoted(assignment));
  if (text.empty()) Fail("--set", "missing value in " + Quoted(assignment));

  const auto [name, follower] = SplitTarget(target);
  const Parameter* parameter = FindParameter(name);
  if (parameter == nullptr) {
    Fail("--set", "unknown parameter " + Quoted(name) + ParameterHint(name));
  }

  // VALUE is JSON; a bare word (or, and, applied) is a string. The value's
  // type is checked when the document is parsed, with the field's path.
  json value = json::parse(text, nullptr, /*allow_exceptions=*/false);  // never throws
  if (value.is_discarded()) {
    if (parameter->kind != ParameterKind::kChoice) {
      Fail("--set", Quoted(assignment) + ": the value is not valid JSON");
    }
    value = text;
  }
  if (!document.is_object()) Fail("--set", "cannot apply: the problem document is not an object");

  const std::string key(name);
  if (parameter->scope != ParameterScope::kPerFollower) {
    if (follower) {
      Fail("--set", Quoted(name) + " is shared by all followers; " + Quoted(target) +
                        " cannot address one follower");
    }
    SectionForOverride(document, SectionName(parameter->scope))[key] = std::move(value);
    return;
  }

  if (!follower) {
    // The shared value applies only where no entry overrides it: drop the
    // entries' own values so the new one reaches every follower.
    json& design = SectionForOverride(document, "design");
    design[key] = std::move(value);
    if (json* entries = design.contains("followers") ? &design["followers"] : nullptr) {
      if (entries->is_object()) entries->erase(key);
      if (entries->is_array()) {
        for (json& entry : *entries) {
          if (entry.is_object()) entry.erase(key);
        }
      }
    }
    return;
  }
  const std::size_t follower_count = FollowerCountForOverride(document, target);
  if (*follower < 1 || *follower > follower_count) {
    Fail("--set", Quoted(target) + ": follower " + std::to_string(*follower) +
                      " does not exist (N = " + std::to_string(follower_count) + ")");
  }
  // Every check is done before the document is touched.
  json& design = SectionForOverride(document, "design");
  FollowerEntriesForOverride(design, follower_count)[*follower - 1][key] = std::move(value);
}

nlohmann::json ResultToJson(const Problem& problem, const SimulationResult& result) {
  const std::size_t follower_count = problem.system.followers.size();
  // Per-follower counts; a channel that is off (PETM-C without petm_c) is all zeros.
  const auto counts = [&](Channel channel) {
    std::vector<int> per_follower(follower_count, 0);
    if (channel == Channel::kC && !problem.design.petm_c) return per_follower;
    const std::vector<int>& recorded = result.channel(channel).counts;
    for (std::size_t i = 0; i < std::min(follower_count, recorded.size()); ++i) {
      per_follower[i] = recorded[i];
    }
    return per_follower;
  };
  const auto sum = [](const std::vector<int>& values) {
    long total = 0;
    for (int value : values) total += value;
    return total;
  };
  const auto min_inter_event = [&](Channel channel) {
    if (channel == Channel::kC && !problem.design.petm_c) return json(nullptr);
    return NumberOrNull(result.channel(channel).min_inter_event);
  };

  const std::vector<int> a = counts(Channel::kA), b = counts(Channel::kB), c = counts(Channel::kC);
  json out = json::object();
  out["status"] = SimulationStatusName(result.status);
  if (!result.message.empty()) out["message"] = result.message;
  out["events"] = {{"petm_a", a}, {"petm_b", b}, {"petm_c", c}};
  out["metrics"] = {
      {"events_a", sum(a)},
      {"events_b", sum(b)},
      {"events_c", sum(c)},
      {"events_total", sum(a) + sum(b) + sum(c)},
      {"messages", result.messages},
      {"convergence_time", NumberOrNull(result.convergence_time)},
      {"final_error", NumberOrNull(result.final_error)},
      {"max_error", NumberOrNull(result.max_error)},
      {"iae", NumberOrNull(result.iae)},
      {"ise", NumberOrNull(result.ise)},
      {"control_effort", NumberOrNull(result.control_effort)},
      {"min_inter_event_a", min_inter_event(Channel::kA)},
      {"min_inter_event_b", min_inter_event(Channel::kB)},
      {"min_inter_event_c", min_inter_event(Channel::kC)},
  };
  json warnings = json::array();
  for (const RoundOffWarning& warning : result.warnings) warnings.push_back(warning.Message());
  out["warnings"] = std::move(warnings);
  out["horizon"] = problem.simulation.horizon;
  out["end_time"] = NumberOrNull(result.end_time);
  out["tolerance"] = problem.simulation.convergence_tol;
  return out;
}

}  // namespace petune::io
