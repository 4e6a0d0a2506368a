// Every field of two problems compared, doubles by their bits and matrices
// with their shapes: the one field list shared by the io tests
// (testing::ExpectIdentical) and the problem-file fuzzer (its round trip).
// Free of gtest so that the fuzzer can use it.
#pragma once

#include <bit>
#include <cstdint>
#include <string>
#include <vector>

#include "petune/core/model.hpp"

namespace petune::io::testing {

inline bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// The fields in which a and b differ ("follower 2 A(0,1): 1 vs 2", ...);
// empty when they are identical.
inline std::vector<std::string> Differences(const Problem& a, const Problem& b) {
  std::vector<std::string> out;
  auto number = [&](double x, double y, const std::string& what) {
    if (!SameBits(x, y))
      out.push_back(what + ": " + std::to_string(x) + " vs " + std::to_string(y));
  };
  auto matrix = [&](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, const std::string& what) {
    if (x.rows() != y.rows() || x.cols() != y.cols()) {
      out.push_back(what + ": shape " + std::to_string(x.rows()) + "x" + std::to_string(x.cols()) +
                    " vs " + std::to_string(y.rows()) + "x" + std::to_string(y.cols()));
      return;
    }
    for (Eigen::Index r = 0; r < x.rows(); ++r)
      for (Eigen::Index c = 0; c < x.cols(); ++c)
        number(x(r, c), y(r, c), what + "(" + std::to_string(r) + "," + std::to_string(c) + ")");
  };
  auto equal = [&](bool same, const std::string& what) {
    if (!same) out.push_back(what + " differs");
  };

  matrix(a.system.leader.S, b.system.leader.S, "S");
  matrix(a.system.leader.v0, b.system.leader.v0, "v0");
  equal(a.system.followers.size() == b.system.followers.size(), "follower count");
  for (std::size_t i = 0; i < a.system.followers.size() && i < b.system.followers.size(); ++i) {
    const FollowerModel &x = a.system.followers[i], &y = b.system.followers[i];
    const std::string f = "follower " + std::to_string(i + 1) + " ";
    matrix(x.A, y.A, f + "A");
    matrix(x.B, y.B, f + "B");
    matrix(x.C, y.C, f + "C");
    matrix(x.D, y.D, f + "D");
    matrix(x.E, y.E, f + "E");
    matrix(x.F, y.F, f + "F");
    matrix(x.Cm, y.Cm, f + "Cm");
    matrix(x.Dm, y.Dm, f + "Dm");
    matrix(x.Fm, y.Fm, f + "Fm");
    matrix(x.x0, y.x0, f + "x0");
  }
  equal(a.system.graph.leader_to == b.system.graph.leader_to, "leader_to");
  equal(a.system.graph.edges == b.system.graph.edges, "edges");

  number(a.design.mu1, b.design.mu1, "mu1");
  number(a.design.mu2, b.design.mu2, "mu2");
  number(a.design.kappa, b.design.kappa, "kappa");
  number(a.design.T, b.design.T, "T");
  equal(a.design.petm_c == b.design.petm_c, "petm_c");
  equal(a.design.followers.size() == b.design.followers.size(), "design.followers count");
  for (std::size_t i = 0; i < a.design.followers.size() && i < b.design.followers.size(); ++i) {
    const FollowerDesign &x = a.design.followers[i], &y = b.design.followers[i];
    const std::string f = "design " + std::to_string(i + 1) + " ";
    matrix(x.K, y.K, f + "K");
    matrix(x.L, y.L, f + "L");
    number(x.sigma, y.sigma, f + "sigma");
    number(x.rho, y.rho, f + "rho");
    number(x.Ts, y.Ts, f + "Ts");
    number(x.iota_S, y.iota_S, f + "iota_S");
    number(x.gamma_S, y.gamma_S, f + "gamma_S");
    number(x.iota_v, y.iota_v, f + "iota_v");
    number(x.gamma_v, y.gamma_v, f + "gamma_v");
    number(x.iota_S_bar, y.iota_S_bar, f + "iota_S_bar");
    number(x.iota_v_bar, y.iota_v_bar, f + "iota_v_bar");
    number(x.iota_psi, y.iota_psi, f + "iota_psi");
    number(x.gamma_psi, y.gamma_psi, f + "gamma_psi");
    number(x.iota_psi_bar, y.iota_psi_bar, f + "iota_psi_bar");
    number(x.iota_omega, y.iota_omega, f + "iota_omega");
    number(x.gamma_omega, y.gamma_omega, f + "gamma_omega");
    number(x.iota_omega_bar, y.iota_omega_bar, f + "iota_omega_bar");
  }

  const SimulationOptions &s = a.simulation, &t = b.simulation;
  number(s.horizon, t.horizon, "horizon");
  equal(s.trigger_rule == t.trigger_rule, "trigger_rule");
  equal(s.observer_input == t.observer_input, "observer_input");
  equal(s.petm_b_signal == t.petm_b_signal, "petm_b_signal");
  number(s.max_step, t.max_step, "max_step");
  number(s.convergence_tol, t.convergence_tol, "convergence_tol");
  number(s.final_window, t.final_window, "final_window");
  number(s.step_limit, t.step_limit, "step_limit");
  number(s.memory_limit, t.memory_limit, "memory_limit");
  equal(s.initial.size() == t.initial.size(), "initial_estimates count");
  for (std::size_t i = 0; i < s.initial.size() && i < t.initial.size(); ++i) {
    const std::string f = "initial " + std::to_string(i + 1) + " ";
    matrix(s.initial[i].S_hat, t.initial[i].S_hat, f + "S_hat");
    matrix(s.initial[i].v_hat, t.initial[i].v_hat, f + "v_hat");
    matrix(s.initial[i].X_hat, t.initial[i].X_hat, f + "X_hat");
    matrix(s.initial[i].U_hat, t.initial[i].U_hat, f + "U_hat");
    matrix(s.initial[i].x_hat, t.initial[i].x_hat, f + "x_hat");
  }

  number(a.theory.epsilon, b.theory.epsilon, "epsilon");
  number(a.theory.zeta1, b.theory.zeta1, "zeta1");
  number(a.theory.zeta2, b.theory.zeta2, "zeta2");
  number(a.theory.zeta3, b.theory.zeta3, "zeta3");
  equal(a.theory.derive_zeta2 == b.theory.derive_zeta2, "derive_zeta2");
  return out;
}

}  // namespace petune::io::testing
