#include "petune/core/model.hpp"

namespace petune {

Eigen::MatrixXd AdjacencyMatrix(const System& system) {
  const int n = system.N();
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(n, n);
  for (const auto& [j, i] : system.graph.edges) {
    if (i >= 1 && i <= n && j >= 1 && j <= n) W(i - 1, j - 1) = 1.0;
  }
  return W;
}

Eigen::VectorXd LeaderAdjacency(const System& system) {
  const int n = system.N();
  Eigen::VectorXd a0 = Eigen::VectorXd::Zero(n);
  for (int i : system.graph.leader_to) {
    if (i >= 1 && i <= n) a0(i - 1) = 1.0;
  }
  return a0;
}

Eigen::MatrixXd HMatrix(const System& system) {
  const Eigen::MatrixXd W = AdjacencyMatrix(system);
  Eigen::MatrixXd H = -W;
  H.diagonal() += W.rowwise().sum() + LeaderAdjacency(system);
  return H;
}

}  // namespace petune
