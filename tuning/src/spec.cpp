#include "petune/tuning/spec.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <regex>

#include "format.hpp"
#include "petune/core/errors.hpp"
#include "petune/core/metric_table.hpp"
#include "petune/io/internal/spec_values.hpp"
#include "petune/io/parameters.hpp"
#include "petune/objectives/design_quantities.hpp"
#include "petune/objectives/scenario_spec.hpp"
#include "petune/tuning/pareto.hpp"

namespace petune::tuning {
namespace {

using nlohmann::json;

using internal::Fmt;

using io::spec_json::CheckKeys;
using io::spec_json::Integer;
using io::spec_json::Number;
using io::spec_json::String;

const std::vector<std::string> kParameterisations = {
    "T_fraction", "Ts_fraction", "Ts_common_fraction", "K_poles", "L_poles", "K_lqr", "L_kalman"};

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
    // A decimal number as JSON writes it (not 0x5, inf, nan).
    const std::optional<double> limit = io::spec_json::ParseDecimal(rhs);
    if (!limit)
      throw InputError(path,
                       "the right side must be a number or \"baseline\", got \"" + rhs + "\"");
    c.limit = *limit;
  }
  return c;
}

namespace {

// "unknown metric 'X'", with the closest names or, for a design parameter
// (mu1, iota_S, …, bounded where it is freed), where to bound it, and the
// lists of metrics and design quantities (issue 27, item 5: "unknown metric
// 'T'" said neither). A design quantity used as an objective says that it
// is for constraints.
std::string UnknownMetricMessage(const std::string& name, bool constraint = false,
                                 int followers = -1) {
  std::vector<std::string_view> names(objectives::MetricNames().begin(),
                                      objectives::MetricNames().end());
  const std::vector<std::string> quantities = objectives::DesignQuantityNames();
  for (const std::string& q : quantities) names.push_back(q);
  const std::string parameter = name.substr(0, name.find('.'));
  std::string message = "unknown metric '" + name + "'";
  if (const objectives::DesignQuantityDefinition* q =
          objectives::ParseDesignQuantityName(parameter, -1).definition;
      q != nullptr && constraint) {
    message = "'" + name + "' names no design quantity: " +
              (q->per_follower ? parameter + ".i takes a follower i from 1 to " +
                                     (followers >= 0 ? std::to_string(followers) : "N") + " (" +
                                     parameter + " alone bounds every follower)"
                               : parameter + " is one value for the network");
  } else if (q != nullptr) {
    message = "'" + name + "' is a design quantity: it bounds the design in a constraint (\"" +
              parameter +
              " <= value\" or \">= value\"), it is not simulated and cannot be "
              "minimised";
  } else if (io::FindParameter(parameter) != nullptr) {
    message += "; '" + parameter +
               "' is a design parameter, not a metric: bound it by the lower and upper of its "
               "entry in parameters (or fix it in the problem file)";
  } else if (const auto close = io::ClosestNames(name, names); !close.empty()) {
    message += "; did you mean " + io::JoinNames(close) + "?";
  }
  std::vector<std::string> metrics(objectives::MetricNames().begin(),
                                   objectives::MetricNames().end());
  return message + "; the metrics: " + io::JoinNames(metrics) +
         " (per follower: NAME.i, e.g. events_a.2); the design quantities, for constraints: " +
         io::JoinNames(quantities) +
         " (per follower but T: NAME.i, e.g. Ts.2; NAME alone bounds "
         "every follower)";
}

bool IsConstraintName(const std::string& name, int followers) {
  return objectives::IsMetricName(name, followers) ||
         objectives::ParseDesignQuantityName(name, followers).definition != nullptr;
}

}  // namespace

void CheckMetric(const std::string& name, const std::string& path, const Problem& problem) {
  if (objectives::IsMetricName(name, problem.system.N())) return;
  throw InputError(path, UnknownMetricMessage(name));
}

void CheckConstraintName(const std::string& name, const std::string& path, const Problem& problem) {
  if (IsConstraintName(name, problem.system.N())) return;
  throw InputError(path, UnknownMetricMessage(name, true, problem.system.N()));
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
      CheckConstraintName(c.metric, path, problem);
      o.constraints.push_back(std::move(c));
    }
  }
  return o;
}

}  // namespace

const std::vector<std::string>& ParameterisationNames() { return kParameterisations; }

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

namespace {

// The spec name of a parameterisation role; nullptr for kNumber (a §5 name).
const char* RoleName(ParameterRole role) {
  switch (role) {
    case ParameterRole::kNumber:
      return nullptr;
    case ParameterRole::kTFraction:
      return "T_fraction";
    case ParameterRole::kTsFraction:
      return "Ts_fraction";
    case ParameterRole::kTsCommonFraction:
      return "Ts_common_fraction";
    case ParameterRole::kKPoles:
      return "K_poles";
    case ParameterRole::kLPoles:
      return "L_poles";
    case ParameterRole::kKLqr:
      return "K_lqr";
    case ParameterRole::kLKalman:
      return "L_kalman";
    case ParameterRole::kKEntries:
      return "K";
    case ParameterRole::kLEntries:
      return "L";
  }
  return nullptr;
}

// A hand-built parameter's invariants; the first failure as "field: why".
std::string ParameterError(const FreeParameter& p, const std::string& path) {
  bool shared_only =
      p.role == ParameterRole::kTFraction || p.role == ParameterRole::kTsCommonFraction;
  if (const char* name = RoleName(p.role)) {
    if (p.name != name)
      return path + ".name: '" + p.name + "' does not name its role, '" + name + "'";
  } else {
    const io::Parameter* param = io::FindParameter(p.name);
    if (param == nullptr || param->kind != io::ParameterKind::kNumber ||
        (param->scope != io::ParameterScope::kDesignShared &&
         param->scope != io::ParameterScope::kPerFollower))
      return path + ".name: '" + p.name + "' is not a tunable number";
    shared_only = param->scope == io::ParameterScope::kDesignShared;
  }
  if (!std::isfinite(p.lower) || !std::isfinite(p.upper)) return path + ": bounds must be finite";
  if (!(p.upper > p.lower))
    return path + ".upper: must be greater than lower (" + Fmt(p.lower) + ")";
  const bool poles = p.role == ParameterRole::kKPoles || p.role == ParameterRole::kLPoles;
  const bool fraction = p.role == ParameterRole::kTFraction ||
                        p.role == ParameterRole::kTsFraction ||
                        p.role == ParameterRole::kTsCommonFraction;
  if (fraction && !(p.lower > 0.0 && p.upper < 1.0))
    return path + ".lower: a period fraction's bounds must lie in (0, 1)";
  if (poles && !(p.upper < 0.0))
    return path + ".upper: closed-loop poles must be negative (stable)";
  if ((p.role == ParameterRole::kKLqr || p.role == ParameterRole::kLKalman) && !(p.lower > 0.0))
    return path + ".lower: LQR / Kalman weights must be positive";
  if (p.scale == Scale::kLog && !poles && !(p.lower > 0.0))
    return path + ".lower: log scale needs positive bounds";
  if (p.scale == Scale::kLog &&
      (p.role == ParameterRole::kKEntries || p.role == ParameterRole::kLEntries))
    return path + ".scale: gain entries take a linear scale";
  if (shared_only && !p.followers.empty())
    return path + ".followers: '" + p.name + "' is one value for all followers";
  for (std::size_t k = 0; k < p.followers.size(); ++k)
    if (p.followers[k] < 1 || (k > 0 && p.followers[k] <= p.followers[k - 1]))
      return path + ".followers: expected increasing follower numbers from 1";
  for (double x : p.initial)
    if (!(x >= p.lower && x <= p.upper)) return path + ".initial: outside [lower, upper]";
  return "";
}

std::string MetricError(const std::string& name, const std::string& path) {
  return objectives::IsMetricName(name, -1) ? "" : path + ": " + UnknownMetricMessage(name);
}

std::string ConstraintError(const std::string& name, const std::string& path) {
  return IsConstraintName(name, -1) ? "" : path + ": " + UnknownMetricMessage(name, true);
}

}  // namespace

bool TuningSpec::IsValid(std::string* error) const {
  const auto fail = [&](std::string message) {
    if (error != nullptr) *error = std::move(message);
    return false;
  };
  if (parameters.empty()) return fail("parameters: expected at least one free parameter");
  std::map<std::string, std::string> owners;
  for (std::size_t k = 0; k < parameters.size(); ++k) {
    const std::string path = "parameters[" + std::to_string(k) + "]";
    if (std::string e = ParameterError(parameters[k], path); !e.empty()) return fail(e);
    const auto [owner, inserted] = owners.emplace(DesignQuantity(parameters[k]), path);
    if (!inserted)
      return fail(path + ".name: '" + owner->first + "' is already set by " + owner->second);
  }
  const ObjectiveSpec& o = objective;
  if (o.weights.empty() == o.objectives.empty())
    return fail("objective.minimize: expected a weighted sum or a list of objectives");
  for (const auto& [name, weight] : o.weights) {
    if (std::string e = MetricError(name, "objective.minimize." + name); !e.empty()) return fail(e);
    if (!std::isfinite(weight)) return fail("objective.minimize." + name + ": must be finite");
  }
  if (!o.objectives.empty() && (o.objectives.size() < 2 || o.objectives.size() > 3))
    return fail("objective.minimize: a list of objectives holds 2 or 3 metric names");
  for (std::size_t k = 0; k < o.objectives.size(); ++k) {
    const std::string path = "objective.minimize[" + std::to_string(k) + "]";
    if (std::string e = MetricError(o.objectives[k], path); !e.empty()) return fail(e);
    if (std::find(o.objectives.begin(), o.objectives.begin() + k, o.objectives[k]) !=
        o.objectives.begin() + k)
      return fail(path + ": duplicate objective '" + o.objectives[k] + "'");
  }
  for (std::size_t k = 0; k < o.constraints.size(); ++k) {
    const std::string path = "objective.constraints[" + std::to_string(k) + "]";
    if (std::string e = ConstraintError(o.constraints[k].metric, path); !e.empty()) return fail(e);
    if (!o.constraints[k].baseline && !std::isfinite(o.constraints[k].limit))
      return fail(path + ": the limit must be finite");
  }
  if (method.name.empty()) return fail("method.name: missing");
  if (method.name == "ceres" && !o.constraints.empty())
    return fail("objective.constraints: the ceres method takes no constraints");
  if (budget < 1) return fail("budget: must be > 0");
  if (!(evaluation_time_limit >= 0) || !std::isfinite(evaluation_time_limit))
    return fail("evaluation_time_limit: must be a number of seconds >= 0 (0: none)");
  std::string e;
  if (!scenarios.IsValid(&e)) return fail("scenarios: " + e);
  if (!metrics.IsValid(&e)) return fail("metrics: " + e);
  return true;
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
  if (document.contains("method")) spec.method = ParseMethodSpec(document["method"]);
  if (document.contains("budget"))
    spec.budget = Integer(document["budget"], "budget", 1, 100000000);
  spec.scenarios.seed = spec.seed;
  if (document.contains("scenarios"))
    spec.scenarios = objectives::ParseScenarioOptions(document["scenarios"], spec.seed, problem);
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
    spec.evaluation_time_limit = Number(document["evaluation_time_limit"], "evaluation_time_limit");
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
