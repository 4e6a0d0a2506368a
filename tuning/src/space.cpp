#include "petune/tuning/space.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <string>

#include "format.hpp"
#include "petune/core/errors.hpp"
#include "petune/io/parameters.hpp"
#include "petune/io/problem_io.hpp"
// Closed-loop eigenvalues: Eigen's decompositions compiled once, in petune::core.
#include "petune/core/internal/eigen_solvers.hpp"
#include "petune/theory/parameterisation.hpp"
#include "petune/theory/theory.hpp"

namespace petune::tuning {
namespace {

std::size_t Width(const FreeParameter& p, const FollowerModel& f) {
  switch (p.role) {
    case ParameterRole::kNumber:
    case ParameterRole::kTFraction:
    case ParameterRole::kTsFraction:
    case ParameterRole::kTsCommonFraction:
      return 1;
    case ParameterRole::kKPoles:
    case ParameterRole::kLPoles:
    case ParameterRole::kKLqr:
    case ParameterRole::kLKalman:
      return static_cast<std::size_t>(f.n());
    case ParameterRole::kKEntries:
      return static_cast<std::size_t>(f.m() * f.n());
    case ParameterRole::kLEntries:
      return static_cast<std::size_t>(f.n() * f.ny());
  }
  return 1;
}

bool IsPeriodFraction(ParameterRole r) {
  return r == ParameterRole::kTFraction || r == ParameterRole::kTsFraction ||
         r == ParameterRole::kTsCommonFraction;
}

// Sorted real parts of a closed loop's eigenvalues: the starting poles.
std::vector<double> RealPoles(const Eigen::MatrixXd& M) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(M, false);
  std::vector<double> poles;
  for (Eigen::Index k = 0; k < es.eigenvalues().size(); ++k)
    poles.push_back(es.eigenvalues()[k].real());
  std::sort(poles.begin(), poles.end());
  return poles;
}

double Clamp(double x, double lo, double hi) { return std::min(std::max(x, lo), hi); }

bool IsGain(ParameterRole r) {
  return r == ParameterRole::kKPoles || r == ParameterRole::kLPoles || r == ParameterRole::kKLqr ||
         r == ParameterRole::kLKalman || r == ParameterRole::kKEntries ||
         r == ParameterRole::kLEntries;
}

// K_i or L_i of `fd` from a gain parameter's values (external units).
void SetGain(ParameterRole r, const FollowerModel& f, const std::vector<double>& vals,
             FollowerDesign& fd) {
  switch (r) {
    case ParameterRole::kKPoles:
    case ParameterRole::kLPoles: {
      const std::vector<std::complex<double>> poles(vals.begin(), vals.end());
      if (r == ParameterRole::kKPoles) {
        fd.K = theory::GainFromPoles(f.A, f.B, poles);
      } else {
        fd.L = theory::ObserverGainFromPoles(f.A, f.Cm, poles);
      }
      break;
    }
    case ParameterRole::kKLqr: {
      const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(vals.data(), f.n());
      fd.K = theory::LqrGain(f.A, f.B, q.asDiagonal(), Eigen::MatrixXd::Identity(f.m(), f.m()));
      break;
    }
    case ParameterRole::kLKalman: {
      const Eigen::VectorXd w = Eigen::Map<const Eigen::VectorXd>(vals.data(), f.n());
      fd.L =
          theory::KalmanGain(f.A, f.Cm, w.asDiagonal(), Eigen::MatrixXd::Identity(f.ny(), f.ny()));
      break;
    }
    case ParameterRole::kKEntries:
      fd.K.resize(f.m(), f.n());
      for (Eigen::Index rr = 0; rr < f.m(); ++rr)
        for (Eigen::Index c = 0; c < f.n(); ++c) fd.K(rr, c) = vals[rr * f.n() + c];
      break;
    case ParameterRole::kLEntries:
      fd.L.resize(f.n(), f.ny());
      for (Eigen::Index rr = 0; rr < f.n(); ++rr)
        for (Eigen::Index c = 0; c < f.ny(); ++c) fd.L(rr, c) = vals[rr * f.ny() + c];
      break;
    default:
      break;
  }
}

// A gain parameter's starting values for a follower without that gain: its
// `initial` values, else the middle of its bounds. Poles are spread over the
// box, k/(n+1) of the way for k = 1..n (in log10 of -pole when log-scaled):
// distinct, because placing a repeated pole is ill-conditioned.
std::vector<double> StartingGainValues(const FreeParameter& p, std::size_t width) {
  std::vector<double> v(width);
  if (!p.initial.empty()) {
    for (std::size_t w = 0; w < width; ++w)
      v[w] = p.initial.size() == 1 ? p.initial[0] : p.initial[w];
    return v;
  }
  const bool log = p.scale == Scale::kLog;
  const bool poles = p.role == ParameterRole::kKPoles || p.role == ParameterRole::kLPoles;
  for (std::size_t w = 0; w < width; ++w) {
    const double t = poles ? static_cast<double>(w + 1) / static_cast<double>(width + 1) : 0.5;
    if (poles && log) {  // magnitudes -upper .. -lower
      const double lo = std::log10(-p.upper), hi = std::log10(-p.lower);
      v[w] = -std::pow(10.0, lo + t * (hi - lo));
    } else if (log) {
      v[w] = std::sqrt(p.lower * p.upper);
    } else {
      v[w] = p.lower + t * (p.upper - p.lower);
    }
  }
  return v;
}

using internal::Fmt;

std::string Values(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t k = 0; k < v.size(); ++k) s += (k == 0 ? "" : ", ") + Fmt(v[k]);
  return s + "]";
}

double Abscissa(const Eigen::MatrixXd& M) {
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
  double a = -std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < ev.size(); ++k) a = std::max(a, ev[k].real());
  return a;
}

}  // namespace

ParameterSpace::ParameterSpace(const Problem& base, std::vector<FreeParameter> parameters)
    : base_(base), parameters_(std::move(parameters)) {
  const int N = base_.system.N();
  if (static_cast<int>(base_.design.followers.size()) != N)
    throw InputError("design.followers", "expected one design per follower");
  io::RequireGains(base_);  // a problem with missing gains: WithStartingGains first
  for (std::size_t k = 0; k < parameters_.size(); ++k) {
    const FreeParameter& p = parameters_[k];
    std::vector<int> owners = p.followers;
    if (owners.empty()) owners.push_back(0);
    for (int i : owners) {
      const FollowerModel& f = base_.system.followers[i == 0 ? 0 : i - 1];
      const std::size_t width = Width(p, f);
      if (!p.initial.empty() && p.initial.size() != 1 && p.initial.size() != width)
        throw InputError("parameters[" + std::to_string(k) + "].initial",
                         (width == 1 ? std::string("expected 1 value")
                                     : "expected 1 or " + std::to_string(width) + " values") +
                             ", got " + std::to_string(p.initial.size()));
      blocks_.push_back({k, i, lower_.size(), width});
      const bool poles = p.role == ParameterRole::kKPoles || p.role == ParameterRole::kLPoles;
      const bool log = p.scale == Scale::kLog;
      for (std::size_t w = 0; w < width; ++w) {
        std::string name = p.name;
        if (i > 0) name.append(".").append(std::to_string(i));
        if (width > 1) name.append("[").append(std::to_string(w)).append("]");
        names_.push_back(name);
        log_.push_back(log);
        negate_.push_back(poles);
        double lo = p.lower, hi = p.upper;
        if (poles) std::swap(lo, hi), lo = -lo, hi = -hi;  // magnitudes
        if (log) lo = std::log10(lo), hi = std::log10(hi);
        if (poles && !log) std::swap(lo, hi), lo = -lo, hi = -hi;  // back to pole values
        lower_.push_back(lo);
        upper_.push_back(hi);
      }
    }
  }
  const bool has_t_fraction =
      std::any_of(parameters_.begin(), parameters_.end(),
                  [](const FreeParameter& p) { return p.role == ParameterRole::kTFraction; });
  if (has_t_fraction) {
    try {
      theory::TMaxDetails graph = theory::ComputeTMax(base_.system, 1.0);
      graph.P.resize(0, 0);  // N × N, not needed for TMaxAt
      graph.P_sparse = {};
      graph_t_max_ = std::make_shared<const theory::TMaxDetails>(std::move(graph));
    } catch (const NumericalError& e) {
      graph_t_max_error_ = e.what();
    }
  }
}

const theory::TMaxDetails& ParameterSpace::GraphTMax() const {
  if (graph_t_max_ == nullptr) throw NumericalError(graph_t_max_error_);
  return *graph_t_max_;
}

std::vector<double> ParameterSpace::External(const std::vector<double>& x) const {
  std::vector<double> e(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    e[k] = log_[k] ? std::pow(10.0, x[k]) : x[k];
    if (log_[k] && negate_[k]) e[k] = -e[k];
  }
  return e;
}

std::vector<double> ParameterSpace::Internal(const std::vector<double>& external) const {
  std::vector<double> x(external.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    double v = external[k];
    if (log_[k]) v = std::log10(negate_[k] ? -v : v);
    x[k] = v;
  }
  return x;
}

std::vector<double> ParameterSpace::Initial() const { return Extract(base_.design, true); }

std::vector<double> ParameterSpace::Coordinates(const Design& design) const {
  if (design.followers.size() != base_.design.followers.size())
    throw InputError(
        "design.followers",
        "expected " + std::to_string(base_.design.followers.size()) + " follower designs");
  return Extract(design, false);
}

std::vector<double> ParameterSpace::Extract(const Design& d, bool use_spec_initial) const {
  std::vector<double> ext(dimension(), 0.0);
  for (const Block& b : blocks_) {
    const FreeParameter& p = parameters_[b.parameter];
    const int fi = b.follower == 0 ? 0 : b.follower - 1;
    const FollowerModel& f = base_.system.followers[fi];
    const FollowerDesign& fd = d.followers[fi];
    std::vector<double> v(b.width, 0.0);
    if (use_spec_initial && !p.initial.empty()) {
      for (std::size_t w = 0; w < b.width; ++w)
        v[w] = p.initial.size() == 1 ? p.initial[0] : p.initial[w];
    } else {
      switch (p.role) {
        case ParameterRole::kNumber: {
          const io::Parameter* q = io::FindParameter(p.name);
          v[0] = q->design_number != nullptr ? d.*(q->design_number) : fd.*(q->follower_number);
          break;
        }
        case ParameterRole::kTFraction:
          try {
            // The structured T_max (graph_t_max_): the dense H's SVDs took
            // seconds at N = 256, twice per run.
            v[0] = d.T / GraphTMax().TMaxAt(std::max(d.mu1, d.mu2));
          } catch (const std::exception&) {
            v[0] = 0.5 * (p.lower + p.upper);
          }
          break;
        case ParameterRole::kTsFraction:
          try {
            v[0] = fd.Ts / theory::SensorPeriodBound(f, fd.K, fd.L, d.petm_c);
          } catch (const std::exception&) {
            v[0] = 0.5 * (p.lower + p.upper);
          }
          break;
        case ParameterRole::kTsCommonFraction:
          // The largest θ_i = 𝒯^i / 𝒯_max,i: exactly θ when the followers
          // share one period, and certified for all of them when they do not.
          try {
            double theta = 0.0;
            for (std::size_t i = 0; i < base_.system.followers.size(); ++i)
              theta = std::max(
                  theta, d.followers[i].Ts / theory::SensorPeriodBound(base_.system.followers[i],
                                                                       d.followers[i].K,
                                                                       d.followers[i].L, d.petm_c));
            v[0] = theta;
          } catch (const std::exception&) {
            v[0] = 0.5 * (p.lower + p.upper);
          }
          break;
        case ParameterRole::kKPoles:
          v = RealPoles(f.A + f.B * fd.K);
          break;
        case ParameterRole::kLPoles:
          v = RealPoles(f.A + fd.L * f.Cm);
          break;
        case ParameterRole::kKLqr:
        case ParameterRole::kLKalman:
          for (double& x : v)
            x = p.scale == Scale::kLog ? std::sqrt(p.lower * p.upper) : 0.5 * (p.lower + p.upper);
          break;
        case ParameterRole::kKEntries:
          for (Eigen::Index r = 0; r < fd.K.rows(); ++r)
            for (Eigen::Index c = 0; c < fd.K.cols(); ++c) v[r * fd.K.cols() + c] = fd.K(r, c);
          break;
        case ParameterRole::kLEntries:
          for (Eigen::Index r = 0; r < fd.L.rows(); ++r)
            for (Eigen::Index c = 0; c < fd.L.cols(); ++c) v[r * fd.L.cols() + c] = fd.L(r, c);
          break;
      }
    }
    for (std::size_t w = 0; w < b.width; ++w) ext[b.offset + w] = Clamp(v[w], p.lower, p.upper);
  }
  std::vector<double> x = Internal(ext);
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = Clamp(x[k], lower_[k], upper_[k]);
  return x;
}

Problem ParameterSpace::Decode(const std::vector<double>& x) const {
  if (x.size() != dimension())
    throw InputError("x", "expected " + std::to_string(dimension()) + " values");
  const std::vector<double> e = External(x);
  Problem p = base_;
  Design& d = p.design;
  const int N = p.system.N();
  auto targets = [&](const Block& b) {
    std::vector<int> t;
    if (b.follower > 0) {
      t.push_back(b.follower - 1);
    } else {
      for (int i = 0; i < N; ++i) t.push_back(i);
    }
    return t;
  };
  // Pass 1: numbers; pass 2: gains; pass 3: period fractions.
  for (int pass = 1; pass <= 3; ++pass) {
    for (const Block& b : blocks_) {
      const FreeParameter& fp = parameters_[b.parameter];
      const double* v = e.data() + b.offset;
      const ParameterRole r = fp.role;
      const bool is_gain = IsGain(r);
      const bool is_period = IsPeriodFraction(r);
      if ((pass == 1 && r != ParameterRole::kNumber) || (pass == 2 && !is_gain) ||
          (pass == 3 && !is_period))
        continue;
      if (r == ParameterRole::kNumber) {
        const io::Parameter* q = io::FindParameter(fp.name);
        if (q->design_number != nullptr) {
          d.*(q->design_number) = v[0];
        } else {
          for (int i : targets(b)) d.followers[i].*(q->follower_number) = v[0];
        }
        continue;
      }
      if (r == ParameterRole::kTFraction) {
        d.T = theory::CertifiedT(v[0], GraphTMax(), std::max(d.mu1, d.mu2));
        continue;
      }
      if (r == ParameterRole::kTsCommonFraction) {
        double bound = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < p.system.followers.size(); ++i)
          bound = std::min(bound, theory::SensorPeriodBound(p.system.followers[i], d.followers[i].K,
                                                            d.followers[i].L, d.petm_c));
        const double Ts = theory::PeriodFromFraction(v[0], bound);
        for (FollowerDesign& fd : d.followers) fd.Ts = Ts;
        continue;
      }
      for (int i : targets(b)) {
        const FollowerModel& f = p.system.followers[i];
        FollowerDesign& fd = d.followers[i];
        if (r == ParameterRole::kTsFraction) {
          fd.Ts = theory::CertifiedTs(v[0], f, fd.K, fd.L, d.petm_c);
        } else {
          SetGain(r, f, std::vector<double>(v, v + b.width), fd);
        }
      }
    }
  }
  return p;
}

Problem WithStartingGains(Problem problem, const std::vector<FreeParameter>& parameters,
                          std::vector<std::string>* notes) {
  for (const io::MissingGain& gain : io::MissingGains(problem)) {
    const int who = static_cast<int>(gain.follower) + 1;
    const std::string quantity = gain.observer ? "L" : "K";
    for (std::size_t k = 0; k < parameters.size(); ++k) {
      const FreeParameter& p = parameters[k];
      if (!IsGain(p.role) || DesignQuantity(p) != quantity) continue;
      if (!p.followers.empty() &&
          std::find(p.followers.begin(), p.followers.end(), who) == p.followers.end())
        continue;
      const FollowerModel& f = problem.system.followers[gain.follower];
      FollowerDesign& fd = problem.design.followers[gain.follower];
      const std::string parameter = "parameters[" + std::to_string(k) + "] ('" + p.name + "')";
      const std::size_t width = Width(p, f);
      if (p.initial.size() > 1 && p.initial.size() != width)
        throw InputError("parameters[" + std::to_string(k) + "].initial",
                         "expected 1 or " + std::to_string(width) + " values, got " +
                             std::to_string(p.initial.size()));
      const std::vector<double> values = StartingGainValues(p, width);
      const std::string from =
          p.initial.empty() ? "the middle of its bounds" : "its initial values";
      try {
        SetGain(p.role, f, values, fd);
      } catch (const Error& e) {
        io::ThrowProblemError(gain.Path(), "missing, and " + parameter + " at " + from + " " +
                                               Values(values) + " gives no gain: " + e.what());
      }
      // Entries are not Hurwitz by construction (eq:12-2 / eq:11 need it).
      const double abscissa = Abscissa(gain.observer ? Eigen::MatrixXd(f.A + fd.L * f.Cm)
                                                     : Eigen::MatrixXd(f.A + f.B * fd.K));
      if (!(abscissa < 0)) {
        io::ThrowProblemError(
            gain.Path(),
            "missing, and " + parameter + " at " + from + " " + Values(values) + " gives " +
                (gain.observer ? "A + L Cm" : "A + B K") + " an eigenvalue with real part " +
                Fmt(abscissa) + " >= 0 (not Hurwitz); give " + quantity +
                " in the problem file, set " + parameter.substr(0, parameter.find(' ')) +
                ".initial, or free " +
                (gain.observer ? "L_poles or L_kalman" : "K_poles or K_lqr") + " instead");
      }
      if (notes != nullptr)
        notes->push_back(gain.Path() + " (follower " + std::to_string(who) +
                         ") is not in the problem file: the search starts from " + parameter +
                         " at " + from + ", " + p.name + " = " + Values(values));
      break;
    }
  }
  io::RequireGains(problem);  // a gain no free parameter sets
  return problem;
}

std::vector<std::vector<std::size_t>> ParameterSpace::CoordinateGroups() const {
  std::vector<std::vector<std::size_t>> groups;
  const auto add = [&](std::vector<std::size_t> g) {
    if (g.size() > 1 && std::find(groups.begin(), groups.end(), g) == groups.end())
      groups.push_back(std::move(g));
  };
  // One parameter's entry w over its followers.
  for (std::size_t p = 0; p < parameters_.size(); ++p) {
    std::size_t width = 0;
    for (const Block& b : blocks_)
      if (b.parameter == p && b.follower > 0) width = std::max(width, b.width);
    for (std::size_t w = 0; w < width; ++w) {
      std::vector<std::size_t> g;
      for (const Block& b : blocks_)
        if (b.parameter == p && b.follower > 0 && w < b.width) g.push_back(b.offset + w);
      add(std::move(g));
    }
  }
  // One follower's thresholds, its decay rates, all of it.
  const int N = base_.system.N();
  for (int i = 1; i <= N; ++i) {
    std::vector<std::size_t> iotas, gammas, all;
    for (const Block& b : blocks_) {
      if (b.follower != i) continue;
      const std::string& name = parameters_[b.parameter].name;
      for (std::size_t w = 0; w < b.width; ++w) {
        all.push_back(b.offset + w);
        if (name.rfind("iota_", 0) == 0) iotas.push_back(b.offset + w);
        if (name.rfind("gamma_", 0) == 0) gammas.push_back(b.offset + w);
      }
    }
    add(std::move(iotas));
    add(std::move(gammas));
    add(std::move(all));
  }
  return groups;
}

}  // namespace petune::tuning
