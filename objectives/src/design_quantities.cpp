#include "petune/objectives/design_quantities.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace petune::objectives {
namespace {

double SpectralNorm(const Eigen::MatrixXd& M) {
  if (M.size() == 0) return 0.0;
  return Eigen::JacobiSVD<Eigen::MatrixXd>(M).singularValues()(0);
}

// max Re λ (abscissa) or max |λ| (radius) of a square matrix.
double Abscissa(const Eigen::MatrixXd& M) {
  return Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues().real().maxCoeff();
}
double Radius(const Eigen::MatrixXd& M) {
  return Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues().cwiseAbs().maxCoeff();
}

Eigen::MatrixXd ClosedLoopK(const Problem& p, int i) {  // A_i + B_i K_i (eq:12-2)
  return p.system.followers[i].A + p.system.followers[i].B * p.design.followers[i].K;
}
Eigen::MatrixXd ClosedLoopL(const Problem& p, int i) {  // A_i + L_i C_mi (eq:11)
  return p.system.followers[i].A + p.design.followers[i].L * p.system.followers[i].Cm;
}

constexpr std::array<DesignQuantityDefinition, 8> kTable{{
    {"T", "s", false, "PETM-A's period T (eq:26, bounded by T_max of eq:10-1)",
     [](const Problem& p, int) { return p.design.T; }},
    {"Ts", "s", true, "follower i's sensor period Ts_i (eq:26-1-1, bounded by eq:16-1)",
     [](const Problem& p, int i) { return p.design.followers[i].Ts; }},
    {"K_norm", "input/state", true, "||K_i||_2, the largest gain of the control law (eq:12-2)",
     [](const Problem& p, int i) { return SpectralNorm(p.design.followers[i].K); }},
    {"L_norm", "1/s", true, "||L_i||_2, the largest gain of the state observer (eq:11)",
     [](const Problem& p, int i) { return SpectralNorm(p.design.followers[i].L); }},
    {"K_abscissa", "1/s", true,
     "max Re eig(A_i + B_i K_i), the slowest controller pole (< 0: Hurwitz)",
     [](const Problem& p, int i) { return Abscissa(ClosedLoopK(p, i)); }},
    {"K_radius", "1/s", true, "max |eig(A_i + B_i K_i)|, the fastest controller pole",
     [](const Problem& p, int i) { return Radius(ClosedLoopK(p, i)); }},
    {"L_abscissa", "1/s", true, "max Re eig(A_i + L_i C_mi), the slowest observer pole",
     [](const Problem& p, int i) { return Abscissa(ClosedLoopL(p, i)); }},
    {"L_radius", "1/s", true, "max |eig(A_i + L_i C_mi)|, the fastest observer pole",
     [](const Problem& p, int i) { return Radius(ClosedLoopL(p, i)); }},
}};

}  // namespace

std::span<const DesignQuantityDefinition> DesignQuantityTable() { return kTable; }

std::vector<std::string> DesignQuantityNames() {
  std::vector<std::string> out;
  for (const DesignQuantityDefinition& d : kTable) out.emplace_back(d.name);
  return out;
}

DesignQuantityName ParseDesignQuantityName(const std::string& name, int followers) {
  const std::size_t dot = name.find('.');
  const std::string base = name.substr(0, dot);
  DesignQuantityName out;
  for (const DesignQuantityDefinition& d : kTable)
    if (d.name == base) out.definition = &d;
  if (out.definition == nullptr || dot == std::string::npos) return out;
  const std::string index = name.substr(dot + 1);
  const bool digits =
      !index.empty() && index.size() < 10 &&
      std::all_of(index.begin(), index.end(), [](char c) { return c >= '0' && c <= '9'; });
  const int i = digits ? std::stoi(index) : 0;
  if (!out.definition->per_follower || i < 1 || (followers >= 0 && i > followers)) return {};
  out.follower = i;
  return out;
}

double DesignQuantityValue(const DesignQuantityName& q, const Problem& problem, bool upper) {
  if (q.definition == nullptr) return std::numeric_limits<double>::quiet_NaN();
  if (!q.definition->per_follower) return q.definition->value(problem, 0);
  if (q.follower > 0) return q.definition->value(problem, q.follower - 1);
  double binding =
      upper ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  for (int i = 0; i < problem.system.N(); ++i) {
    const double v = q.definition->value(problem, i);
    binding = upper ? std::max(binding, v) : std::min(binding, v);
  }
  return binding;
}

std::string DesignQuantityKey(const std::string& name, const DesignQuantityName& q, bool upper) {
  if (q.definition == nullptr || !q.definition->per_follower || q.follower > 0) return name;
  return (upper ? "max(" : "min(") + name + ")";
}

}  // namespace petune::objectives
