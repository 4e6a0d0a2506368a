// Axis labels and units of the figures, from the metric table
// (petune/core/metric_table.hpp); names that are not metrics stay as they are.
#include "plot_labels.hpp"

#include "petune/core/metric_table.hpp"

namespace petune::cli::plots {

std::string Unit(const std::string& metric) {
  const MetricName name = ParseMetricName(metric);
  return name.definition == nullptr ? metric : std::string(name.definition->unit);
}

std::string AxisLabel(const std::string& metric) {
  const MetricName name = ParseMetricName(metric);
  if (name.definition == nullptr) return metric;
  return MetricLabel(name) + " [" + std::string(name.definition->unit) + "]";
}

}  // namespace petune::cli::plots
