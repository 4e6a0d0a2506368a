#include "petune/objectives/units.hpp"

#include <array>
#include <cctype>
#include <utility>

#include "petune/core/metric_table.hpp"
#include "petune/objectives/design_quantities.hpp"

namespace petune::objectives {
namespace {

using Entry = std::pair<std::string_view, std::string_view>;

// Exact names: design numbers, parameterisations, file columns (metrics are
// the metric table's).
constexpr std::array<Entry, 42> kUnits{{
    {"min_inter_event", "s"},  // the family of min_inter_event_<channel>
    // Design numbers (eq:5, eq:9, eq:17-2, eq:26-1-1-1) and periods.
    {"mu1", "1"},
    {"mu2", "1"},
    {"kappa", "1"},
    {"iota_S", "1/s"},  // on ‖S_hat − S‖, whose entries are rates
    {"gamma_S", "1/s"},
    {"iota_S_bar", "1/s"},
    {"iota_v", "state"},
    {"gamma_v", "1/s"},
    {"iota_v_bar", "state"},
    {"iota_psi", "output"},
    {"gamma_psi", "1/s"},
    {"iota_psi_bar", "output"},
    {"iota_omega", "input"},
    {"gamma_omega", "1/s"},
    {"iota_omega_bar", "input"},
    {"sigma", "1"},
    {"rho", "1"},
    {"T", "s"},
    {"Ts", "s"},
    {"T_max", "s"},
    {"Ts_max", "s"},
    {"horizon", "s"},
    {"T_fraction", "1"},
    {"Ts_fraction", "1"},
    {"K_poles", "1/s"},
    {"L_poles", "1/s"},
    {"K_lqr", "1"},
    {"L_kalman", "1"},
    {"K", "input/state"},
    {"L", "1/s"},
    // Columns.
    {"t", "s"},
    {"channel", "text"},
    {"follower", "index"},
    {"index", "index"},
    {"id", "index"},
    {"status", "text"},
    {"reason", "text"},
    {"objective", "1"},
    {"wall_time", "s"},
    {"knee", "1"},
    {"feasible", "1"},  // evaluations.csv: 1 when ok and within every constraint
}};
// hypervolume.csv's columns: the hypervolume's unit is the product of the
// objectives' units, which the file does not know.
constexpr std::array<Entry, 5> kHypervolume{
    {{"generation", "index"},
     {"evaluations", "count"},
     {"front_size", "count"},
     {"hypervolume", "product of the objectives' units"},
     {"hypervolume_default_rule", "product of the objectives' units"}}};

bool AllDigits(std::string_view s) {
  if (s.empty()) return false;
  for (const char c : s)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  return true;
}

}  // namespace

std::string UnitOf(std::string_view name) {
  // Metrics, from the metric table (per-channel and per-follower names too).
  if (const MetricDefinition* d = ParseMetricName(name).definition; d != nullptr)
    return std::string(d->unit);
  for (const auto& [key, unit] : kUnits)
    if (key == name) return std::string(unit);
  // Design quantities (K_norm, K_abscissa, ...; T and Ts are kUnits' too).
  for (const DesignQuantityDefinition& d : DesignQuantityTable())
    if (d.name == name) return std::string(d.unit);
  for (const auto& [key, unit] : kHypervolume)
    if (key == name) return std::string(unit);
  // A design quantity over every follower: max(NAME), min(NAME).
  if (name.size() > 5 && (name.substr(0, 4) == "max(" || name.substr(0, 4) == "min(") &&
      name.back() == ')')
    return UnitOf(name.substr(4, name.size() - 5));
  // Tuning variables: NAME, NAME.i, NAME[w], NAME.i[w].
  std::string_view base = name;
  if (const auto bracket = base.find('['); bracket != std::string_view::npos)
    base = base.substr(0, bracket);
  if (const auto dot = base.find('.'); dot != std::string_view::npos) {
    if (!AllDigits(base.substr(dot + 1))) return "";
    base = base.substr(0, dot);
  }
  if (base != name) return UnitOf(base);
  // Constraint values g0, g1, ...: normalised by their limits.
  if (name.size() > 1 && name[0] == 'g' && AllDigits(name.substr(1))) return "1";
  // trajectories.csv: v_k (leader), r<i>_k, y<i>_k, e<i>_k (output), u<i>_k
  // (input), e<i>_norm.
  if (name.size() > 2 && name.substr(0, 2) == "v_" && AllDigits(name.substr(2))) return "state";
  const auto underscore = name.find('_');
  if (underscore != std::string_view::npos && underscore > 1 &&
      AllDigits(name.substr(1, underscore - 1))) {
    const std::string_view tail = name.substr(underscore + 1);
    const char kind = name[0];
    if (kind == 'e' && tail == "norm") return "output";
    if (AllDigits(tail)) {
      if (kind == 'r' || kind == 'y' || kind == 'e') return "output";
      if (kind == 'u') return "input";
    }
  }
  return "";
}

}  // namespace petune::objectives
