// petune::Problem -> a complete problem file (every value explicit), which
// ParseProblem maps back to an identical Problem.
#include <string>
#include <utility>

#include "petune/io/parameters.hpp"
#include "petune/io/problem_io.hpp"
#include "problem_internal.hpp"

namespace petune::io {
namespace {

using namespace internal;  // NOLINT(google-build-using-namespace): this library's own helpers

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

}  // namespace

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
  simulation["trigger_rule"] = std::string(ToString(problem.simulation.trigger_rule));
  simulation["observer_input"] = std::string(ToString(problem.simulation.observer_input));
  simulation["petm_b_signal"] = std::string(ToString(problem.simulation.petm_b_signal));
  simulation["noise_distribution"] = std::string(ToString(problem.simulation.noise_distribution));
  simulation["delay_distribution"] = std::string(ToString(problem.simulation.delay_distribution));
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

}  // namespace petune::io
