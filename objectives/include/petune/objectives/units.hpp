// The units of petune's output names (docs/library.md, "Units"): metrics,
// the columns of trajectories.csv, events.csv, history.csv, front.csv and
// hypervolume.csv, and tuning parameters ("K_poles.1[0]" is K_poles). Units
// are "s", "1/s", "count", "1" (dimensionless), "index", "text", and the
// problem's own "output" (of e_i, y_mi, r_i), "input" (of u_i) and "state"
// (of the leader's v), with products such as "output^2*s".
#pragma once

#include <string>
#include <string_view>

namespace petune::objectives {

// The unit of a name; "" when petune does not know the name.
std::string UnitOf(std::string_view name);

}  // namespace petune::objectives
