// Helpers shared by the theory sources (not installed).
#pragma once

#include <Eigen/Core>
#include <complex>
#include <string>
#include <vector>

#include "petune/core/model.hpp"
#include "petune/theory/theory.hpp"

namespace petune::theory::internal {

// Short number for messages: %.6g, "inf", "nan".
std::string Fmt(double x);
std::string Fmt(std::complex<double> z);
// "1, 3 and 4".
std::string JoinFollowers(const std::vector<int>& followers);
// "follower 3: " (follower ≥ 1) or "" (global).
std::string Who(int follower);

// 1 − value/limit for a bound check; NaN when the limit is not a positive number.
double Margin(double value, double limit);

// Sizes and constants the theory relies on; throws InputError naming the
// field (JSON path, followers 0-based as in the file, e.g.
// "system.followers[1].B").
void ValidateForTheory(const Problem& problem);

// A ⊗ B.
Eigen::MatrixXd Kron(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);

bool AllRequiredPassed(const std::vector<Check>& checks);

}  // namespace petune::theory::internal
