// The certificate of a design as JSON: the theory's checks and bounds
// (theory::Certify) in the one form that `petune check --json` prints and
// petune.check() returns in Python.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "petune/core/model.hpp"
#include "petune/core/simulator.hpp"
#include "petune/theory/theory.hpp"

namespace petune::objectives {

// The object of `petune check --json`: "problem" (`problem_file`, null when
// empty), "certified", "verdict" (the brief report), "petm_c", "mu_max",
// "T", "T_max", "T_margin_percent", the per-follower "Ts", "Ts_max",
// "Ts_max_actuator", "Ts_max_petm_c", "Ts_max_petm_c_binding", the "theory"
// settings, the "assumptions" and "bounds" checks (name, follower, passed,
// required, value, limit, label, message; bounds also margin_percent), the
// failed checks' messages ("failures") and, with PETM-C, "phi8",
// "phi8_max" and the "ultimate_bound" terms; "step_warning", the RK4 step
// `simulate` would diverge at (StepSizeWarning; null when it fits), and
// "warnings", every warning of the design (DesignWarnings).
// Non-finite numbers are null.
nlohmann::json CertificateToJson(const Problem& problem, const theory::CertificationReport& report,
                                 const std::string& problem_file = "");

// Everything a user should be warned of about one design, one line each,
// as `check` and `simulate` print them after "warning:" (issue 27, items 3
// and 4): the RK4 step `simulate` would diverge at (StepSizeWarning), the
// theory's warnings (CertificationReport::warnings: PETM-A thresholds that
// decay faster than the observer can follow) and, given a simulation of the
// design, its thresholds below round-off (RoundOffWarning). tune's
// report.md and summary.json, `petune plot` and Python's results list the
// same for the designs they return. CertificateToJson's "warnings" is this
// list without a simulation.
std::vector<std::string> DesignWarnings(const Problem& problem,
                                        const theory::CertificationReport& certificate,
                                        const SimulationResult* simulation = nullptr);

// "paper", "printed" or "derived" (`--phi-reading`); InputError naming
// `path` otherwise.
theory::PhiReading ParsePhiReading(const std::string& name, const std::string& path);

}  // namespace petune::objectives
