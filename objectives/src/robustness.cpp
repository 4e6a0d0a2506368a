#include "petune/objectives/robustness.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <new>

#include "petune/core/errors.hpp"
#include "petune/core/metric_table.hpp"
#include "petune/core/simulator.hpp"
#include "petune/core/thread_pool.hpp"
#include "petune/objectives/internal/format.hpp"
#include "petune/objectives/units.hpp"

namespace petune::objectives {
namespace {

constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();

// One scenario: simulated on its plant, certified on it (as if the
// controller knew the plant, objectives::PlantAsModel) unless every
// scenario has the model's system (`shared_margins`).
objectives::Evaluation EvaluateScenario(const Problem& scenario,
                                        const objectives::MetricValues* shared_margins,
                                        const std::atomic<bool>* cancel) {
  objectives::MetricsOptions options;
  options.theory_margins = false;
  objectives::Evaluation e;
  try {
    RunOptions run{false, false};
    run.cancel = cancel;
    const SimulationResult result = Simulator(scenario).Simulate(run);
    e = objectives::EvaluateResult(scenario, result, options);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const Cancelled&) {
    throw;
  } catch (const std::exception& error) {
    e = objectives::FailedEvaluation(scenario, objectives::EvaluationStatus::kInvalid, error.what(),
                                     options);
  }
  const objectives::MetricValues margins =
      shared_margins != nullptr ? *shared_margins
                                : objectives::TheoryMargins(objectives::PlantAsModel(scenario));
  for (const auto& [name, value] : margins) e.metrics[name] = value;
  return e;
}

// Report text: four digits, "-" where undefined.
// The robustness summary line: four digits, "-" where no scenario converged.
std::string FourDigits(double x) { return std::isnan(x) ? "-" : internal::FormatNumber(x, "%.4g"); }

std::string LevelKey(double q) { return internal::FormatNumber(q, "%g"); }

}  // namespace

bool RobustnessOptions::IsValid(std::string* error) const {
  if (threads < 0 || threads > ThreadPool::kMaxThreads) {
    *error = "threads must lie in [0, " + std::to_string(ThreadPool::kMaxThreads) + "]";
    return false;
  }
  if (levels.empty()) {
    *error = "levels: at least one quantile level is needed";
    return false;
  }
  for (double q : levels) {
    if (!(q >= 0 && q <= 1)) {
      *error = "levels must lie in [0, 1]";
      return false;
    }
  }
  return true;
}

std::vector<std::string> RobustnessMetricNames() {
  std::vector<std::string> names;
  for (const MetricName& n : ExpandMetricNames(0, false))
    if (n.definition->source == MetricSource::kSimulation) names.push_back(n.name);
  return names;
}

RobustnessSummary StudyRobustness(const Problem& design,
                                  const objectives::ScenarioOptions& scenarios,
                                  const RobustnessOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("robustness", error);
  if (!scenarios.IsValid(&error)) throw InputError("scenarios", error);
  const std::vector<Problem> problems = objectives::MakeScenarios(design, scenarios);

  RobustnessSummary s;
  s.levels = options.levels;
  s.scenarios.resize(problems.size());
  // Initial states alone do not change the certificate: compute it once.
  objectives::MetricValues design_margins;
  const objectives::MetricValues* shared = nullptr;
  if (!scenarios.PerturbsSystem()) {
    design_margins = objectives::TheoryMargins(design);
    shared = &design_margins;
  }
  ThreadPool pool(options.threads);
  // Batches so that progress and cancellation are seen while it runs.
  const std::size_t batch = std::max<std::size_t>(16, 4 * static_cast<std::size_t>(pool.size()));
  for (std::size_t start = 0; start < problems.size(); start += batch) {
    if (options.cancel != nullptr && options.cancel->load())
      throw Cancelled("robustness study cancelled");
    const std::size_t n = std::min(batch, problems.size() - start);
    pool.ParallelFor(n, [&](std::size_t k) {
      s.scenarios[start + k].index = static_cast<int>(start + k);
      s.scenarios[start + k].evaluation =
          EvaluateScenario(problems[start + k], shared, options.cancel);
    });
    if (options.progress)
      options.progress(static_cast<std::int64_t>(start + n),
                       static_cast<std::int64_t>(problems.size()));
  }

  s.worst_margin_T = s.worst_margin_Ts = std::numeric_limits<double>::infinity();
  int ok = 0;
  for (const ScenarioOutcome& o : s.scenarios) {
    const objectives::Evaluation& e = o.evaluation;
    ++s.status_counts[objectives::EvaluationStatusName(e.status)];
    if (e.status == objectives::EvaluationStatus::kOk) ++ok;
    if (e.metrics.at(MetricKey(MetricId::kCertified)) == 1.0) ++s.certified;
    if (e.metrics.at(MetricKey(MetricId::kMarginT)) < s.worst_margin_T) {
      s.worst_margin_T = e.metrics.at(MetricKey(MetricId::kMarginT));
      s.worst_margin_T_scenario = o.index;
    }
    if (e.metrics.at(MetricKey(MetricId::kMarginTs)) < s.worst_margin_Ts) {
      s.worst_margin_Ts = e.metrics.at(MetricKey(MetricId::kMarginTs));
      s.worst_margin_Ts_scenario = o.index;
    }
  }
  s.converged_share = static_cast<double>(ok) / static_cast<double>(s.scenarios.size());

  for (const std::string& name : RobustnessMetricNames()) {
    MetricDistribution d;
    d.name = name;
    std::vector<double> values;
    for (const ScenarioOutcome& o : s.scenarios) {
      const double v = internal::MetricOrNaN(o.evaluation.metrics, name);
      if (std::isnan(v)) {
        ++d.undefined;
      } else {
        values.push_back(v);
      }
    }
    d.defined = static_cast<int>(values.size());
    d.mean = kNoValue;
    if (!values.empty()) {
      double sum = 0.0;
      for (double v : values) sum += v;
      d.mean = sum / static_cast<double>(values.size());
    }
    for (double q : options.levels) d.quantiles.push_back(objectives::Quantile(values, q));
    s.metrics.push_back(std::move(d));
  }
  return s;
}

std::string RobustnessSummary::BriefReport() const {
  const auto quantile = [&](const std::string& name, double level) {
    for (const MetricDistribution& d : metrics) {
      if (d.name != name) continue;
      for (std::size_t k = 0; k < levels.size(); ++k)
        if (levels[k] == level) return d.quantiles[k];
    }
    return kNoValue;
  };
  const std::size_t n = scenarios.size();
  // Counts "of n" (issue 27, item 6: "2.439 % converged, 41 certified" left
  // open of how many, and what "certified" meant).
  const auto converged =
      static_cast<long long>(std::llround(converged_share * static_cast<double>(n)));
  std::string out = std::to_string(n) + " scenarios: " + std::to_string(converged) + " of " +
                    std::to_string(n) + " converged (" + FourDigits(100.0 * converged_share) +
                    " %), " + std::to_string(certified) + " of " + std::to_string(n) +
                    " certified (the paper's bounds hold for the scenario's own plant)";
  out += "; messages median " + FourDigits(quantile(MetricKey(MetricId::kMessages), 0.5)) +
         ", 95 % " + FourDigits(quantile(MetricKey(MetricId::kMessages), 0.95)) +
         "; convergence_time median " +
         FourDigits(quantile(MetricKey(MetricId::kConvergenceTime), 0.5)) + " s, 95 % " +
         FourDigits(quantile(MetricKey(MetricId::kConvergenceTime), 0.95)) +
         " s (converged scenarios)";
  return out;
}

nlohmann::json RobustnessToJson(const RobustnessSummary& s) {
  using internal::NumberOrNull;
  nlohmann::json j;
  j["format"] = "petune-robustness-1";
  j["scenarios"] = s.scenarios.size();
  j["status_counts"] = s.status_counts;
  j["converged_share"] = s.converged_share;
  j["certified"] = s.certified;
  j["worst_margin_T"] = {{"value", NumberOrNull(s.worst_margin_T)},
                         {"scenario", s.worst_margin_T_scenario}};
  j["worst_margin_Ts"] = {{"value", NumberOrNull(s.worst_margin_Ts)},
                          {"scenario", s.worst_margin_Ts_scenario}};
  j["levels"] = s.levels;
  nlohmann::json metrics = nlohmann::json::object();
  for (const MetricDistribution& d : s.metrics) {
    nlohmann::json m;
    m["unit"] = objectives::UnitOf(d.name);
    m["defined"] = d.defined;
    m["undefined"] = d.undefined;
    m["mean"] = NumberOrNull(d.mean);
    nlohmann::json q = nlohmann::json::object();
    for (std::size_t k = 0; k < s.levels.size(); ++k)
      q[LevelKey(s.levels[k])] = NumberOrNull(d.quantiles[k]);
    m["quantiles"] = q;
    metrics[d.name] = m;
  }
  j["metrics"] = metrics;
  nlohmann::json failures = nlohmann::json::array();
  for (const ScenarioOutcome& o : s.scenarios)
    if (o.evaluation.status != objectives::EvaluationStatus::kOk)
      failures.push_back({{"scenario", o.index},
                          {"status", objectives::EvaluationStatusName(o.evaluation.status)},
                          {"reason", o.evaluation.reason}});
  j["not_ok"] = failures;
  return j;
}

std::string ScenariosCsv(const RobustnessSummary& s) {
  std::string out = "scenario,status";
  std::vector<std::string> columns;
  for (const MetricDistribution& d : s.metrics) columns.push_back(d.name);
  for (MetricId id : {MetricId::kCertified, MetricId::kMarginT, MetricId::kMarginTs})
    columns.push_back(MetricKey(id));
  for (const std::string& c : columns) {
    out += ',';  // (appends, not operator+: GCC 12's -Wrestrict false positive)
    out += c;
  }
  out += "\n";
  for (const ScenarioOutcome& o : s.scenarios) {
    out += std::to_string(o.index);
    out += ',';
    out += objectives::EvaluationStatusName(o.evaluation.status);
    for (const std::string& c : columns) {
      out += ',';
      out += internal::FormatNumber(internal::MetricOrNaN(o.evaluation.metrics, c), "%.17g");
    }
    out += "\n";
  }
  return out;
}

}  // namespace petune::objectives
