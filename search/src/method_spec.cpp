// A tuning spec's "method" section (petune/search/optimizer.hpp).
#include "petune/search/method_spec.hpp"

#include <algorithm>
#include <string>
#include <string_view>
#include <vector>

#include "methods/registry.hpp"
#include "petune/core/errors.hpp"
#include "petune/io/internal/spec_values.hpp"
#include "petune/io/parameters.hpp"

namespace petune::tuning {
namespace {

using io::spec_json::CheckKeys;
using io::spec_json::Integer;
using io::spec_json::Number;
using io::spec_json::String;
using nlohmann::json;

// "cobyla, bobyqa, neldermead or sbplx": the registry's local methods.
std::string LocalMethodList() {
  const std::vector<std::string>& names = LocalMethodNames();
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) text += i + 1 == names.size() ? " or " : ", ";
    text += names[i];
  }
  return text;
}

}  // namespace

MethodSpec ParseMethodSpec(json j) {
  MethodSpec m;
  if (j.is_string()) {
    j = json{{"name", j}};
  }
  CheckKeys(j, "method",
            {"name", "local", "initial_step", "xtol_rel", "ftol_rel", "population", "local_budget",
             "batch", "start_at_initial", "residuals", "chains", "segment", "penalty", "pareto"});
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
    m.local_given = true;
    if (!internal::IsNloptLocal(m.local))
      throw InputError("method.local", "expected " + LocalMethodList());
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
  if (j.contains("chains"))
    m.chains = static_cast<int>(Integer(j["chains"], "method.chains", 0, 4096));
  if (j.contains("penalty")) {
    m.penalty = Number(j["penalty"], "method.penalty");
    if (!(m.penalty >= 0)) throw InputError("method.penalty", "must be >= 0");
  }
  if (j.contains("segment"))
    m.segment = static_cast<int>(Integer(j["segment"], "method.segment", 0, 100000000));
  if (j.contains("start_at_initial")) {
    if (!j["start_at_initial"].is_boolean())
      throw InputError("method.start_at_initial", "expected a boolean");
    m.start_at_initial = j["start_at_initial"].get<bool>();
  }
  if (j.contains("pareto")) {
    if (m.name != "front")
      throw InputError("method.pareto", "only the front method drives a Pareto run");
    if (!j["pareto"].is_object())
      throw InputError("method.pareto", "expected an object of petune pareto's settings");
    m.pareto = j["pareto"];
  }
  if (j.contains("residuals")) {
    m.residuals = String(j["residuals"], "method.residuals");
    if (m.residuals != "ise") throw InputError("method.residuals", "expected \"ise\"");
  }
  return m;
}

}  // namespace petune::tuning
