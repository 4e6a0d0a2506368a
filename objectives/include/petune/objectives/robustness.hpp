// A Monte-Carlo robustness study of one design (docs/robustness.md): the
// design simulated on every scenario of a scenario set (perturbed initial
// states, leader states, plants; objectives::ScenarioOptions), each
// scenario certified on its own plant, and the distribution of every
// network-level metric over the scenarios.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "petune/core/model.hpp"
#include "petune/objectives/metrics.hpp"

namespace petune::objectives {

struct RobustnessOptions {
  // Worker threads (0: all cores); each scenario is one simulation and its
  // result depends on the scenario alone, so any count gives the same study.
  int threads = 0;
  // The quantile levels of every metric's distribution.
  std::vector<double> levels{0.0, 0.05, 0.25, 0.5, 0.75, 0.95, 1.0};
  // Called after each batch of scenarios with (done, total); may be empty.
  std::function<void(std::int64_t, std::int64_t)> progress;
  // Set (e.g. by a signal) to stop: Study throws petune::Cancelled.
  const std::atomic<bool>* cancel = nullptr;

  bool IsValid(std::string* error) const;
};

// One scenario's outcome: its evaluation (status, metrics, certificate of
// its own plant: certified, margin_T, margin_Ts).
struct ScenarioOutcome {
  int index = 0;  // 0 is the nominal scenario when included
  objectives::Evaluation evaluation;
};

// A metric's distribution over the scenarios where it is defined (NaN
// values, "not converged" or "no trigger", are counted, not ranked).
struct MetricDistribution {
  std::string name;
  int defined = 0;                // scenarios where the metric has a value
  int undefined = 0;              // scenarios where it is NaN
  double mean = 0.0;              // of the defined values (NaN when none)
  std::vector<double> quantiles;  // at RobustnessOptions::levels (type 7), NaN when none
};

struct RobustnessSummary {
  std::vector<double> levels;
  std::vector<ScenarioOutcome> scenarios;
  std::vector<MetricDistribution> metrics;   // network-level simulation metrics, table order
  std::map<std::string, int> status_counts;  // "ok", "not_converged", ...
  double converged_share = 0.0;              // share of scenarios with status ok
  int certified = 0;                         // scenarios whose plant the theory certifies
  // The smallest certificate margins and the scenarios they come from.
  double worst_margin_T = 0.0, worst_margin_Ts = 0.0;
  int worst_margin_T_scenario = -1, worst_margin_Ts_scenario = -1;

  // One paragraph: scenarios, converged share, certified count, medians and
  // 95 % quantiles of messages and convergence time.
  std::string BriefReport() const;
};

// The metrics a study reports (network-level rows of the metric table that
// come from the simulation).
std::vector<std::string> RobustnessMetricNames();

// The study. Throws InputError for invalid options or scenario settings,
// Cancelled when options.cancel is set.
RobustnessSummary StudyRobustness(const Problem& design,
                                  const objectives::ScenarioOptions& scenarios,
                                  const RobustnessOptions& options = {});

// robustness.json (format "petune-robustness-1"): counts, shares, worst
// margins with their scenarios, and per metric its unit, defined/undefined
// counts, mean and quantiles ({"0.5": value, ...}); NaN is null.
nlohmann::json RobustnessToJson(const RobustnessSummary& summary);
// scenarios.csv: one row per scenario (index, status, every network-level
// metric, certified, margin_T, margin_Ts; "nan" where undefined).
std::string ScenariosCsv(const RobustnessSummary& summary);

}  // namespace petune::objectives
