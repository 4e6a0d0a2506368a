// petune::design's options, spec section and report (design.hpp); the
// design itself is design_ipopt.cpp (PETUNE_WITH_IPOPT) or its unavailable
// twin design_unavailable.cpp.
#include "petune/design/design.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "petune/core/errors.hpp"
#include "petune/core/simulator.hpp"
#include "petune/io/problem_io.hpp"
#include "petune/theory/theory.hpp"

namespace petune::design {
namespace {

double Number_(const nlohmann::json& j, const std::string& key) {
  if (!j.is_number() || !std::isfinite(j.get<double>()))
    throw InputError(key, "expected a finite number");
  return j.get<double>();
}

SimulationOutcome SimulateOnce(const Problem& problem) {
  SimulationOutcome o;
  try {
    const Simulator simulator(problem);
    const SimulationResult result = simulator.Simulate(RunOptions{});
    const nlohmann::json j = io::ResultToJson(problem, result);
    o.messages = j["metrics"]["messages"];
    o.convergence_time = j["metrics"]["convergence_time"];
    o.status = SimulationStatusName(result.status);
    o.not_simulated.clear();
    // The designed design's warnings where it is reported (issue 27, item
    // 4): design links no objectives, so objectives::DesignWarnings' list
    // in its order here.
    if (std::string step = StepSizeWarning(problem); !step.empty()) o.warnings.push_back(step);
    try {
      for (const std::string& w : theory::Certify(problem).warnings) o.warnings.push_back(w);
    } catch (const Error&) {
      // Not certifiable: the design's own checks say why.
    }
    for (const RoundOffWarning& w : result.warnings) o.warnings.push_back(w.Message());
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {  // e.g. over the work limit: the design still stands
    o.not_simulated = "not simulated: " + InputError::OneLine(e.what());
  }
  return o;
}

}  // namespace

std::string SimulationOutcome::Describe() const {
  if (!not_simulated.empty()) return not_simulated;
  const std::string m = messages.is_number() ? messages.dump() : "none";
  char b[160];
  if (convergence_time.is_number()) {
    std::snprintf(b, sizeof b, "messages %s, convergence_time %g s", m.c_str(),
                  convergence_time.get<double>());
  } else {
    std::snprintf(b, sizeof b, "messages %s, convergence_time none (not converged)", m.c_str());
  }
  std::string out = b;
  if (status != "completed") out += " (simulation " + status + ")";
  return out;
}

void SimulateStartAndDesign(const Problem& start, DesignSummary* s) {
  if (!s->success) {
    s->start_run.not_simulated = s->run.not_simulated = "not simulated (the design failed)";
    return;
  }
  s->start_run = SimulationOutcome{};
  s->start_run.not_simulated = "no gains (not simulated)";
  if (io::MissingGains(start).empty()) s->start_run = SimulateOnce(start);
  s->run = SimulateOnce(s->problem);
}

bool DesignOptions::IsValid(std::string* error) const {
  if (!(decay_rate > 0 && std::isfinite(decay_rate)))
    return *error = "decay_rate must be > 0", false;
  if (!(pole_limit > decay_rate && std::isfinite(pole_limit)))
    return *error = "pole_limit must exceed decay_rate", false;
  if (!(mu_max > 0 && std::isfinite(mu_max))) return *error = "mu_max must be > 0", false;
  if (!(period_fraction > 0 && period_fraction < 1))
    return *error = "period_fraction must lie in (0, 1)", false;
  if (!(weight_T >= 0 && std::isfinite(weight_T))) return *error = "weight_T must be >= 0", false;
  if (max_iterations < 1) return *error = "max_iterations must be >= 1", false;
  if (!(tolerance > 0)) return *error = "tolerance must be > 0", false;
  return true;
}

DesignOptions ParseDesignSpec(const nlohmann::json& j) {
  if (!j.is_object()) throw InputError("spec", "expected an object");
  DesignOptions o;
  for (const auto& [k, v] : j.items()) {
    if (k == "decay_rate") {
      o.decay_rate = Number_(v, k);
    } else if (k == "pole_limit") {
      o.pole_limit = Number_(v, k);
    } else if (k == "mu_max") {
      o.mu_max = Number_(v, k);
    } else if (k == "period_fraction") {
      o.period_fraction = Number_(v, k);
    } else if (k == "weight_T") {
      o.weight_T = Number_(v, k);
    } else if (k == "max_iterations") {
      if (!v.is_number_integer()) throw InputError(k, "expected an integer");
      o.max_iterations = v.get<int>();
    } else if (k == "tolerance") {
      o.tolerance = Number_(v, k);
    } else if (k == "description") {
      if (!v.is_string())
        throw InputError(k, std::string("expected a string, got ") + v.type_name());
    } else {
      throw InputError(k,
                       "unknown key (decay_rate, pole_limit, mu_max, period_fraction, "
                       "weight_T, max_iterations, tolerance)");
    }
  }
  std::string error;
  if (!o.IsValid(&error)) throw InputError(error.substr(0, error.find(' ')), error);
  return o;
}

std::string DesignSummary::BriefReport() const {
  char b[200];
  std::snprintf(b, sizeof b, "design %s (%s, %d iterations): mu = %.4g, T_max %.4g -> %.4g s",
                success ? "found" : "failed", status.c_str(), iterations, mu, T_max_start, T_max);
  return b;
}

nlohmann::json DesignToJson(const DesignSummary& s) {
  nlohmann::json not_simulated = nlohmann::json::object();
  if (!s.start_run.not_simulated.empty()) not_simulated["start"] = s.start_run.not_simulated;
  if (!s.run.not_simulated.empty()) not_simulated["designed"] = s.run.not_simulated;
  return {{"status", s.status},
          {"success", s.success},
          {"reason", s.reason},
          {"iterations", s.iterations},
          {"mu", s.mu},
          {"T_max", s.T_max},
          {"T_max_start", s.T_max_start},
          {"Ts_max", s.Ts_max},
          {"Ts_max_start", s.Ts_max_start},
          {"T", s.problem.design.T},
          {"K_poles", s.K_poles},
          {"L_poles", s.L_poles},
          {"messages", s.run.messages},
          {"convergence_time", s.run.convergence_time},
          {"messages_start", s.start_run.messages},
          {"convergence_time_start", s.start_run.convergence_time},
          {"not_simulated", not_simulated},
          {"warnings", s.run.warnings},
          {"problem", io::ProblemToJson(s.problem)}};
}

}  // namespace petune::design
