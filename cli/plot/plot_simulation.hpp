// The figures of a simulate directory: its data as read for them
// (plot_simulation_data.cpp), the signal figures (outputs, inputs, errors:
// plot_signals.cpp) and the event figures (events, inter_event:
// plot_events.cpp).
#pragma once

#include <array>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "plot_files.hpp"
#include "petune/core/channels.hpp"
#include "plots.hpp"

namespace petune::cli::plots {

// Column indices (0-based) of one follower in trajectories.csv, by component.
struct FollowerColumns {
  std::vector<int> r, y, e, u;
  int e_norm = -1;
};

// Channel names as written in events.csv (petune::ChannelName), the derived
// per-channel files and what each channel carries: the channel table's.
inline std::string ChannelLabel(int channel) { return std::string(Channels()[channel].name); }
inline std::string ChannelFile(int channel) {
  return "events_" + std::string(Channels()[channel].file_key) + ".csv";
}

// times[channel][follower - 1], sorted.
using EventTimes = std::array<std::vector<std::vector<double>>, kChannelCount>;

// Sampling periods: design.T and design.followers[i].Ts.
struct Sampling {
  std::optional<double> T;
  std::vector<std::optional<double>> Ts;  // per follower
};

struct SimulationData {
  std::filesystem::path dir;
  Csv trajectories;
  std::vector<FollowerColumns> followers;
  EventTimes events;
  Sampling sampling;
  double tolerance = std::numeric_limits<double>::quiet_NaN();  // none in summary.json
  std::optional<double> convergence_time;
  double t_end = 0.0;
};

// Reads trajectories.csv, events.csv, summary.json and problem.json of `dir`.
// Throws petune::InputError when one is missing or malformed.
SimulationData ReadSimulationData(const std::filesystem::path& dir);

int N(const SimulationData& d);  // number of followers

// Largest number of components of a signal across followers.
int Components(const SimulationData& d, std::vector<int> FollowerColumns::*signal);

// Whether column a equals column b on every row.
bool SameColumn(const SimulationData& d, int a, int b);

// Time-series figure with one panel per component of `signal` (y or u).
std::string SignalFigure(const SimulationData& d, const FigureContext& context,
                         const std::string& figure, std::vector<int> FollowerColumns::*signal,
                         const std::string& title, const std::string& ylabel, bool reference);

// e_i (one panel per output component, with ±tolerance) and |e_i| (log).
std::string ErrorsFigure(const SimulationData& d, const FigureContext& context);

// The channels with at least one trigger.
std::vector<int> ChannelsWithEvents(const SimulationData& d);

std::string EventsFigure(const SimulationData& d, const FigureContext& context);
std::string InterEventFigure(const SimulationData& d, const FigureContext& context);

// events_petm_<x>.csv: follower, t, inter_event.
std::string ChannelEventsCsv(const SimulationData& d, int channel);

}  // namespace petune::cli::plots
