#include "petune/objectives/certificate.hpp"

#include <cmath>
#include <iterator>
#include <string>
#include <vector>

#include "petune/core/errors.hpp"
#include "petune/core/simulator.hpp"
#include "petune/objectives/internal/format.hpp"

namespace petune::objectives {
namespace {

using nlohmann::json;

// JSON has no inf / NaN: non-finite numbers become null.
using internal::NumberOrNull;

json CheckToJson(const theory::Check& c, bool bound) {
  json j = {{"name", c.name},
            {"follower", c.follower},
            {"passed", c.passed},
            {"required", c.required},
            {"value", NumberOrNull(c.value)},
            {"limit", NumberOrNull(c.limit)},
            {"label", c.label},
            {"message", c.message}};
  if (bound) j["margin_percent"] = NumberOrNull(100.0 * c.margin);
  return j;
}

json UltimateBoundToJson(const theory::UltimateBound& u) {
  return {{"meaningful", u.meaningful},
          {"message", u.message},
          {"delta_3", NumberOrNull(u.delta_3)},
          {"delta_4", NumberOrNull(u.delta_4)},
          {"delta_x_tilde", NumberOrNull(u.delta_x_tilde)},
          {"delta_x_bar", NumberOrNull(u.delta_x_bar)},
          {"denominator_tilde", NumberOrNull(u.denominator_tilde)},
          {"denominator_bar", NumberOrNull(u.denominator_bar)},
          {"phi_1", NumberOrNull(u.phi_1)},
          {"phi_2", NumberOrNull(u.phi_2)},
          {"phi_3", NumberOrNull(u.phi_3)},
          {"phi_4", NumberOrNull(u.phi_4)},
          {"phi_5", NumberOrNull(u.phi_5)},
          {"phi_6", NumberOrNull(u.phi_6)},
          {"phi_7", NumberOrNull(u.phi_7)},
          {"phi_8", NumberOrNull(u.phi_8)}};
}

}  // namespace

json CertificateToJson(const Problem& problem, const theory::CertificationReport& r,
                       const std::string& problem_file) {
  const theory::BoundsReport& b = r.bounds;
  json Ts = json::array(), Ts_max = json::array(), Ts_max_actuator = json::array();
  json Ts_max_petm_c = json::array(), binding = json::array();
  json phi8 = json::array(), ultimate = json::array();
  for (const theory::FollowerBounds& f : b.followers) {
    Ts.push_back(NumberOrNull(f.Ts));
    Ts_max.push_back(NumberOrNull(f.Ts_max));
    Ts_max_actuator.push_back(NumberOrNull(f.Ts_max_actuator));
    Ts_max_petm_c.push_back(NumberOrNull(f.Ts_max_petm_c));
    binding.push_back(f.petm_c_binding.empty() ? json(nullptr) : json(f.petm_c_binding));
    phi8.push_back(f.phi.meaningful ? NumberOrNull(f.phi.phi_8) : json(nullptr));
    ultimate.push_back(UltimateBoundToJson(f.phi));
  }
  json assumptions = json::array(), bounds = json::array(), failures = json::array();
  for (const theory::Check& c : r.assumptions.checks) assumptions.push_back(CheckToJson(c, false));
  for (const theory::Check& c : b.checks) bounds.push_back(CheckToJson(c, true));
  for (const theory::Check& c : r.Failures()) failures.push_back(c.message);

  json out = {{"problem", problem_file.empty() ? json(nullptr) : json(problem_file)},
              {"certified", r.certified},
              {"verdict", r.BriefReport()},
              {"petm_c", b.petm_c},
              {"mu_max", NumberOrNull(b.mu_max)},
              {"T", NumberOrNull(b.T)},
              {"T_max", NumberOrNull(b.T_max)},
              {"T_margin_percent", NumberOrNull(100.0 * (1.0 - b.T / b.T_max))},
              {"T_max_path", b.T_method.empty() ? json(nullptr) : json(theory::ToString(b.T_path))},
              {"T_max_method", b.T_method.empty() ? json(nullptr) : json(b.T_method)},
              {"T_max_lyapunov_residual", NumberOrNull(b.T_lyapunov_residual)},
              {"Ts", Ts},
              {"Ts_max", Ts_max},
              {"Ts_max_actuator", Ts_max_actuator},
              {"Ts_max_petm_c", Ts_max_petm_c},
              {"Ts_max_petm_c_binding", binding},
              {"theory",
               {{"epsilon", problem.theory.epsilon},
                {"zeta1", problem.theory.zeta1},
                {"zeta2", NumberOrNull(b.zeta2)},
                {"zeta2_derived", problem.theory.derive_zeta2},
                {"zeta3", problem.theory.zeta3},
                {"phi_reading", theory::ToString(b.reading)}}},
              {"assumptions", assumptions},
              {"bounds", bounds},
              {"failures", failures}};
  if (b.petm_c) {
    out["phi8"] = phi8;
    out["phi8_max"] = NumberOrNull(b.phi8_max);
    out["ultimate_bound"] = ultimate;
  }
  // Numerics beside the theory: the RK4 step simulate would diverge at
  // (core::StepSizeWarning; null when the step fits).
  const std::string step = StepSizeWarning(problem);
  out["step_warning"] = step.empty() ? json() : json(step);
  // Every warning of the design, the step's first (DesignWarnings).
  out["warnings"] = DesignWarnings(problem, r);
  return out;
}

std::vector<std::string> DesignWarnings(const Problem& problem,
                                        const theory::CertificationReport& certificate,
                                        const SimulationResult* simulation) {
  std::vector<std::string> out;
  if (std::string step = StepSizeWarning(problem); !step.empty()) out.push_back(std::move(step));
  out.insert(out.end(), certificate.warnings.begin(), certificate.warnings.end());
  if (simulation != nullptr)
    for (const RoundOffWarning& w : simulation->warnings) out.push_back(w.Message());
  return out;
}

theory::PhiReading ParsePhiReading(const std::string& name, const std::string& path) {
  std::string expected;  // "paper", "printed" or "derived"
  const std::size_t n = std::size(theory::kPhiReadings);
  for (std::size_t k = 0; k < n; ++k) {
    const theory::PhiReading reading = theory::kPhiReadings[k];
    if (name == theory::ToString(reading)) return reading;
    expected += (k == 0 ? "" : k + 1 == n ? " or " : ", ");
    expected += std::string("\"") + theory::ToString(reading) + "\"";
  }
  throw InputError(path, "expected " + expected + ", got \"" + name + "\"");
}

}  // namespace petune::objectives
