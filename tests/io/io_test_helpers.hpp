// Helpers shared by the io tests: loading the bundled examples, asserting an
// InputError's path, comparing problems bit for bit.
#pragma once

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "petune/core/errors.hpp"
#include "petune/core/model.hpp"
#include "petune/io/problem_io.hpp"

namespace petune::io::testing {

inline std::string ExamplePath(const std::string& name) {
  return std::string(PETUNE_SOURCE_DIR) + "/examples/" + name + "/problem.json";
}

inline nlohmann::json LoadExampleJson(const std::string& name) {
  return ReadJsonFile(ExamplePath(name));
}

// Runs `action`, expects an InputError with exactly `path` whose what() is
// "path: ..." and contains `fragment`. Returns what() for further checks.
template <typename Action>
std::string ExpectInputError(Action&& action, const std::string& path,
                             const std::string& fragment = "") {
  try {
    action();
  } catch (const InputError& error) {
    EXPECT_EQ(error.path(), path) << error.what();
    const std::string what = error.what();
    if (!path.empty()) {
      EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
    }
    EXPECT_NE(what.find(fragment), std::string::npos) << "'" << fragment << "' not in: " << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "not one line: " << what;
    return what;
  } catch (const std::exception& error) {
    ADD_FAILURE() << "expected InputError at " << path << ", got other exception: " << error.what();
    return "";
  }
  ADD_FAILURE() << "expected InputError at " << path << ", nothing thrown";
  return "";
}

// Parses `document` expecting an InputError at `path`.
inline std::string ExpectParseError(const nlohmann::json& document, const std::string& path,
                                    const std::string& fragment = "") {
  return ExpectInputError([&] { (void)ParseProblem(document); }, path, fragment);
}

inline bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

inline void ExpectSameMatrix(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                             const std::string& what) {
  ASSERT_EQ(a.rows(), b.rows()) << what;
  ASSERT_EQ(a.cols(), b.cols()) << what;
  for (Eigen::Index r = 0; r < a.rows(); ++r) {
    for (Eigen::Index c = 0; c < a.cols(); ++c) {
      EXPECT_TRUE(SameBits(a(r, c), b(r, c)))
          << what << "(" << r << "," << c << "): " << a(r, c) << " vs " << b(r, c);
    }
  }
}

inline void ExpectSameNumber(double a, double b, const std::string& what) {
  EXPECT_TRUE(SameBits(a, b)) << what << ": " << a << " vs " << b;
}

// Every field of two problems, doubles compared by their bits.
inline void ExpectIdentical(const Problem& a, const Problem& b) {
  ExpectSameMatrix(a.system.leader.S, b.system.leader.S, "S");
  ExpectSameMatrix(a.system.leader.v0, b.system.leader.v0, "v0");
  ASSERT_EQ(a.system.followers.size(), b.system.followers.size());
  for (std::size_t i = 0; i < a.system.followers.size(); ++i) {
    const FollowerModel &x = a.system.followers[i], &y = b.system.followers[i];
    const std::string f = "follower " + std::to_string(i + 1) + " ";
    ExpectSameMatrix(x.A, y.A, f + "A");
    ExpectSameMatrix(x.B, y.B, f + "B");
    ExpectSameMatrix(x.C, y.C, f + "C");
    ExpectSameMatrix(x.D, y.D, f + "D");
    ExpectSameMatrix(x.E, y.E, f + "E");
    ExpectSameMatrix(x.F, y.F, f + "F");
    ExpectSameMatrix(x.Cm, y.Cm, f + "Cm");
    ExpectSameMatrix(x.Dm, y.Dm, f + "Dm");
    ExpectSameMatrix(x.Fm, y.Fm, f + "Fm");
    ExpectSameMatrix(x.x0, y.x0, f + "x0");
  }
  EXPECT_EQ(a.system.graph.leader_to, b.system.graph.leader_to);
  EXPECT_EQ(a.system.graph.edges, b.system.graph.edges);

  ExpectSameNumber(a.design.mu1, b.design.mu1, "mu1");
  ExpectSameNumber(a.design.mu2, b.design.mu2, "mu2");
  ExpectSameNumber(a.design.kappa, b.design.kappa, "kappa");
  ExpectSameNumber(a.design.T, b.design.T, "T");
  EXPECT_EQ(a.design.petm_c, b.design.petm_c);
  ASSERT_EQ(a.design.followers.size(), b.design.followers.size());
  for (std::size_t i = 0; i < a.design.followers.size(); ++i) {
    const FollowerDesign &x = a.design.followers[i], &y = b.design.followers[i];
    const std::string f = "design " + std::to_string(i + 1) + " ";
    ExpectSameMatrix(x.K, y.K, f + "K");
    ExpectSameMatrix(x.L, y.L, f + "L");
    ExpectSameNumber(x.sigma, y.sigma, f + "sigma");
    ExpectSameNumber(x.rho, y.rho, f + "rho");
    ExpectSameNumber(x.Ts, y.Ts, f + "Ts");
    ExpectSameNumber(x.iota_S, y.iota_S, f + "iota_S");
    ExpectSameNumber(x.gamma_S, y.gamma_S, f + "gamma_S");
    ExpectSameNumber(x.iota_v, y.iota_v, f + "iota_v");
    ExpectSameNumber(x.gamma_v, y.gamma_v, f + "gamma_v");
    ExpectSameNumber(x.iota_psi, y.iota_psi, f + "iota_psi");
    ExpectSameNumber(x.gamma_psi, y.gamma_psi, f + "gamma_psi");
    ExpectSameNumber(x.iota_psi_bar, y.iota_psi_bar, f + "iota_psi_bar");
    ExpectSameNumber(x.iota_omega, y.iota_omega, f + "iota_omega");
    ExpectSameNumber(x.gamma_omega, y.gamma_omega, f + "gamma_omega");
    ExpectSameNumber(x.iota_omega_bar, y.iota_omega_bar, f + "iota_omega_bar");
  }

  const SimulationOptions &s = a.simulation, &t = b.simulation;
  ExpectSameNumber(s.horizon, t.horizon, "horizon");
  EXPECT_EQ(s.trigger_rule, t.trigger_rule);
  EXPECT_EQ(s.observer_input, t.observer_input);
  EXPECT_EQ(s.petm_b_signal, t.petm_b_signal);
  ExpectSameNumber(s.max_step, t.max_step, "max_step");
  ExpectSameNumber(s.convergence_tol, t.convergence_tol, "convergence_tol");
  ExpectSameNumber(s.final_window, t.final_window, "final_window");
  ASSERT_EQ(s.initial.size(), t.initial.size());
  for (std::size_t i = 0; i < s.initial.size(); ++i) {
    const std::string f = "initial " + std::to_string(i + 1) + " ";
    ExpectSameMatrix(s.initial[i].S_hat, t.initial[i].S_hat, f + "S_hat");
    ExpectSameMatrix(s.initial[i].v_hat, t.initial[i].v_hat, f + "v_hat");
    ExpectSameMatrix(s.initial[i].X_hat, t.initial[i].X_hat, f + "X_hat");
    ExpectSameMatrix(s.initial[i].U_hat, t.initial[i].U_hat, f + "U_hat");
    ExpectSameMatrix(s.initial[i].x_hat, t.initial[i].x_hat, f + "x_hat");
  }

  ExpectSameNumber(a.theory.epsilon, b.theory.epsilon, "epsilon");
  ExpectSameNumber(a.theory.zeta1, b.theory.zeta1, "zeta1");
  ExpectSameNumber(a.theory.zeta2, b.theory.zeta2, "zeta2");
  ExpectSameNumber(a.theory.zeta3, b.theory.zeta3, "zeta3");
  EXPECT_EQ(a.theory.derive_zeta2, b.theory.derive_zeta2);
}

}  // namespace petune::io::testing
