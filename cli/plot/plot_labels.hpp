// Units and axis labels of the metrics in the figures.
#pragma once

#include <string>

namespace petune::cli::plots {

// The unit of a metric, for products of objectives (hypervolume).
std::string Unit(const std::string& metric);

// An axis label naming a metric and its unit.
std::string AxisLabel(const std::string& metric);

}  // namespace petune::cli::plots
