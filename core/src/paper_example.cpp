#include "petune/core/paper_example.hpp"

namespace petune {

Problem PaperExampleProblem() {
  Problem p;
  p.system.leader.S = (Eigen::MatrixXd(2, 2) << 0, 1, -1, 0).finished();
  p.system.leader.v0 = (Eigen::VectorXd(2) << 0.9, -0.5).finished();
  // δ = (−0.3, −0.4, −0.5, −0.4): the paper prints "δ_{i3}" twice, a typo.
  const double delta[4] = {-0.3, -0.4, -0.5, -0.4};
  const double x0[4][2] = {{0.2, 0.3}, {0.1, 0.3}, {0.5, 0.6}, {0.8, 0.8}};
  for (int i = 0; i < 4; ++i) {
    FollowerModel f;
    f.A = (Eigen::MatrixXd(2, 2) << 0, 1, 0, delta[i]).finished();
    f.B = (Eigen::MatrixXd(2, 1) << 0, 1).finished();
    f.C = (Eigen::MatrixXd(1, 2) << 1, 0).finished();
    f.D = Eigen::MatrixXd::Zero(1, 1);
    f.E = Eigen::MatrixXd::Zero(2, 2);
    f.F = (Eigen::MatrixXd(1, 2) << -1, 0).finished();
    f.Cm = f.C;
    f.Dm = Eigen::MatrixXd::Zero(1, 1);
    f.Fm = Eigen::MatrixXd::Zero(1, 2);
    f.x0 = (Eigen::VectorXd(2) << x0[i][0], x0[i][1]).finished();
    p.system.followers.push_back(f);

    FollowerDesign d;
    d.K = (Eigen::MatrixXd(1, 2) << -5, -5).finished();
    d.L = (Eigen::MatrixXd(2, 1) << -5, -5).finished();
    p.design.followers.push_back(d);
  }
  // Table 1's pairs: leader→1, 1→2, 1→3, 2→4, 3→4 (the graph figure is missing).
  p.system.graph.leader_to = {1};
  p.system.graph.edges = {{1, 2}, {1, 3}, {2, 4}, {3, 4}};
  return p;
}

}  // namespace petune
