// A certified design from the theory alone (docs/tuning.md, petune design):
// Ipopt over log μ and the poles of A_i + B_i K_i and A_i + L_i C_mi, with
// the paper's bounds as constraints.
#include <Eigen/Eigenvalues>
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>

#include "petune/core/errors.hpp"
// Closed-loop eigenvalues: Eigen's decompositions compiled once, in petune::core.
#include "petune/core/internal/eigen_solvers.hpp"
#include "petune/design/design.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/theory/graph_algebra.hpp"
#include "petune/theory/parameterisation.hpp"
#include "petune/theory/theory.hpp"

namespace petune::design {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// Decision vector: [log μ, (K poles_i, L poles_i) for i = 1..N].
class DesignNlp final : public Ipopt::TNLP {
 public:
  // `missing`: per follower, whether K_i and L_i were left out of the file
  // (their start is then the middle of the pole box).
  DesignNlp(const Problem& p, const DesignOptions& o, double lambda_H,
            std::vector<std::array<bool, 2>> missing)
      : problem_(p), options_(o), lambda_H_(lambda_H), missing_(std::move(missing)) {
    // ‖H‖ and ‖P H‖ do not depend on μ: the graph's Lyapunov equation is
    // solved once here, not at every objective evaluation (eq:10-1 at any μ
    // by TMaxAt, bit for bit a fresh computation).
    try {
      graph_t_max_ = theory::ComputeTMax(p.system, 1.0);
    } catch (const std::exception& e) {
      graph_t_max_error_ = e.what();
    }
    n_ = 1;
    for (const FollowerModel& f : p.system.followers) n_ += 2 * static_cast<Index>(f.n());
    best_.assign(n_, 0.0);
  }

  // Starting poles: the current design's (real parts), clamped into the box;
  // for a gain the file left out, spread over the middle of the box.
  std::vector<double> Start() const {
    std::vector<double> x;
    x.push_back(std::log(std::clamp(std::max(problem_.design.mu1, problem_.design.mu2),
                                    options_.decay_rate / lambda_H_ * 1.0001, options_.mu_max)));
    for (int i = 0; i < problem_.system.N(); ++i) {
      const FollowerModel& f = problem_.system.followers[i];
      const FollowerDesign& d = problem_.design.followers[i];
      const Eigen::MatrixXd loops[2] = {f.A + f.B * d.K, f.A + d.L * f.Cm};
      for (int gain = 0; gain < 2; ++gain) {
        std::vector<double> poles;
        if (missing_[i][gain]) {
          const double n = static_cast<double>(f.n());
          for (Eigen::Index k = 0; k < f.n(); ++k)
            poles.push_back(-options_.decay_rate - static_cast<double>(k + 1) / (n + 1) *
                                                       (options_.pole_limit - options_.decay_rate));
        } else {
          Eigen::EigenSolver<Eigen::MatrixXd> es(loops[gain], false);
          for (Eigen::Index k = 0; k < es.eigenvalues().size(); ++k)
            poles.push_back(es.eigenvalues()[k].real());
        }
        std::sort(poles.begin(), poles.end());
        // Distinct poles: pole placement of a repeated pole is ill-conditioned.
        for (std::size_t k = 0; k < poles.size(); ++k)
          x.push_back(std::clamp(poles[k], -options_.pole_limit, -options_.decay_rate) -
                      1e-3 * static_cast<double>(k));
      }
    }
    for (std::size_t k = 1; k < x.size(); ++k)
      x[k] = std::clamp(x[k], -options_.pole_limit, -options_.decay_rate);
    return x;
  }

  // The design at x (periods from the fraction); throws on failure.
  Problem Apply(const Number* x) const {
    Problem p = problem_;
    const double mu = std::exp(x[0]);
    p.design.mu1 = p.design.mu2 = mu;
    Index k = 1;
    for (int i = 0; i < p.system.N(); ++i) {
      const FollowerModel& f = p.system.followers[i];
      std::vector<std::complex<double>> kp, lp;
      for (Eigen::Index j = 0; j < f.n(); ++j) kp.emplace_back(x[k++], 0.0);
      for (Eigen::Index j = 0; j < f.n(); ++j) lp.emplace_back(x[k++], 0.0);
      p.design.followers[i].K = theory::GainFromPoles(f.A, f.B, kp);
      p.design.followers[i].L = theory::ObserverGainFromPoles(f.A, f.Cm, lp);
    }
    theory::ApplyPeriodFractions(p, options_.period_fraction, {options_.period_fraction});
    return p;
  }

  // Σ log bounds of follower i from its block of x.
  double FollowerTerm(int i, const Number* block) const {
    const FollowerModel& f = problem_.system.followers[i];
    std::vector<std::complex<double>> kp, lp;
    for (Eigen::Index j = 0; j < f.n(); ++j) kp.emplace_back(block[j], 0.0);
    for (Eigen::Index j = 0; j < f.n(); ++j) lp.emplace_back(block[f.n() + j], 0.0);
    const Eigen::MatrixXd L = theory::ObserverGainFromPoles(f.A, f.Cm, lp);
    double v = std::log(theory::SensorPeriodMax(f.A, L, f.Cm));
    if (problem_.design.petm_c) {
      const Eigen::MatrixXd K = theory::GainFromPoles(f.A, f.B, kp);
      v += std::log(theory::ActuatorPeriodMax(f.A, f.B, K));
    }
    return v;
  }

  // −objective (Ipopt minimises). log T_max = −log μ + const.
  bool Objective(const Number* x, double* f) const {
    // Ipopt's first evaluation is at its starting point (the start, pushed
    // off the bounds): a failure there is "at the starting poles".
    if (first_x_.empty()) first_x_.assign(x, x + n_);
    at_ = std::equal(first_x_.begin(), first_x_.end(), x);
    try {
      if (!graph_t_max_) {
        Remember(graph_t_max_error_);
        return false;
      }
      double v = options_.weight_T * std::log(graph_t_max_->TMaxAt(std::exp(x[0])));
      Index k = 1;
      for (int i = 0; i < problem_.system.N(); ++i) {
        try {
          v += FollowerTerm(i, x + k);
        } catch (const std::exception& e) {
          Remember("follower " + std::to_string(i + 1) + ": " + e.what());
          return false;
        }
        k += 2 * static_cast<Index>(problem_.system.followers[i].n());
      }
      *f = -v;
      if (!std::isfinite(v)) Remember("the objective is not finite");
      return std::isfinite(v);
    } catch (const std::exception& e) {
      Remember(e.what());
      return false;
    }
  }

  // The first reason an evaluation failed, for DesignSummary::reason, and
  // whether it was at the starting point (or a later point of the search).
  void Remember(const std::string& what) const {
    if (!first_error_.empty()) return;
    first_error_ = what;
    first_error_at_start_ = at_;
  }
  const std::string& first_error() const { return first_error_; }
  bool first_error_at_start() const { return first_error_at_start_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = n_;
    m = 1;
    nnz_jac = 1;
    nnz_h = 0;
    style = TNLP::C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* xl, Number* xu, Index, Number* gl, Number* gu) override {
    xl[0] = std::log(1e-6);
    xu[0] = std::log(options_.mu_max);
    for (Index k = 1; k < n; ++k) xl[k] = -options_.pole_limit, xu[k] = -options_.decay_rate;
    gl[0] = std::log(options_.decay_rate);  // log μ + log λ_min(H) ≥ log α
    gu[0] = 2e19;
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    const std::vector<double> s = Start();
    std::copy(s.begin(), s.begin() + n, x);
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& obj) override { return Objective(x, &obj); }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    at_ = !first_x_.empty() && std::equal(first_x_.begin(), first_x_.end(), x);
    std::vector<double> xp(x, x + n);
    grad[0] = options_.weight_T;  // −d(w_T log T_max)/d log μ = w_T, exactly
    // Each follower's term depends on its own block only: central differences there.
    Index k = 1;
    for (int i = 0; i < problem_.system.N(); ++i) {
      const Index width = 2 * static_cast<Index>(problem_.system.followers[i].n());
      for (Index j = k; j < k + width; ++j) {
        const double h = 1e-6 * std::max(1.0, std::abs(x[j]));
        xp[j] = x[j] + h;
        double fp = 0, fm = 0;
        try {
          fp = -FollowerTerm(i, xp.data() + k);
          xp[j] = x[j] - h;
          fm = -FollowerTerm(i, xp.data() + k);
        } catch (const std::exception& e) {
          Remember("follower " + std::to_string(i + 1) + ": " + e.what());
          return false;
        }
        xp[j] = x[j];
        grad[j] = (fp - fm) / (2 * h);
      }
      k += width;
    }
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    g[0] = x[0] + std::log(lambda_H_);
    return true;
  }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index* rows, Index* cols,
                  Number* values) override {
    if (values == nullptr) {
      rows[0] = 0;
      cols[0] = 0;
    } else {
      values[0] = 1.0;
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number obj,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    best_.assign(x, x + n);
    objective_ = -obj;
  }

  const std::vector<double>& best() const { return best_; }
  double objective() const { return objective_; }

 private:
  const Problem& problem_;
  const DesignOptions& options_;
  double lambda_H_;
  std::vector<std::array<bool, 2>> missing_;
  std::optional<theory::TMaxDetails> graph_t_max_;  // eq:10-1's ‖H‖, ‖P H‖
  std::string graph_t_max_error_;                   // why there is none
  mutable std::string first_error_;                 // Ipopt calls the evaluations on one thread
  mutable bool first_error_at_start_ = false;
  mutable std::vector<double> first_x_;  // the first point evaluated
  mutable bool at_ = false;              // the current evaluation is at first_x_
  Index n_ = 0;
  std::vector<double> best_;
  double objective_ = 0.0;
};

// Why the design cannot handle `problem` ("" when it can). It places all n_i
// poles of A_i + B_i K_i and of A_i + L_i C_mi, which needs (A_i, B_i)
// controllable and (C_mi, A_i) observable: the paper's assumptions ask only
// for stabilisable and detectable, so a plant with a stable mode that no
// input reaches (or no output sees) is a valid problem this method cannot
// design for. Shifting A by c > ‖A‖ makes every mode unstable, so the
// stabilisability test checks all of them (the same eigenvectors).
std::string UnsupportedPlant(const Problem& problem) {
  for (int i = 0; i < problem.system.N(); ++i) {
    const FollowerModel& f = problem.system.followers[i];
    const double c = 2.0 * (f.A.norm() + 1.0);
    const Eigen::MatrixXd shifted = f.A + c * Eigen::MatrixXd::Identity(f.n(), f.n());
    const theory::PbhTest controllable = theory::StabilisabilityTest(shifted, f.B);
    const theory::PbhTest observable = theory::DetectabilityTest(f.Cm, shifted);
    for (const bool observer : {false, true}) {
      const theory::PbhTest& test = observer ? observable : controllable;
      if (test.passed) continue;
      const std::complex<double> mode = test.failing_modes.front() - c;
      char value[64];
      if (mode.imag() == 0.0) {
        std::snprintf(value, sizeof value, "%.6g", mode.real());
      } else {
        std::snprintf(value, sizeof value, "%.6g%+.6gi", mode.real(), mode.imag());
      }
      return "follower " + std::to_string(i + 1) + ": petune design places every pole of " +
             (observer ? "A_i + L_i C_mi" : "A_i + B_i K_i") + ", which needs " +
             (observer ? "(C_mi, A_i) observable" : "(A_i, B_i) controllable") + "; the mode " +
             value + " is " + (observer ? "not observed by C_mi" : "not reached by B_i") +
             " (stable, so the problem is valid: give " + (observer ? "L" : "K") +
             " in the problem file and tune it with " + (observer ? "L_kalman" : "K_lqr") +
             " instead)";
    }
  }
  return "";
}

std::vector<double> SensorBounds(const Problem& p) {
  std::vector<double> out;
  for (int i = 0; i < p.system.N(); ++i) {
    const FollowerModel& f = p.system.followers[i];
    const FollowerDesign& d = p.design.followers[i];
    out.push_back(theory::SensorPeriodBound(f, d.K, d.L, p.design.petm_c));
  }
  return out;
}

}  // namespace

DesignSummary DesignFromTheory(const Problem& problem_in, const DesignOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("design", error);
  // Gains the file left out (io::ParseOptions::allow_missing_gains): the
  // design sets every K_i and L_i anyway. A zero gain of the right size
  // stands in for the assumption checks (whose Hurwitz tests are ignored
  // here), and the start takes the middle of the pole box.
  const std::vector<io::MissingGain> missing_gains = io::MissingGains(problem_in);
  Problem problem = problem_in;
  std::vector<std::array<bool, 2>> missing(problem.design.followers.size(), {false, false});
  for (const io::MissingGain& g : missing_gains) {
    const FollowerModel& f = problem.system.followers[g.follower];
    FollowerDesign& d = problem.design.followers[g.follower];
    if (g.observer) {
      d.L = Eigen::MatrixXd::Zero(f.n(), f.ny());
    } else {
      d.K = Eigen::MatrixXd::Zero(f.m(), f.n());
    }
    missing[g.follower][g.observer ? 1 : 0] = true;
  }
  const theory::AssumptionReport assumptions = theory::CheckAssumptions(problem);
  for (const theory::Check& c : assumptions.checks)
    if (c.required && !c.passed && c.name != "A_BK_hurwitz" && c.name != "A_LCm_hurwitz")
      throw InputError(c.name, c.message);
  const Eigen::MatrixXd H = HMatrix(problem.system);
  const Eigen::VectorXcd ev = H.eigenvalues();
  double lambda = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < ev.size(); ++k) lambda = std::min(lambda, ev[k].real());

  DesignSummary s;
  s.reason = UnsupportedPlant(problem);
  if (!s.reason.empty()) {  // refused before Ipopt: nothing designed
    s.problem = problem_in;
    return s;
  }
  try {
    s.T_max_start = theory::TMax(H, std::max(problem.design.mu1, problem.design.mu2));
    if (missing_gains.empty()) s.Ts_max_start = SensorBounds(problem);
  } catch (const std::exception&) {
    // the starting design may be uncertifiable: nothing to compare with
  }
  Ipopt::SmartPtr<DesignNlp> nlp = new DesignNlp(problem, options, lambda, missing);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");  // no banner: library code never prints
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  app->Options()->SetNumericValue("tol", options.tolerance);
  if (app->Initialize() != Ipopt::Solve_Succeeded) throw Error("Ipopt: initialisation failed");
  const Ipopt::ApplicationReturnStatus rc =
      app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  switch (rc) {
    case Ipopt::Solve_Succeeded:
      s.status = "Solve_Succeeded";
      break;
    case Ipopt::Solved_To_Acceptable_Level:
      s.status = "Solved_To_Acceptable_Level";
      break;
    case Ipopt::Maximum_Iterations_Exceeded:
      s.status = "Maximum_Iterations_Exceeded";
      break;
    case Ipopt::Search_Direction_Becomes_Too_Small:
      s.status = "Search_Direction_Becomes_Too_Small";
      break;
    case Ipopt::Invalid_Number_Detected:  // -13: an evaluation failed
      s.status = "Invalid_Number_Detected";
      break;
    case Ipopt::Restoration_Failed:
      s.status = "Restoration_Failed";
      break;
    case Ipopt::Infeasible_Problem_Detected:
      s.status = "Infeasible_Problem_Detected";
      break;
    default:
      s.status = "Ipopt status " + std::to_string(static_cast<int>(rc));
      break;
  }
  s.success = rc == Ipopt::Solve_Succeeded || rc == Ipopt::Solved_To_Acceptable_Level ||
              rc == Ipopt::Search_Direction_Becomes_Too_Small;
  if (IsValid(app->Statistics())) s.iterations = app->Statistics()->IterationCount();
  const std::string where =
      " (Ipopt: " + s.status + ", " + std::to_string(s.iterations) + " iterations)";
  if (!s.success) {
    const std::string& e = nlp->first_error();
    if (rc == Ipopt::Maximum_Iterations_Exceeded) {
      s.reason = "no solution within max_iterations = " + std::to_string(options.max_iterations) +
                 " (raise it in the design spec)";
    } else if (rc == Ipopt::Invalid_Number_Detected && !e.empty()) {
      s.reason = std::string(
                     "the objective (log T_max + sum of log Ts_max,i) cannot be "
                     "evaluated ") +
                 (nlp->first_error_at_start()
                      ? "at the starting poles"
                      : "during the search (iteration " + std::to_string(s.iterations) + ")") +
                 ": " + e;
    } else {
      s.reason = "Ipopt stopped without a solution" + (e.empty() ? "" : ": " + e);
    }
    s.reason += where;
  }
  std::vector<double> x = nlp->best();
  if (x.empty() || !std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); })) {
    x = nlp->Start();
    s.success = false;
  }
  try {
    s.problem = nlp->Apply(x.data());
  } catch (const std::exception& e) {  // no design at all: report, do not throw
    s.success = false;
    if (s.reason.empty()) s.reason = std::string("the design cannot be built: ") + e.what() + where;
    s.problem = problem_in;
    return s;
  }
  Index k = 1;
  for (const FollowerModel& f : s.problem.system.followers) {
    s.K_poles.emplace_back(x.begin() + k, x.begin() + k + f.n());
    s.L_poles.emplace_back(x.begin() + k + f.n(), x.begin() + k + 2 * f.n());
    k += 2 * static_cast<Index>(f.n());
  }
  s.objective = nlp->objective();
  s.mu = s.problem.design.mu1;
  s.T_max = theory::TMax(H, s.mu);
  s.Ts_max = SensorBounds(s.problem);
  if (s.success) {
    const theory::CertificationReport certificate = theory::Certify(s.problem);
    if (!certificate.certified) {
      s.success = false;
      s.reason = "the design is not certified: " + certificate.BriefReport() + where;
    }
  }
  return s;
}

}  // namespace petune::design
