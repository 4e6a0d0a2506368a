// petune::Validate: consistency of a Problem as input, before any simulation.
//
// Paths are in the problem file's terms (docs/design.md §5). Array indices in paths
// are 0-based, as in the JSON arrays ("system.followers[2]" is the third
// follower, follower 3 in the paper's numbering); follower numbers inside
// messages (graph edges, leader_to) are the 1-based numbers the file uses.
//
// The paper's assumptions (Hurwitz gains, spanning tree, stabilisability,
// solvable regulator equations) are not checked here: that is petune/theory.
// A follower the graph does not reach is therefore valid input.
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "petune/core/model.hpp"

namespace petune {
namespace {

std::string FormatNumber(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

std::string Indexed(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

// Collects issues; every check names the field it is about.
class Checker {
 public:
  void Add(std::string path, std::string message) {
    issues_.push_back({std::move(path), std::move(message)});
  }

  void Shape(const std::string& path, const Eigen::MatrixXd& matrix, Eigen::Index rows,
             Eigen::Index cols) {
    if (matrix.rows() != rows || matrix.cols() != cols) {
      Add(path, "expected " + std::to_string(rows) + "x" + std::to_string(cols) + ", got " +
                    std::to_string(matrix.rows()) + "x" + std::to_string(matrix.cols()));
      return;
    }
    Finite(path, matrix);
  }

  void Size(const std::string& path, const Eigen::VectorXd& vector, Eigen::Index size) {
    if (vector.size() != size) {
      Add(path,
          "expected " + std::to_string(size) + " entries, got " + std::to_string(vector.size()));
      return;
    }
    Finite(path, vector);
  }

  // A square matrix that also fixes a dimension (n from A, nv from S).
  void Square(const std::string& path, const Eigen::MatrixXd& matrix, const char* what) {
    if (matrix.rows() == 0) {
      Add(path, std::string("empty matrix (at least one ") + what + " is needed)");
    } else if (matrix.rows() != matrix.cols()) {
      Shape(path, matrix, matrix.rows(), matrix.rows());
    } else {
      Finite(path, matrix);
    }
  }

  void Finite(const std::string& path, const Eigen::MatrixXd& matrix) {
    for (Eigen::Index r = 0; r < matrix.rows(); ++r) {
      for (Eigen::Index c = 0; c < matrix.cols(); ++c) {
        if (!std::isfinite(matrix(r, c))) {
          Add(path, "entry (" + std::to_string(r) + ", " + std::to_string(c) +
                        ") is not a finite number");
          return;
        }
      }
    }
  }

  void Positive(const std::string& path, double value) {
    if (!std::isfinite(value)) {
      Add(path, "must be a finite number, got " + FormatNumber(value));
    } else if (!(value > 0.0)) {
      Add(path, "must be > 0, got " + FormatNumber(value));
    }
  }

  void NonNegative(const std::string& path, double value) {
    if (!std::isfinite(value)) {
      Add(path, "must be a finite number, got " + FormatNumber(value));
    } else if (value < 0.0) {
      Add(path, "must be >= 0, got " + FormatNumber(value));
    }
  }

  std::vector<ValidationIssue> Take() { return std::move(issues_); }

 private:
  std::vector<ValidationIssue> issues_;
};

void CheckLeader(const LeaderModel& leader, Checker& check) {
  check.Square("system.leader.S", leader.S, "leader state");
  check.Size("system.leader.v0", leader.v0, leader.S.rows());
}

void CheckFollower(const FollowerModel& f, Eigen::Index nv, const std::string& path,
                   Checker& check) {
  // Dimensions are read off A (n), B (m), C (ne) and Cm (ny); everything else
  // must agree with them.
  const Eigen::Index n = f.n(), m = f.m(), ne = f.ne(), ny = f.ny();
  check.Square(path + ".A", f.A, "state");
  if (f.B.cols() == 0) {
    check.Add(path + ".B", "no columns (at least one input is needed)");
  } else {
    check.Shape(path + ".B", f.B, n, m);
  }
  if (f.C.rows() == 0) {
    check.Add(path + ".C", "no rows (at least one regulated output is needed)");
  } else {
    check.Shape(path + ".C", f.C, ne, n);
  }
  if (f.Cm.rows() == 0) {
    check.Add(path + ".Cm", "no rows (at least one measurement is needed)");
  } else {
    check.Shape(path + ".Cm", f.Cm, ny, n);
  }
  check.Shape(path + ".D", f.D, ne, m);
  check.Shape(path + ".E", f.E, n, nv);
  check.Shape(path + ".F", f.F, ne, nv);
  check.Shape(path + ".Dm", f.Dm, ny, m);
  check.Shape(path + ".Fm", f.Fm, ny, nv);
  check.Size(path + ".x0", f.x0, n);
  if (f.A_plant.size() > 0) check.Shape(path + ".A_plant", f.A_plant, n, n);
  if (f.B_plant.size() > 0) check.Shape(path + ".B_plant", f.B_plant, n, m);
}

void CheckGraph(const Graph& graph, int follower_count, Checker& check) {
  const auto exists = [&](int follower) { return follower >= 1 && follower <= follower_count; };
  const auto missing = [&](int follower) {
    return "follower " + std::to_string(follower) +
           " does not exist (N = " + std::to_string(follower_count) + ")";
  };

  std::map<int, std::size_t> first_leader_entry;
  for (std::size_t k = 0; k < graph.leader_to.size(); ++k) {
    const int follower = graph.leader_to[k];
    const std::string path = Indexed("system.graph.leader_to", k);
    if (!exists(follower)) {
      check.Add(path, missing(follower));
    } else if (const auto [it, inserted] = first_leader_entry.emplace(follower, k); !inserted) {
      check.Add(path, "follower " + std::to_string(follower) + " already listed at leader_to[" +
                          std::to_string(it->second) + "]");
    }
  }

  std::map<std::pair<int, int>, std::size_t> first_edge;
  for (std::size_t k = 0; k < graph.edges.size(); ++k) {
    const auto [j, i] = graph.edges[k];
    const std::string path = Indexed("system.graph.edges", k);
    // Appended piece by piece: GCC 12 gives a false -Wrestrict on "[" + std::string.
    std::string pair = "[";
    pair += std::to_string(j) + ", " + std::to_string(i) + "]";
    if (!exists(j)) {
      check.Add(path, missing(j));
    } else if (!exists(i)) {
      check.Add(path, missing(i));
    } else if (i == j) {
      check.Add(path, "self-loop " + pair + " (a follower cannot receive from itself)");
    } else if (const auto [it, inserted] = first_edge.emplace(std::pair{j, i}, k); !inserted) {
      check.Add(path, "duplicate of edges[" + std::to_string(it->second) + "] " + pair);
    }
  }
}

void CheckFollowerDesign(const FollowerDesign& d, const FollowerModel& f, const std::string& path,
                         Checker& check) {
  check.Shape(path + ".K", d.K, f.m(), f.n());
  check.Shape(path + ".L", d.L, f.n(), f.ny());
  check.NonNegative(path + ".sigma", d.sigma);
  check.NonNegative(path + ".rho", d.rho);
  // ψ = σ Fm v̄ − ρ F v̄ − y_m (eq:12): F v̄ lives in e's space, so it can only
  // be subtracted from y_m when both have the same size.
  if (f.ne() != f.ny() && d.rho != 0.0 && std::isfinite(d.rho)) {
    check.Add(path + ".rho", "must be 0 when e and y_m differ in size (ne = " +
                                 std::to_string(f.ne()) + ", ny = " + std::to_string(f.ny()) +
                                 "): psi subtracts rho F v_bar from y_m (eq:12)");
  }
  check.Positive(path + ".Ts", d.Ts);
  // The paper asks for positive decay rates; 0 (a constant threshold) is
  // allowed as input, a negative one (a growing threshold) is not.
  check.NonNegative(path + ".iota_S", d.iota_S);
  check.NonNegative(path + ".gamma_S", d.gamma_S);
  check.NonNegative(path + ".iota_v", d.iota_v);
  check.NonNegative(path + ".gamma_v", d.gamma_v);
  check.NonNegative(path + ".iota_S_bar", d.iota_S_bar);
  check.NonNegative(path + ".iota_v_bar", d.iota_v_bar);
  check.NonNegative(path + ".iota_psi", d.iota_psi);
  check.NonNegative(path + ".gamma_psi", d.gamma_psi);
  check.NonNegative(path + ".iota_psi_bar", d.iota_psi_bar);
  check.NonNegative(path + ".iota_omega", d.iota_omega);
  check.NonNegative(path + ".gamma_omega", d.gamma_omega);
  check.NonNegative(path + ".iota_omega_bar", d.iota_omega_bar);
}

void CheckDesign(const Problem& problem, Checker& check) {
  const Design& design = problem.design;
  check.Positive("design.mu1", design.mu1);
  check.Positive("design.mu2", design.mu2);
  check.Positive("design.kappa", design.kappa);
  check.Positive("design.T", design.T);

  const auto& followers = problem.system.followers;
  if (design.followers.size() != followers.size()) {
    check.Add("design.followers", "expected " + std::to_string(followers.size()) +
                                      " entries (one per follower), got " +
                                      std::to_string(design.followers.size()));
  }
  const std::size_t common = std::min(design.followers.size(), followers.size());
  for (std::size_t i = 0; i < common; ++i) {
    CheckFollowerDesign(design.followers[i], followers[i], Indexed("design.followers", i), check);
  }
}

void CheckInitialEstimates(const InitialEstimates& estimates, const FollowerModel& f,
                           Eigen::Index nv, const std::string& path, Checker& check) {
  // An empty matrix means "start at zero".
  if (estimates.S_hat.size() != 0) check.Shape(path + ".S_hat", estimates.S_hat, nv, nv);
  if (estimates.v_hat.size() != 0) check.Size(path + ".v_hat", estimates.v_hat, nv);
  if (estimates.X_hat.size() != 0) check.Shape(path + ".X_hat", estimates.X_hat, f.n(), nv);
  if (estimates.U_hat.size() != 0) check.Shape(path + ".U_hat", estimates.U_hat, f.m(), nv);
  if (estimates.x_hat.size() != 0) check.Size(path + ".x_hat", estimates.x_hat, f.n());
}

void CheckSimulation(const Problem& problem, Checker& check) {
  const SimulationOptions& simulation = problem.simulation;
  check.Positive("simulation.horizon", simulation.horizon);
  check.Positive("simulation.max_step", simulation.max_step);
  check.Positive("simulation.convergence_tol", simulation.convergence_tol);
  check.NonNegative("simulation.final_window", simulation.final_window);
  if (!(simulation.step_limit >= 1.0)) {
    check.Add("simulation.step_limit",
              "must be >= 1 (RK4 steps per run), got " + FormatNumber(simulation.step_limit));
  }
  if (!(simulation.memory_limit >= 1.0)) {
    check.Add("simulation.memory_limit",
              "must be >= 1 (bytes per run), got " + FormatNumber(simulation.memory_limit));
  }
  check.NonNegative("simulation.measurement_noise", simulation.measurement_noise);
  for (const auto& [name, p] : {std::pair{"simulation.loss_a", simulation.loss_a},
                                std::pair{"simulation.loss_b", simulation.loss_b},
                                std::pair{"simulation.loss_c", simulation.loss_c}}) {
    if (!(p >= 0.0 && p < 1.0))
      check.Add(name, "must be a probability in [0, 1), got " + FormatNumber(p));
  }
  check.NonNegative("simulation.delay_a", simulation.delay_a);
  check.NonNegative("simulation.delay_b", simulation.delay_b);
  check.NonNegative("simulation.delay_c", simulation.delay_c);
  for (const auto& [name, seed] : {std::pair{"simulation.noise_seed", simulation.noise_seed},
                                   std::pair{"simulation.loss_seed", simulation.loss_seed},
                                   std::pair{"simulation.delay_seed", simulation.delay_seed}}) {
    if (!(seed >= 0.0 && seed <= 9007199254740992.0 && seed == std::floor(seed)))
      check.Add(name, "must be an integer in [0, 2^53], got " + FormatNumber(seed));
  }

  if (simulation.initial.empty()) return;
  const auto& followers = problem.system.followers;
  if (simulation.initial.size() != followers.size()) {
    check.Add("simulation.initial_estimates", "expected " + std::to_string(followers.size()) +
                                                  " entries (one per follower), got " +
                                                  std::to_string(simulation.initial.size()));
    return;
  }
  for (std::size_t i = 0; i < followers.size(); ++i) {
    CheckInitialEstimates(simulation.initial[i], followers[i], problem.system.nv(),
                          Indexed("simulation.initial_estimates", i), check);
  }
}

void CheckTheory(const TheoryOptions& theory, Checker& check) {
  check.Positive("theory.epsilon", theory.epsilon);
  check.Positive("theory.zeta1", theory.zeta1);
  check.NonNegative("theory.zeta2", theory.zeta2);
  check.Positive("theory.zeta3", theory.zeta3);
}

}  // namespace

std::vector<ValidationIssue> Validate(const Problem& problem) {
  Checker check;
  const System& system = problem.system;
  CheckLeader(system.leader, check);
  if (system.followers.empty()) {
    check.Add("system.followers", "at least one follower is required");
  }
  for (std::size_t i = 0; i < system.followers.size(); ++i) {
    CheckFollower(system.followers[i], system.nv(), Indexed("system.followers", i), check);
  }
  CheckGraph(system.graph, system.N(), check);
  CheckDesign(problem, check);
  CheckSimulation(problem, check);
  CheckTheory(problem.theory, check);
  return check.Take();
}

}  // namespace petune
