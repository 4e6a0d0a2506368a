// The problem file (docs/design.md §5) -> petune::Problem.
//
// Strict by design: unknown keys, wrong JSON types, ragged matrices and
// non-finite numbers are errors naming the JSON path, because a typo that
// silently fell back to a default would make a tuning run meaningless.
// Paths use 0-based array indices as in the JSON text ("system.followers[2]"
// is follower 3); `--set NAME.k` uses the 1-based follower number k.
//
// Defaults (model.hpp): design / simulation / theory values are the paper's
// (numbers that `petune check` certifies for the plant at hand). A
// follower's E, D, Dm, Fm default to zero matrices of the right size. K and
// L default to the paper's K = [-5 -5], L = [-5; -5] only on the paper's own
// plants (A, B, C_m of one of its followers): a gain fits a plant, not a
// size, so any other follower must give them (or a caller that computes them
// parses with ParseOptions::allow_missing_gains).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <regex>
#include <span>
#include <string_view>
#include <utility>

#include "petune/core/errors.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/io/parameters.hpp"
#include "petune/io/problem_io.hpp"
#include "problem_internal.hpp"

namespace petune::io {
namespace {

using namespace internal;  // NOLINT(google-build-using-namespace): this library's own helpers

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

const Problem& PaperProblem() {
  static const Problem paper = PaperExampleProblem();
  return paper;
}

// Whether `follower` is one of the paper's plants (Section 4: A, B and C_m of
// one of its four followers), the only plants its K and L were chosen for.
bool IsPaperPlant(const FollowerModel& follower) {
  const Problem& paper = PaperProblem();
  const auto same = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    return a.rows() == b.rows() && a.cols() == b.cols() && a == b;
  };
  return std::any_of(paper.system.followers.begin(), paper.system.followers.end(),
                     [&](const FollowerModel& plant) {
                       return same(follower.A, plant.A) && same(follower.B, plant.B) &&
                              same(follower.Cm, plant.Cm);
                     });
}

// The paper's K = [-5 -5] and L = [-5; -5] for a gain the file leaves out,
// only on the paper's own plants (A + B K and A + L C_m Hurwitz there); on
// any other plant the gain stays empty (0x0): missing, see MissingGains.
void DefaultGains(const FollowerModel& follower, FollowerDesign& design, bool has_K, bool has_L) {
  if (has_K && has_L) return;
  const bool paper_plant = IsPaperPlant(follower);
  if (!has_K) design.K = paper_plant ? PaperProblem().design.followers[0].K : Eigen::MatrixXd();
  if (!has_L) design.L = paper_plant ? PaperProblem().design.followers[0].L : Eigen::MatrixXd();
}

// `missing`: the paths of the gains the file leaves out and no default fills.
Design ParseDesign(const json* value, const System& system, std::vector<std::string>& missing) {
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
    DefaultGains(system.followers[i], follower, has_K, has_L);
    if (follower.K.size() == 0 && !has_K)
      missing.push_back(Join(Indexed("design.followers", i), "K"));
    if (follower.L.size() == 0 && !has_L)
      missing.push_back(Join(Indexed("design.followers", i), "L"));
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
    simulation.trigger_rule = ReadChoice<TriggerRule>(*item, Join(path, "trigger_rule"));
  }
  if (const json* item = Find(*value, "observer_input")) {
    simulation.observer_input = ReadChoice<ObserverInput>(*item, Join(path, "observer_input"));
  }
  if (const json* item = Find(*value, "petm_b_signal")) {
    simulation.petm_b_signal = ReadChoice<PetmBSignal>(*item, Join(path, "petm_b_signal"));
  }
  if (const json* item = Find(*value, "noise_distribution")) {
    simulation.noise_distribution =
        ReadChoice<NoiseDistribution>(*item, Join(path, "noise_distribution"));
  }
  if (const json* item = Find(*value, "delay_distribution")) {
    simulation.delay_distribution =
        ReadChoice<DelayDistribution>(*item, Join(path, "delay_distribution"));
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

Problem ParseProblemStructure(const json& document, std::vector<std::string>& missing_gains) {
  if (!document.is_object()) {
    Fail("", std::string("a problem file must be a JSON object, got ") + document.type_name());
  }
  CheckKeys(document, "", kTopLevelKeys);
  Problem problem;
  problem.system = ParseSystem(Require(document, "", "system"), "system");
  problem.design = ParseDesign(Find(document, "design"), problem.system, missing_gains);
  problem.simulation =
      ParseSimulation(Find(document, "simulation"), problem.system.followers.size());
  problem.theory = ParseTheory(Find(document, "theory"));
  return problem;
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

}  // namespace

Problem ParseProblem(const nlohmann::json& document) { return ParseProblem(document, {}); }

Problem ParseProblem(const nlohmann::json& document, const ParseOptions& options) {
  Problem problem;
  // A missing gain is empty (0x0); its shape issue is not Validate's to
  // report: RequireGains says what to give instead. (A gain the file gives
  // empty is Validate's.)
  std::vector<std::string> missing;
  try {
    problem = ParseProblemStructure(document, missing);
  } catch (const json::exception& error) {
    // The readers above check types first; this is a safety net so that no
    // nlohmann exception ever reaches the caller.
    throw InputError("", "malformed problem document: " + ExceptionDetail(error.what()));
  }
  for (const ValidationIssue& issue : Validate(problem)) {
    if (std::find(missing.begin(), missing.end(), issue.path) != missing.end()) continue;
    // The follower of the effective value, even when the file sets it as a
    // shared value ("design.K (follower 2): expected 2x3, got 1x2").
    FailForFollower(PathInFile(document, issue.path), FollowerOfPath(issue.path), issue.message);
  }
  if (!options.allow_missing_gains) RequireGains(problem);
  return problem;
}

void ThrowProblemError(const std::string& path, const std::string& message) { Fail(path, message); }

std::string MissingGain::Path() const {
  return "design.followers[" + std::to_string(follower) + "]." + (observer ? "L" : "K");
}

std::vector<MissingGain> MissingGains(const Problem& problem) {
  std::vector<MissingGain> missing;
  for (std::size_t i = 0; i < problem.design.followers.size(); ++i) {
    if (problem.design.followers[i].K.size() == 0) missing.push_back({i, false});
    if (problem.design.followers[i].L.size() == 0) missing.push_back({i, true});
  }
  return missing;
}

void RequireGains(const Problem& problem) {
  const std::vector<MissingGain> missing = MissingGains(problem);
  if (missing.empty()) return;
  const MissingGain& gain = missing.front();
  const FollowerModel& f = problem.system.followers.at(gain.follower);
  const std::string size = gain.observer ? std::to_string(f.n()) + "x" + std::to_string(f.ny())
                                         : std::to_string(f.m()) + "x" + std::to_string(f.n());
  const std::string message =
      gain.observer
          ? "required for this plant: the paper's L = [-5; -5] is the default only on the "
            "paper's plants (Section 4); give L (" +
                size +
                ", A + L Cm Hurwitz, eq:11), compute it with `petune design`, or free it in "
                "the tuning spec (L_poles, L_kalman or L)"
          : "required for this plant: the paper's K = [-5 -5] is the default only on the "
            "paper's plants (Section 4); give K (" +
                size +
                ", A + B K Hurwitz, eq:12-2), compute it with `petune design`, or free it in "
                "the tuning spec (K_poles, K_lqr or K)";
  Fail(gain.Path(), message);
}

}  // namespace petune::io
