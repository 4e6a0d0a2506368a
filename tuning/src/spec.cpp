#include "petune/tuning/spec.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <regex>

#include "format.hpp"
#include "methods.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/metric_table.hpp"
#include "petune/io/parameters.hpp"
#include "petune/tuning/pareto.hpp"

namespace petune::tuning {
namespace {

using nlohmann::json;

using internal::Fmt;

void CheckKeys(const json& j, const std::string& path, const std::vector<std::string_view>& keys) {
  if (!j.is_object()) throw InputError(path.empty() ? "spec" : path, "expected an object");
  for (const auto& [k, v] : j.items()) {
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) {
      const std::vector<std::string> close =
          io::ClosestNames(k, std::span<const std::string_view>(keys.data(), keys.size()));
      std::string msg = "unknown key";
      if (!close.empty()) msg += "; did you mean " + io::JoinNames(close) + "?";
      throw InputError(path.empty() ? k : path + "." + k, msg);
    }
  }
}

double Number(const json& j, const std::string& path) {
  if (!j.is_number()) throw InputError(path, "expected a number");
  const double x = j.get<double>();
  if (!std::isfinite(x)) throw InputError(path, "expected a finite number");
  return x;
}

std::int64_t Integer(const json& j, const std::string& path, std::int64_t lo, std::int64_t hi) {
  if (!j.is_number_integer() && !j.is_number_unsigned())
    throw InputError(path, "expected an integer");
  const std::int64_t x = j.get<std::int64_t>();
  if (x < lo || x > hi)
    throw InputError(path, "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return x;
}

std::string String(const json& j, const std::string& path) {
  if (!j.is_string()) throw InputError(path, "expected a string");
  return j.get<std::string>();
}

const std::vector<std::string> kParameterisations = {
    "T_fraction", "Ts_fraction", "Ts_common_fraction", "K_poles", "L_poles", "K_lqr", "L_kalman"};

const std::vector<std::string_view> kLocals = {"cobyla", "bobyqa", "neldermead", "sbplx"};

// `owners`: each design quantity set so far -> "parameters[k] ('NAME')".
FreeParameter ParseParameter(const json& j, const std::string& path, const Problem& problem,
                             std::map<std::string, std::string>* owners) {
  CheckKeys(j, path, {"name", "lower", "upper", "scale", "per_follower", "followers", "initial"});
  if (!j.contains("name")) throw InputError(path + ".name", "missing");
  FreeParameter p;
  p.name = String(j["name"], path + ".name");
  bool shared_only = false;
  bool period_fraction = false;
  if (p.name == "T_fraction") {
    p.role = ParameterRole::kTFraction, shared_only = true, period_fraction = true;
  } else if (p.name == "Ts_fraction") {
    p.role = ParameterRole::kTsFraction, period_fraction = true;
  } else if (p.name == "Ts_common_fraction") {
    p.role = ParameterRole::kTsCommonFraction, shared_only = true, period_fraction = true;
  } else if (p.name == "K_poles") {
    p.role = ParameterRole::kKPoles;
  } else if (p.name == "L_poles") {
    p.role = ParameterRole::kLPoles;
  } else if (p.name == "K_lqr") {
    p.role = ParameterRole::kKLqr;
  } else if (p.name == "L_kalman") {
    p.role = ParameterRole::kLKalman;
  } else if (p.name == "K") {
    p.role = ParameterRole::kKEntries;
  } else if (p.name == "L") {
    p.role = ParameterRole::kLEntries;
  } else {
    const io::Parameter* param = io::FindParameter(p.name);
    if (param == nullptr || param->kind != io::ParameterKind::kNumber ||
        (param->scope != io::ParameterScope::kDesignShared &&
         param->scope != io::ParameterScope::kPerFollower)) {
      std::vector<std::string_view> names;
      for (const io::Parameter& q : io::Parameters())
        if (q.kind == io::ParameterKind::kNumber && (q.scope == io::ParameterScope::kDesignShared ||
                                                     q.scope == io::ParameterScope::kPerFollower))
          names.push_back(q.name);
      for (const std::string& s : kParameterisations) names.push_back(s);
      names.push_back("K");
      names.push_back("L");
      const auto close = io::ClosestNames(p.name, names);
      throw InputError(path + ".name",
                       "'" + p.name + "' is not a tunable number or parameterisation" +
                           (close.empty() ? "" : "; did you mean " + io::JoinNames(close) + "?"));
    }
    p.role = ParameterRole::kNumber;
    shared_only = param->scope == io::ParameterScope::kDesignShared;
  }
  // One owner per design quantity; the message names the other one.
  const std::string quantity = DesignQuantity(p);
  const auto [owner, inserted] = owners->emplace(quantity, path + " ('" + p.name + "')");
  if (!inserted)
    throw InputError(path + ".name", "'" + quantity + "' is already set by " + owner->second +
                                         "; one free parameter per design quantity");

  if (!j.contains("lower")) throw InputError(path + ".lower", "missing");
  if (!j.contains("upper")) throw InputError(path + ".upper", "missing");
  p.lower = Number(j["lower"], path + ".lower");
  p.upper = Number(j["upper"], path + ".upper");
  if (!(p.upper > p.lower))
    throw InputError(path + ".upper", "must be greater than lower (" + Fmt(p.lower) + ")");
  if (j.contains("scale")) {
    const std::string s = String(j["scale"], path + ".scale");
    if (s == "log") {
      p.scale = Scale::kLog;
    } else if (s != "linear") {
      throw InputError(path + ".scale", "expected \"linear\" or \"log\", got \"" + s + "\"");
    }
  }
  const bool poles = p.role == ParameterRole::kKPoles || p.role == ParameterRole::kLPoles;
  if (period_fraction && !(p.lower > 0.0 && p.upper < 1.0))
    throw InputError(path + ".lower", "a period fraction's bounds must lie in (0, 1)");
  if (poles && !(p.upper < 0.0))
    throw InputError(path + ".upper", "closed-loop poles must be negative (stable)");
  if ((p.role == ParameterRole::kKLqr || p.role == ParameterRole::kLKalman) && !(p.lower > 0.0))
    throw InputError(path + ".lower", "LQR / Kalman weights must be positive");
  if (p.scale == Scale::kLog && !poles && !(p.lower > 0.0))
    throw InputError(path + ".lower", "log scale needs positive bounds");
  if (p.scale == Scale::kLog &&
      (p.role == ParameterRole::kKEntries || p.role == ParameterRole::kLEntries))
    throw InputError(path + ".scale", "gain entries take a linear scale");

  const int N = problem.system.N();
  if (j.contains("per_follower") && j.contains("followers"))
    throw InputError(path + ".followers", "give either per_follower or followers");
  if (j.contains("per_follower")) {
    if (!j["per_follower"].is_boolean())
      throw InputError(path + ".per_follower", "expected a boolean");
    if (j["per_follower"].get<bool>())
      for (int i = 1; i <= N; ++i) p.followers.push_back(i);
  }
  if (j.contains("followers")) {
    const json& f = j["followers"];
    if (!f.is_array() || f.empty())
      throw InputError(path + ".followers", "expected a non-empty array of follower numbers");
    for (std::size_t k = 0; k < f.size(); ++k) {
      const int i =
          static_cast<int>(Integer(f[k], path + ".followers[" + std::to_string(k) + "]", 1, N));
      if (std::find(p.followers.begin(), p.followers.end(), i) != p.followers.end())
        throw InputError(path + ".followers[" + std::to_string(k) + "]", "duplicate follower");
      p.followers.push_back(i);
    }
    std::sort(p.followers.begin(), p.followers.end());
  }
  if (shared_only && !p.followers.empty())
    throw InputError(path + ".per_follower", "'" + p.name + "' is one value for all followers");
  // Shared gains need one size for all followers.
  if (p.followers.empty() && p.role != ParameterRole::kNumber &&
      p.role != ParameterRole::kTFraction && p.role != ParameterRole::kTsFraction &&
      p.role != ParameterRole::kTsCommonFraction) {
    for (const FollowerModel& f : problem.system.followers) {
      const FollowerModel& f0 = problem.system.followers.front();
      if (f.n() != f0.n() || f.m() != f0.m() || f.ny() != f0.ny())
        throw InputError(path + ".per_follower",
                         "followers differ in size: '" + p.name + "' must be per follower");
    }
  }
  if (j.contains("initial")) {
    const json& v = j["initial"];
    if (v.is_number()) {
      p.initial.push_back(Number(v, path + ".initial"));
    } else if (v.is_array()) {
      for (std::size_t k = 0; k < v.size(); ++k)
        p.initial.push_back(Number(v[k], path + ".initial[" + std::to_string(k) + "]"));
    } else {
      throw InputError(path + ".initial", "expected a number or an array of numbers");
    }
    for (double x : p.initial)
      if (x < p.lower || x > p.upper) throw InputError(path + ".initial", "outside [lower, upper]");
  }
  return p;
}

Constraint ParseConstraintText(const std::string& text, const std::string& path) {
  Constraint c;
  c.text = text;
  std::size_t pos = text.find("<=");
  c.op = ConstraintOp::kLessEqual;
  if (pos == std::string::npos) {
    pos = text.find(">=");
    c.op = ConstraintOp::kGreaterEqual;
  }
  if (pos == std::string::npos)
    throw InputError(path, "expected \"metric <= value\" or \"metric >= value\"");
  auto trim = [](std::string s) {
    s.erase(0, s.find_first_not_of(" \t"));
    s.erase(s.find_last_not_of(" \t") + 1);
    return s;
  };
  c.metric = trim(text.substr(0, pos));
  const std::string rhs = trim(text.substr(pos + 2));
  if (rhs == "baseline") {
    c.baseline = true;
  } else {
    // A decimal number as JSON writes it (std::stod alone would also take
    // 0x5, inf, nan).
    static const std::regex kDecimal(R"(^[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?$)");
    std::size_t used = 0;
    if (std::regex_match(rhs, kDecimal)) {
      try {
        c.limit = std::stod(rhs, &used);
      } catch (const std::exception&) {
        used = 0;
      }
    }
    if (used == 0 || used != rhs.size() || !std::isfinite(c.limit))
      throw InputError(path,
                       "the right side must be a number or \"baseline\", got \"" + rhs + "\"");
  }
  return c;
}

void CheckMetric(const std::string& name, const std::string& path, const Problem& problem) {
  if (objectives::IsMetricName(name, problem.system.N())) return;
  std::vector<std::string_view> names(objectives::MetricNames().begin(),
                                      objectives::MetricNames().end());
  const auto close = io::ClosestNames(name, names);
  throw InputError(path, "unknown metric '" + name + "'" +
                             (close.empty() ? "" : "; did you mean " + io::JoinNames(close) + "?"));
}

ObjectiveSpec ParseObjective(const json& j, const Problem& problem) {
  CheckKeys(j, "objective", {"minimize", "constraints"});
  ObjectiveSpec o;
  if (!j.contains("minimize")) throw InputError("objective.minimize", "missing");
  const json& m = j["minimize"];
  if (m.is_string()) {
    o.weights.emplace_back(m.get<std::string>(), 1.0);
    CheckMetric(o.weights.back().first, "objective.minimize", problem);
  } else if (m.is_object()) {
    if (m.empty()) throw InputError("objective.minimize", "no metric");
    for (const auto& [name, w] : m.items()) {
      CheckMetric(name, "objective.minimize." + name, problem);
      o.weights.emplace_back(name, Number(w, "objective.minimize." + name));
    }
  } else if (m.is_array()) {
    if (m.size() < 2 || m.size() > 3)
      throw InputError("objective.minimize", "a list of objectives holds 2 or 3 metric names");
    for (std::size_t k = 0; k < m.size(); ++k) {
      const std::string path = "objective.minimize[" + std::to_string(k) + "]";
      const std::string name = String(m[k], path);
      CheckMetric(name, path, problem);
      if (std::find(o.objectives.begin(), o.objectives.end(), name) != o.objectives.end())
        throw InputError(path, "duplicate objective '" + name + "'");
      o.objectives.push_back(name);
    }
  } else {
    throw InputError("objective.minimize",
                     "expected a metric name, an object of metric weights or a list of metrics");
  }
  if (j.contains("constraints")) {
    const json& cs = j["constraints"];
    if (!cs.is_array()) throw InputError("objective.constraints", "expected an array");
    for (std::size_t k = 0; k < cs.size(); ++k) {
      const std::string path = "objective.constraints[" + std::to_string(k) + "]";
      Constraint c = ParseConstraintText(String(cs[k], path), path);
      CheckMetric(c.metric, path, problem);
      o.constraints.push_back(std::move(c));
    }
  }
  return o;
}

MethodSpec ParseMethod(json j) {
  MethodSpec m;
  if (j.is_string()) {
    j = json{{"name", j}};
  }
  CheckKeys(j, "method",
            {"name", "local", "initial_step", "xtol_rel", "ftol_rel", "population", "local_budget",
             "batch", "start_at_initial", "residuals"});
  if (!j.contains("name")) throw InputError("method.name", "missing");
  m.name = String(j["name"], "method.name");
  if (internal::FindMethod(m.name) == nullptr) {
    std::vector<std::string_view> names;
    for (const internal::MethodEntry& e : internal::Methods()) names.push_back(e.name);
    const auto close = io::ClosestNames(m.name, names);
    throw InputError("method.name",
                     "unknown method '" + m.name + "'" +
                         (close.empty() ? "" : "; did you mean " + io::JoinNames(close) + "?"));
  }
  if (j.contains("local")) {
    m.local = String(j["local"], "method.local");
    if (std::find(kLocals.begin(), kLocals.end(), m.local) == kLocals.end())
      throw InputError("method.local", "expected cobyla, bobyqa, neldermead or sbplx");
  }
  if (j.contains("initial_step")) {
    m.initial_step = Number(j["initial_step"], "method.initial_step");
    if (!(m.initial_step > 0 && m.initial_step <= 1))
      throw InputError("method.initial_step", "must lie in (0, 1]");
  }
  if (j.contains("xtol_rel")) {
    m.xtol_rel = Number(j["xtol_rel"], "method.xtol_rel");
    if (m.xtol_rel < 0) throw InputError("method.xtol_rel", "must be >= 0");
  }
  if (j.contains("ftol_rel")) {
    m.ftol_rel = Number(j["ftol_rel"], "method.ftol_rel");
    if (m.ftol_rel < 0) throw InputError("method.ftol_rel", "must be >= 0");
  }
  if (j.contains("population"))
    m.population = static_cast<int>(Integer(j["population"], "method.population", 0, 1000000));
  if (j.contains("local_budget"))
    m.local_budget =
        static_cast<int>(Integer(j["local_budget"], "method.local_budget", 0, 100000000));
  if (j.contains("batch"))
    m.batch = static_cast<int>(Integer(j["batch"], "method.batch", 0, 100000));
  if (j.contains("start_at_initial")) {
    if (!j["start_at_initial"].is_boolean())
      throw InputError("method.start_at_initial", "expected a boolean");
    m.start_at_initial = j["start_at_initial"].get<bool>();
  }
  if (j.contains("residuals")) {
    m.residuals = String(j["residuals"], "method.residuals");
    if (m.residuals != "ise") throw InputError("method.residuals", "expected \"ise\"");
  }
  return m;
}

// A spread: a number (every nonzero entry) or a rectangular matrix.
Eigen::MatrixXd Spread(const json& j, const std::string& path) {
  if (j.is_number()) return Eigen::MatrixXd::Constant(1, 1, Number(j, path));
  if (!j.is_array() || j.empty() || !j[0].is_array() || j[0].empty())
    throw InputError(path, "expected a number or a matrix (nested arrays of numbers)");
  Eigen::MatrixXd m(static_cast<Eigen::Index>(j.size()), static_cast<Eigen::Index>(j[0].size()));
  for (std::size_t r = 0; r < j.size(); ++r) {
    const std::string row = path + "[" + std::to_string(r) + "]";
    if (!j[r].is_array() || j[r].size() != j[0].size())
      throw InputError(row, "expected " + std::to_string(j[0].size()) + " numbers (every row)");
    for (std::size_t c = 0; c < j[r].size(); ++c)
      m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) =
          Number(j[r][c], row + "[" + std::to_string(c) + "]");
  }
  return m;
}

objectives::ScenarioOptions ParseScenarios(const json& j, std::uint64_t seed,
                                           const Problem& problem) {
  CheckKeys(j, "scenarios",
            {"count", "include_nominal", "seed", "x0_spread", "v0_spread", "aggregate", "quantile",
             "A_relative_spread", "A_absolute_spread", "B_relative_spread", "B_absolute_spread",
             "S_frequency_spread"});
  objectives::ScenarioOptions s;
  s.seed = seed;
  if (j.contains("count"))
    s.count = static_cast<int>(Integer(j["count"], "scenarios.count", 0, 100000));
  if (j.contains("include_nominal")) {
    if (!j["include_nominal"].is_boolean())
      throw InputError("scenarios.include_nominal", "expected a boolean");
    s.include_nominal = j["include_nominal"].get<bool>();
  }
  if (j.contains("seed"))
    s.seed = static_cast<std::uint64_t>(Integer(j["seed"], "scenarios.seed", 0, INT64_MAX));
  if (j.contains("x0_spread")) s.x0_spread = Number(j["x0_spread"], "scenarios.x0_spread");
  if (j.contains("v0_spread")) s.v0_spread = Number(j["v0_spread"], "scenarios.v0_spread");
  for (const auto& [key, target] : {std::pair{"A_relative_spread", &s.A_relative_spread},
                                    std::pair{"A_absolute_spread", &s.A_absolute_spread},
                                    std::pair{"B_relative_spread", &s.B_relative_spread},
                                    std::pair{"B_absolute_spread", &s.B_absolute_spread}})
    if (j.contains(key)) *target = Spread(j[key], std::string("scenarios.") + key);
  if (j.contains("S_frequency_spread"))
    s.S_frequency_spread = Number(j["S_frequency_spread"], "scenarios.S_frequency_spread");
  if (j.contains("aggregate")) {
    const std::string a = String(j["aggregate"], "scenarios.aggregate");
    if (a == "mean") {
      s.aggregate = objectives::Aggregate::kMean;
    } else if (a == "quantile") {
      s.aggregate = objectives::Aggregate::kQuantile;
    } else if (a != "max") {
      throw InputError("scenarios.aggregate", "expected \"max\", \"mean\" or \"quantile\"");
    }
  }
  if (j.contains("quantile")) {
    if (s.aggregate != objectives::Aggregate::kQuantile)
      throw InputError("scenarios.quantile", "needs \"aggregate\": \"quantile\"");
    s.quantile = Number(j["quantile"], "scenarios.quantile");
    if (!(s.quantile >= 0 && s.quantile <= 1))
      throw InputError("scenarios.quantile", "must lie in [0, 1]");
  }
  std::string error;
  if (!s.IsValid(&error)) throw InputError("scenarios", error);
  objectives::CheckSpreadShapes(problem, s);
  return s;
}

}  // namespace

const std::vector<std::string>& ParameterisationNames() { return kParameterisations; }

objectives::ScenarioOptions ParseScenarioOptions(const json& section, std::uint64_t seed,
                                                 const Problem& problem) {
  if (!section.is_object()) throw InputError("scenarios", "expected an object");
  return ParseScenarios(section, seed, problem);
}

std::string DesignQuantity(const FreeParameter& parameter) {
  switch (parameter.role) {
    case ParameterRole::kNumber:
      return parameter.name;
    case ParameterRole::kTFraction:
      return "T";
    case ParameterRole::kTsFraction:
    case ParameterRole::kTsCommonFraction:
      return "Ts";
    case ParameterRole::kKPoles:
    case ParameterRole::kKLqr:
    case ParameterRole::kKEntries:
      return "K";
    case ParameterRole::kLPoles:
    case ParameterRole::kLKalman:
    case ParameterRole::kLEntries:
      return "L";
  }
  return parameter.name;
}

std::vector<std::string> ObjectiveSpec::Metrics() const {
  std::vector<std::string> out;
  for (const auto& [name, w] : weights) out.push_back(name);
  for (const std::string& name : objectives) out.push_back(name);
  for (const Constraint& c : constraints) out.push_back(c.metric);
  return out;
}

bool TuningSpec::NeedsTrajectories() const {
  if (method.name == "ceres") return true;
  for (const std::string& m : objective.Metrics()) {
    const MetricDefinition* d = ParseMetricName(m).definition;
    if (d != nullptr && d->source == MetricSource::kFit) return true;
  }
  return false;
}

TuningSpec ParseTuningSpec(const json& document, const Problem& problem) {
  CheckKeys(document, "",
            {"parameters", "objective", "method", "budget", "seed", "scenarios", "metrics",
             "require_certified", "description", "pareto", "evaluation_time_limit"});
  if (document.contains("description") && !document["description"].is_string())
    throw InputError("description",
                     std::string("expected a string, got ") + document["description"].type_name());
  TuningSpec spec;
  spec.source = document;
  if (document.contains("pareto")) spec.pareto = document["pareto"];
  if (document.contains("seed"))
    spec.seed = static_cast<std::uint64_t>(Integer(document["seed"], "seed", 0, INT64_MAX));
  if (!document.contains("parameters")) throw InputError("parameters", "missing");
  const json& ps = document["parameters"];
  if (!ps.is_array() || ps.empty())
    throw InputError("parameters", "expected a non-empty array of free parameters");
  std::map<std::string, std::string> owners;
  for (std::size_t k = 0; k < ps.size(); ++k)
    spec.parameters.push_back(
        ParseParameter(ps[k], "parameters[" + std::to_string(k) + "]", problem, &owners));
  if (!document.contains("objective")) throw InputError("objective", "missing");
  spec.objective = ParseObjective(document["objective"], problem);
  if (document.contains("method")) spec.method = ParseMethod(document["method"]);
  if (document.contains("budget"))
    spec.budget = Integer(document["budget"], "budget", 1, 100000000);
  spec.scenarios.seed = spec.seed;
  if (document.contains("scenarios"))
    spec.scenarios = ParseScenarios(document["scenarios"], spec.seed, problem);
  if (document.contains("metrics")) {
    const json& m = document["metrics"];
    // not_converged_time: the name of not_converged_penalty before petune 0.5.
    CheckKeys(m, "metrics", {"not_converged_penalty", "not_converged_time", "failure_value"});
    for (const char* key : {"not_converged_penalty", "not_converged_time"})
      if (m.contains(key))
        spec.metrics.not_converged_penalty = Number(m[key], std::string("metrics.") + key);
    if (m.contains("failure_value"))
      spec.metrics.failure_value = Number(m["failure_value"], "metrics.failure_value");
    std::string error;
    if (!spec.metrics.IsValid(&error)) throw InputError("metrics", error);
  }
  if (document.contains("evaluation_time_limit")) {
    spec.evaluation_time_limit =
        Number(document["evaluation_time_limit"], "evaluation_time_limit");
    if (!(spec.evaluation_time_limit >= 0) || !std::isfinite(spec.evaluation_time_limit))
      throw InputError("evaluation_time_limit", "must be a number of seconds >= 0 (0: none)");
  }
  if (document.contains("require_certified")) {
    if (!document["require_certified"].is_boolean())
      throw InputError("require_certified", "expected a boolean");
    spec.require_certified = document["require_certified"].get<bool>();
  }
  if (spec.method.name == "ceres" && !spec.objective.constraints.empty())
    throw InputError("objective.constraints", "the ceres method takes no constraints");
  // The pareto section is checked whoever reads the spec (petune tune too:
  // a spec shared by both commands must not carry junk tune would ignore).
  // Its reference has one number per objective of the multi-objective form;
  // for a single-objective spec, the length it was written with.
  if (!spec.pareto.is_null()) {
    std::size_t nobj = spec.objective.objectives.size();
    if (nobj == 0)
      nobj = spec.pareto.is_object() && spec.pareto.contains("reference") &&
                     spec.pareto["reference"].is_array() && !spec.pareto["reference"].empty()
                 ? spec.pareto["reference"].size()
                 : 2;
    ParseParetoSettings(spec.pareto, nobj);
  }
  return spec;
}

}  // namespace petune::tuning
