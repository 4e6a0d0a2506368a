// Work limits and step diagnostics of a simulation: the RK4 steps a problem
// needs (checked against simulation.step_limit before a run), the fastest
// mode of the closed loop and the divergence hint built from it.
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "petune/core/internal/eigen_solvers.hpp"
#include "petune/core/errors.hpp"
#include "simulator/simulator_impl.hpp"

namespace petune {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

static_assert(sizeof(Index) == sizeof(std::int64_t));  // StepsPerInterval counts steps


// x rounded down to two significant digits (a suggested setting that is on
// the safe side of the bound it comes from).
double FloorTwoDigits(double x) {
  const double scale = std::pow(10.0, std::floor(std::log10(x)) - 1.0);
  const double floored = std::floor(x / scale) * scale;
  return floored > 0 ? floored : x;
}

}  // namespace

// A count for a message: exact below a million, else 3 digits ("1.5e+301");
// an overflowed ratio is "more than 1.8e+308".
std::string FormatWorkCount(double count) {
  std::ostringstream os;
  os << std::setprecision(3);
  if (count < 1e6) {
    os << static_cast<long long>(count);
  } else if (std::isfinite(count)) {
    os << count;
  } else {
    os << "more than " << std::numeric_limits<double>::max();
  }
  return os.str();
}

namespace internal {

// The divergence hint: "" unless the step h is outside RK4's stability
// region for the fastest mode (then, likely, the step and not the design
// diverged).
std::string StepHint(const Problem& problem, double h) {
  const FastestMode mode = FindFastestMode(problem);
  if (!std::isfinite(mode.rate) || !(h * mode.rate > kRK4StableRadius)) return "";
  const double suggestion = FloorTwoDigits(kRK4SafeRadius / mode.rate);
  std::ostringstream os;
  os << std::setprecision(3) << "; the RK4 step " << h
     << " s is too large for the fastest mode (|lambda| = " << mode.rate << " 1/s, " << mode.source
     << "; RK4 needs h |lambda| < " << kRK4StableRadius << ", here " << h * mode.rate
     << "): set max_step <= " << std::setprecision(2) << suggestion
     << " s (--set max_step=" << suggestion << ")";
  return os.str();
}

}  // namespace internal

std::int64_t StepsPerInterval(double dt, double max_step) {
  const double q = dt / max_step - 1e-9;
  // The common case without std::ceil (a libm call on x86-64's baseline):
  // one step when the interval is at most max_step.
  if (q <= 1.0) return 1;
  const double steps = std::ceil(q);
  if (!(steps >= 1.0)) return 1;
  // 2^63, the first double that does not convert (a NaN does not either).
  constexpr double kTooMany = 9223372036854775808.0;
  if (!(steps < kTooMany)) return std::numeric_limits<std::int64_t>::max();
  return static_cast<std::int64_t>(steps);
}

SimulationWork EstimateWork(const Problem& problem) {
  double finest = problem.design.T;
  for (const FollowerDesign& follower : problem.design.followers) {
    finest = std::min(finest, follower.Ts);
  }
  const double horizon = problem.simulation.horizon;
  SimulationWork work;
  work.sampling_instants = std::floor(horizon / finest + 1e-9);
  // As a double (StepsPerInterval would saturate at 2^63): the message
  // reports the true count.
  work.rk4_steps =
      std::max(work.sampling_instants, std::ceil(horizon / problem.simulation.max_step - 1e-9));
  return work;
}

void CheckWorkLimit(const Problem& problem) {
  const SimulationWork work = EstimateWork(problem);
  const double limit = problem.simulation.step_limit;
  if (!(work.rk4_steps > limit)) return;
  // The settings that fix the step count: the periods and max_step.
  struct Setting {
    double value;
    std::string path, name;
  };
  std::vector<Setting> settings{{problem.design.T, "design.T", "T"}};
  for (std::size_t i = 0; i < problem.design.followers.size(); ++i) {
    settings.push_back({problem.design.followers[i].Ts,
                        "design.followers[" + std::to_string(i) + "].Ts",
                        "Ts." + std::to_string(i + 1)});
  }
  settings.push_back({problem.simulation.max_step, "simulation.max_step", "max_step"});
  const auto by_value = [](const Setting& a, const Setting& b) { return a.value < b.value; };
  const Setting& finest = *std::min_element(settings.begin(), settings.end(), by_value);
  const Setting& coarsest = *std::max_element(settings.begin(), settings.end(), by_value);
  const double horizon = problem.simulation.horizon;
  const bool steps_only = finest.name == "max_step";
  std::ostringstream os;
  os << std::setprecision(3) << "the run needs " << FormatWorkCount(work.rk4_steps)
     << (steps_only ? " RK4 steps" : " sampling instants and as many RK4 steps") << " (horizon "
     << horizon << " s / " << finest.name << " " << finest.value
     << " s), more than simulation.step_limit = " << FormatWorkCount(limit) << "; ";
  std::string path;
  // Too many steps even on the coarsest grid: the horizon is what is too long.
  if (horizon / coarsest.value > limit) {
    path = "simulation.horizon";
    os << "shorten the horizon";
  } else {
    path = finest.path;
    os << "use a larger " << finest.name << " or a shorter horizon";
  }
  os << ", or raise the limit (--set step_limit=N)";
  throw WorkLimitError(path, os.str());
}

FastestMode FindFastestMode(const Problem& problem) {
  FastestMode fastest;
  const auto consider = [&](const MatrixXd& matrix, std::string source) {
    if (matrix.size() == 0 || !matrix.allFinite()) return;
    const double rate =
        Eigen::EigenSolver<MatrixXd>(matrix, false).eigenvalues().cwiseAbs().maxCoeff();
    if (rate > fastest.rate) fastest = {rate, std::move(source)};
  };
  const System& system = problem.system;
  const MatrixXd& S = system.leader.S;
  consider(S, "the leader's S");
  const Index nv = S.rows();
  const bool x_hat_sees_omega =
      !problem.design.petm_c || problem.simulation.observer_input == ObserverInput::kOmega;
  for (std::size_t i = 0; i < system.followers.size() && i < problem.design.followers.size(); ++i) {
    const FollowerModel& f = system.followers[i];
    const std::string follower = " of follower " + std::to_string(i + 1);
    consider(f.A, "A" + follower);
    if (x_hat_sees_omega) consider(f.A + f.B * problem.design.followers[i].K, "A + B K" + follower);
    // Ξ = Sᵀ ⊗ J − I ⊗ M (eq:5 as χ̂' = −κ Ξᵀ (Ξ χ̂ − vec W)), M = [A B; C D].
    const Index rows = f.n() + f.ne(), cols = f.n() + f.m();
    MatrixXd M(rows, cols);
    M << f.A, f.B, f.C, f.D;
    MatrixXd J = MatrixXd::Zero(rows, cols);
    J.topLeftCorner(f.n(), f.n()).setIdentity();
    MatrixXd Xi = MatrixXd::Zero(rows * nv, cols * nv);
    for (Index a = 0; a < nv; ++a) {
      for (Index b = 0; b < nv; ++b) Xi.block(a * rows, b * cols, rows, cols) = S(b, a) * J;
      Xi.block(a * rows, a * cols, rows, cols) -= M;
    }
    if (!Xi.allFinite()) continue;
    const double sigma = Eigen::JacobiSVD<MatrixXd>(Xi).singularValues()(0);
    const double rate = problem.design.kappa * sigma * sigma;
    if (rate > fastest.rate) {
      fastest = {rate, "the regulator-solution estimator (kappa sigma_max(Xi)^2)" + follower};
    }
  }
  return fastest;
}

}  // namespace petune
