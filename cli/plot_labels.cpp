#include "plot_labels.hpp"

namespace petune::cli::plots {

std::string Unit(const std::string& metric) {
  if (metric == "messages") return "messages";
  if (metric.rfind("events_", 0) == 0) return "triggers";
  if (metric == "convergence_time") return "s";
  if (metric == "final_error") return "output units";
  return metric;
}

std::string AxisLabel(const std::string& metric) {
  if (metric == "convergence_time") return "convergence time [s]";
  if (metric == "messages") return "messages [count]";
  if (metric == "final_error") return "final error max_i |e_i| [output units]";
  return metric;
}

}  // namespace petune::cli::plots
