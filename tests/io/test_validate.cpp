// petune::Validate on Problems built in code (the parser tests cover the
// paths as the file names them).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "petune/core/model.hpp"
#include "petune/core/paper_example.hpp"

namespace petune {
namespace {

bool HasIssue(const std::vector<ValidationIssue>& issues, const std::string& path,
              const std::string& fragment) {
  for (const ValidationIssue& issue : issues) {
    if (issue.path == path && issue.message.find(fragment) != std::string::npos) return true;
  }
  return false;
}

std::string Describe(const std::vector<ValidationIssue>& issues) {
  std::string text;
  for (const ValidationIssue& issue : issues) text += issue.path + ": " + issue.message + "\n";
  return text;
}

TEST(Validate, PaperExampleIsValid) {
  const std::vector<ValidationIssue> issues = Validate(PaperExampleProblem());
  EXPECT_TRUE(issues.empty()) << Describe(issues);
}

TEST(Validate, ReportsEveryIssue) {
  Problem problem = PaperExampleProblem();
  problem.system.leader.S.resize(2, 3);
  problem.system.leader.S.setZero();
  problem.system.followers[1].Fm = Eigen::MatrixXd::Zero(2, 2);
  problem.system.followers[3].x0(1) = std::numeric_limits<double>::quiet_NaN();
  problem.design.mu2 = -1;
  problem.design.followers[2].K = Eigen::MatrixXd::Zero(2, 2);
  problem.design.followers[0].iota_psi = -0.5;
  problem.simulation.final_window = -1;
  problem.simulation.convergence_tol = 0;
  problem.theory.epsilon = 0;
  problem.theory.zeta2 = -1;
  const std::vector<ValidationIssue> issues = Validate(problem);
  const std::string all = Describe(issues);
  EXPECT_TRUE(HasIssue(issues, "system.leader.S", "expected 2x2, got 2x3")) << all;
  EXPECT_TRUE(HasIssue(issues, "system.followers[1].Fm", "expected 1x2, got 2x2")) << all;
  EXPECT_TRUE(HasIssue(issues, "system.followers[3].x0", "not a finite number")) << all;
  EXPECT_TRUE(HasIssue(issues, "design.mu2", "must be > 0")) << all;
  EXPECT_TRUE(HasIssue(issues, "design.followers[2].K", "expected 1x2, got 2x2")) << all;
  EXPECT_TRUE(HasIssue(issues, "design.followers[0].iota_psi", "must be >= 0")) << all;
  EXPECT_TRUE(HasIssue(issues, "simulation.final_window", "must be >= 0")) << all;
  EXPECT_TRUE(HasIssue(issues, "simulation.convergence_tol", "must be > 0")) << all;
  EXPECT_TRUE(HasIssue(issues, "theory.epsilon", "must be > 0")) << all;
  EXPECT_TRUE(HasIssue(issues, "theory.zeta2", "must be >= 0")) << all;
  EXPECT_EQ(issues.size(), 10u) << all;
}

TEST(Validate, EmptyDimensions) {
  Problem problem = PaperExampleProblem();
  problem.system.followers[0].B.resize(2, 0);
  problem.system.followers[1].Cm.resize(0, 2);
  const std::vector<ValidationIssue> issues = Validate(problem);
  EXPECT_TRUE(HasIssue(issues, "system.followers[0].B", "at least one input")) << Describe(issues);
  EXPECT_TRUE(HasIssue(issues, "system.followers[1].Cm", "at least one measurement"))
      << Describe(issues);

  Problem no_followers = PaperExampleProblem();
  no_followers.system.followers.clear();
  no_followers.system.graph = {};
  EXPECT_TRUE(HasIssue(Validate(no_followers), "system.followers", "at least one follower"));
}

TEST(Validate, DesignAndInitialEstimatesCounts) {
  Problem problem = PaperExampleProblem();
  problem.design.followers.pop_back();
  problem.simulation.initial.resize(2);
  const std::vector<ValidationIssue> issues = Validate(problem);
  EXPECT_TRUE(HasIssue(issues, "design.followers", "expected 4 entries (one per follower), got 3"))
      << Describe(issues);
  EXPECT_TRUE(HasIssue(issues, "simulation.initial_estimates", "expected 4 entries"))
      << Describe(issues);
}

TEST(Validate, InitialEstimateShapes) {
  Problem problem = PaperExampleProblem();
  problem.simulation.initial.resize(4);  // all empty: zero, valid
  EXPECT_TRUE(Validate(problem).empty());
  problem.simulation.initial[1].U_hat = Eigen::MatrixXd::Zero(2, 2);
  problem.simulation.initial[2].S_hat = Eigen::MatrixXd::Zero(2, 1);
  problem.simulation.initial[3].x_hat = Eigen::VectorXd::Zero(3);
  const std::vector<ValidationIssue> issues = Validate(problem);
  EXPECT_TRUE(HasIssue(issues, "simulation.initial_estimates[1].U_hat", "expected 1x2, got 2x2"));
  EXPECT_TRUE(HasIssue(issues, "simulation.initial_estimates[2].S_hat", "expected 2x2, got 2x1"));
  EXPECT_TRUE(HasIssue(issues, "simulation.initial_estimates[3].x_hat", "expected 2 entries"));
  EXPECT_EQ(issues.size(), 3u) << Describe(issues);
}

TEST(Validate, RhoWithDifferentErrorAndMeasurementSizes) {
  Problem problem = PaperExampleProblem();
  FollowerModel& f = problem.system.followers[1];
  f.Cm = Eigen::MatrixXd::Identity(2, 2);  // ny = 2, ne = 1
  f.Dm = Eigen::MatrixXd::Zero(2, 1);
  f.Fm = Eigen::MatrixXd::Zero(2, 2);
  problem.design.followers[1].L = Eigen::MatrixXd::Constant(2, 2, -1);
  EXPECT_TRUE(HasIssue(Validate(problem), "design.followers[1].rho", "must be 0"));
  problem.design.followers[1].rho = 0;
  problem.design.followers[1].sigma = 2;  // sigma is fine: Fm v lives in y_m's space
  EXPECT_TRUE(Validate(problem).empty()) << Describe(Validate(problem));
}

TEST(Validate, GraphIssues) {
  Problem problem = PaperExampleProblem();
  problem.system.graph.leader_to = {1, 5, 1};
  problem.system.graph.edges = {{1, 2}, {2, 2}, {1, 2}, {0, 3}, {3, 7}};
  const std::vector<ValidationIssue> issues = Validate(problem);
  const std::string all = Describe(issues);
  EXPECT_TRUE(HasIssue(issues, "system.graph.leader_to[1]", "follower 5 does not exist (N = 4)"))
      << all;
  EXPECT_TRUE(HasIssue(issues, "system.graph.leader_to[2]", "already listed at leader_to[0]"))
      << all;
  EXPECT_TRUE(HasIssue(issues, "system.graph.edges[1]", "self-loop [2, 2]")) << all;
  EXPECT_TRUE(HasIssue(issues, "system.graph.edges[2]", "duplicate of edges[0] [1, 2]")) << all;
  EXPECT_TRUE(HasIssue(issues, "system.graph.edges[3]", "follower 0 does not exist")) << all;
  EXPECT_TRUE(HasIssue(issues, "system.graph.edges[4]", "follower 7 does not exist")) << all;
  EXPECT_EQ(issues.size(), 6u) << all;
}

// Not Validate's business: a follower nobody reaches, a non-Hurwitz gain.
TEST(Validate, PapersAssumptionsAreNotChecked) {
  Problem problem = PaperExampleProblem();
  problem.system.graph.edges = {{1, 2}};
  problem.design.followers[0].K = (Eigen::MatrixXd(1, 2) << 5, 5).finished();
  EXPECT_TRUE(Validate(problem).empty());
}

}  // namespace
}  // namespace petune
