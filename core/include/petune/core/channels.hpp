// The trigger channels of the PET controller, one table (docs/design.md §1,
// docs/extending.md "Adding a trigger mechanism"). Every per-channel array
// (event counts, metric names, CSV files, figure rows, round-off hints) is
// sized and named from this table; the simulator's per-channel decisions are
// the functions of core/src/trigger/channel_checks.hpp, called in the table's
// order.
#pragma once

#include <array>
#include <string_view>

#include "petune/core/model.hpp"

namespace petune {

enum class Channel { kA = 0, kB = 1, kC = 2 };  // PETM-A, PETM-B, PETM-C
inline constexpr int kChannelCount = 3;

struct ChannelInfo {
  Channel channel;
  std::string_view name;        // "PETM-A": tables, messages, figure titles
  std::string_view key;         // "a": metric names events_a, min_inter_event_a, events_a.<i>
  std::string_view file_key;    // "petm_a": summary.json's events object, events_petm_a.csv
  std::string_view link;        // what it samples and who receives it
  std::string_view role;        // short form of link for figure titles
  std::string_view row_label;   // its row in simulate's readable count table
  std::string_view thresholds;  // the design parameters of its threshold (eq. labels)
  std::string_view counting;    // how a trigger counts toward "messages" (Table 1)
  std::string_view floor_hint;  // what to set when its threshold falls below round-off
  // Sampled at T (PETM-A) or at the follower's own 𝒯^i (PETM-B, PETM-C).
  bool sampled_at_T;
  // Whether the design uses the channel at all (PETM-C only with petm_c).
  bool (*active)(const Design& design);
};

// The channels in the order the simulator checks them at one instant.
const std::array<ChannelInfo, kChannelCount>& Channels();
const ChannelInfo& Info(Channel channel);
const char* ChannelName(Channel channel);  // "PETM-A", ...
// The sampling period of `channel` for follower i (0-based).
double ChannelPeriod(Channel channel, const Design& design, int i);
// The channel's loss probability per delivery (loss_a, loss_b, loss_c) and
// delay bound in s (delay_a, delay_b, delay_c) of SimulationOptions.
double LossProbability(Channel channel, const SimulationOptions& options);
double DelayBound(Channel channel, const SimulationOptions& options);

}  // namespace petune
