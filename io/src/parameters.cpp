#include "petune/io/parameters.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstddef>

#include "petune/io/choices.hpp"

namespace petune::io {
namespace {

using Scope = ParameterScope;
using Kind = ParameterKind;

// The single table. Order: docs/design.md §5's list, then the extras.
const std::array<Parameter, 48> kParameters = {{
    {.name = "mu1",
     .scope = Scope::kDesignShared,
     .kind = Kind::kNumber,
     .description = "distributed observer gain for S (eq:5-1-1), > 0",
     .design_number = &Design::mu1},
    {.name = "mu2",
     .scope = Scope::kDesignShared,
     .kind = Kind::kNumber,
     .description = "distributed observer gain for v (eq:6-1), > 0",
     .design_number = &Design::mu2},
    {.name = "kappa",
     .scope = Scope::kDesignShared,
     .kind = Kind::kNumber,
     .description = "adaptive regulator-solution gain (eq:5), > 0",
     .design_number = &Design::kappa},
    {.name = "iota_S",
     .scope = Scope::kPerFollower,
     .kind = Kind::kNumber,
     .description = "PETM-A threshold on S_hat (eq:9), >= 0",
     .follower_number = &FollowerDesign::iota_S},
    {.name = "gamma_S",
     .scope = Scope::kPerFollower,
     .kind = Kind::kNumber,
     .description = "PETM-A decay rate for S_hat (eq:9), >= 0",
     .follower_number = &FollowerDesign::gamma_S},
    {.name = "iota_v",
     .scope = Scope::kPerFollower,
     .kind = Kind::kNumber,
     .description = "PETM-A threshold on v_hat (eq:10-3), >= 0",
     .follower_number = &FollowerDesign::iota_v},
    {.name = "gamma_v",
     .scope = Scope::kPerFollower,
     .kind = Kind::kNumber,
     .description = "PETM-A decay rate for v_hat (eq:10-3), >= 0",
     .follower_number = &FollowerDesign::gamma_v},
    {.name = "iota_S_bar",
     .scope = Scope::kPerFollower,
     .kind = Kind::kNumber,
     .description = "PETM-A threshold floor for S_hat (eq:9 + floor, as eq:17-2-1), >= 0",
     .follower_number = &FollowerDesign::iota_S_bar},
    {.name = "iota_v_bar",
     .scope = Scope::kPerFollower,
     .kind = Kind::kNumber,
     .description = "PETM-A threshold floor for v_hat (eq:10-3 + floor, as eq:17-2-1), >= 0",
     .follower_number = &FollowerDesign::iota_v_bar},
    {.name = "iota_psi",
     .scope = Scope::kPerFollower,
     .kind = Kind::kNumber,
     .description = "PETM-B threshold (eq:17-2), >= 0",
     .follower_number = &FollowerDesign::iota_psi},
    {.name = "gamma_psi",
     .scope = Scope::kPerFollower,
     .kind = Kind::kNumber,
     .description = "PETM-B decay rate (eq:17-2), >= 0",
     .follower_number = &FollowerDesign::gamma_psi},
    {.name = "iota_psi_bar",
     .scope = Scope::kPerFollower,
     .kind = Kind::kNumber,
     .description = "PETM-B threshold floor (eq:17-2-1), >= 0",
     .follower_number = &FollowerDesign::iota_psi_bar},
    {.name = "petm_c",
     .scope = Scope::kDesignShared,
     .kind = Kind::kBoolean,
     .description = "event-trigger the controller-to-actuator channel (eq:10-2)",
     .design_flag = &Design::petm_c},
    {.name = "iota_omega",
     .scope = Scope::kPerFollower,
     .kind = Kind::kNumber,
     .description = "PETM-C threshold (eq:26-1-1-1-1), >= 0",
     .follower_number = &FollowerDesign::iota_omega},
    {.name = "gamma_omega",
     .scope = Scope::kPerFollower,
     .kind = Kind::kNumber,
     .description = "PETM-C decay rate (eq:26-1-1-1-1), >= 0",
     .follower_number = &FollowerDesign::gamma_omega},
    {.name = "iota_omega_bar",
     .scope = Scope::kPerFollower,
     .kind = Kind::kNumber,
     .description = "PETM-C threshold floor (eq:26-1-1-1-1), >= 0",
     .follower_number = &FollowerDesign::iota_omega_bar},
    {.name = "T",
     .scope = Scope::kDesignShared,
     .kind = Kind::kNumber,
     .description = "PETM-A sampling period in s (eq:10-1), > 0",
     .design_number = &Design::T},
    {.name = "sigma",
     .scope = Scope::kPerFollower,
     .kind = Kind::kNumber,
     .description = "weight of Fm v_bar in psi (eq:12), >= 0",
     .follower_number = &FollowerDesign::sigma},
    {.name = "rho",
     .scope = Scope::kPerFollower,
     .kind = Kind::kNumber,
     .description = "weight of F v_bar in psi (eq:12), >= 0; 0 when ne != ny",
     .follower_number = &FollowerDesign::rho},
    {.name = "Ts",
     .scope = Scope::kPerFollower,
     .kind = Kind::kNumber,
     .description = "sensor/actuator sampling period in s (eq:16-1), > 0",
     .follower_number = &FollowerDesign::Ts},
    {.name = "K",
     .scope = Scope::kPerFollower,
     .kind = Kind::kMatrix,
     .description = "state-feedback gain, m x n, A + B K Hurwitz (eq:12-2)",
     .follower_matrix = &FollowerDesign::K},
    {.name = "L",
     .scope = Scope::kPerFollower,
     .kind = Kind::kMatrix,
     .description = "observer gain, n x ny, A + L Cm Hurwitz (eq:11)",
     .follower_matrix = &FollowerDesign::L},
    {.name = "horizon",
     .scope = Scope::kSimulation,
     .kind = Kind::kNumber,
     .description = "simulated time in s, > 0",
     .simulation_number = &SimulationOptions::horizon},
    {.name = "trigger_rule",
     .scope = Scope::kSimulation,
     .kind = Kind::kChoice,
     .description = "how PETM-A combines its two tests (eq:26)",
     .choices = kChoiceNames<TriggerRule>},
    {.name = "observer_input",
     .scope = Scope::kSimulation,
     .kind = Kind::kChoice,
     .description = "what drives x_hat under PETM-C: held input or omega (eq:11)",
     .choices = kChoiceNames<ObserverInput>},
    {.name = "epsilon",
     .scope = Scope::kTheory,
     .kind = Kind::kNumber,
     .description = "constant of the ultimate bound phi_8 (eq:phi1), > 0",
     .theory_number = &TheoryOptions::epsilon},
    {.name = "zeta1",
     .scope = Scope::kTheory,
     .kind = Kind::kNumber,
     .description = "constant of the ultimate bound phi_8, > 0",
     .theory_number = &TheoryOptions::zeta1},
    {.name = "zeta2",
     .scope = Scope::kTheory,
     .kind = Kind::kNumber,
     .description = "bound on |v(tau_p) - v(t)| / Ts (eq:aa), >= 0",
     .theory_number = &TheoryOptions::zeta2},
    {.name = "zeta3",
     .scope = Scope::kTheory,
     .kind = Kind::kNumber,
     .description = "constant of the ultimate bound phi_8, > 0",
     .theory_number = &TheoryOptions::zeta3},
    {.name = "petm_b_signal",
     .scope = Scope::kSimulation,
     .kind = Kind::kChoice,
     .description = "what PETM-B monitors: psi (eq:17-2) or y_m (eq:17-2-2)",
     .choices = kChoiceNames<PetmBSignal>},
    {.name = "max_step",
     .scope = Scope::kSimulation,
     .kind = Kind::kNumber,
     .description = "largest RK4 step in s, > 0",
     .simulation_number = &SimulationOptions::max_step},
    {.name = "convergence_tol",
     .scope = Scope::kSimulation,
     .kind = Kind::kNumber,
     .description = "tolerance on max_i |e_i| for the convergence time, > 0",
     .simulation_number = &SimulationOptions::convergence_tol},
    {.name = "final_window",
     .scope = Scope::kSimulation,
     .kind = Kind::kNumber,
     .description = "window in s before the horizon for the final error, >= 0",
     .simulation_number = &SimulationOptions::final_window},
    {.name = "step_limit",
     .scope = Scope::kSimulation,
     .kind = Kind::kNumber,
     .description = "most RK4 steps a run may take (refused before it starts), >= 1",
     .simulation_number = &SimulationOptions::step_limit},
    {.name = "memory_limit",
     .scope = Scope::kSimulation,
     .kind = Kind::kNumber,
     .description = "most bytes a run may need (estimated, refused before it starts), >= 1",
     .simulation_number = &SimulationOptions::memory_limit},
    {.name = "measurement_noise",
     .scope = Scope::kSimulation,
     .kind = Kind::kNumber,
     .description = "noise on y_mi at the sensor instants: std. dev. or half-width, >= 0",
     .simulation_number = &SimulationOptions::measurement_noise},
    {.name = "noise_distribution",
     .scope = Scope::kSimulation,
     .kind = Kind::kChoice,
     .description = "distribution of the measurement noise, per component",
     .choices = kChoiceNames<NoiseDistribution>},
    {.name = "noise_seed",
     .scope = Scope::kSimulation,
     .kind = Kind::kNumber,
     .description = "seed of the measurement noise, an integer in [0, 2^53]",
     .simulation_number = &SimulationOptions::noise_seed},
    {.name = "loss_b",
     .scope = Scope::kSimulation,
     .kind = Kind::kNumber,
     .description = "probability that a PETM-B message (sensor to observer) is lost, [0, 1)",
     .simulation_number = &SimulationOptions::loss_b},
    {.name = "loss_c",
     .scope = Scope::kSimulation,
     .kind = Kind::kNumber,
     .description = "probability that a PETM-C message (controller to actuator) is lost, [0, 1)",
     .simulation_number = &SimulationOptions::loss_c},
    {.name = "loss_seed",
     .scope = Scope::kSimulation,
     .kind = Kind::kNumber,
     .description = "seed of the message losses, an integer in [0, 2^53]",
     .simulation_number = &SimulationOptions::loss_seed},
    {.name = "loss_a",
     .scope = Scope::kSimulation,
     .kind = Kind::kNumber,
     .description = "probability that one delivery of a PETM-A broadcast on a link j->i is lost, "
                    "[0, 1)",
     .simulation_number = &SimulationOptions::loss_a},
    {.name = "delay_a",
     .scope = Scope::kSimulation,
     .kind = Kind::kNumber,
     .description = "transmission delay (bound) in s of PETM-A messages, >= 0",
     .simulation_number = &SimulationOptions::delay_a},
    {.name = "delay_b",
     .scope = Scope::kSimulation,
     .kind = Kind::kNumber,
     .description = "transmission delay (bound) in s of PETM-B messages, >= 0",
     .simulation_number = &SimulationOptions::delay_b},
    {.name = "delay_c",
     .scope = Scope::kSimulation,
     .kind = Kind::kNumber,
     .description = "transmission delay (bound) in s of PETM-C messages, >= 0",
     .simulation_number = &SimulationOptions::delay_c},
    {.name = "delay_distribution",
     .scope = Scope::kSimulation,
     .kind = Kind::kChoice,
     .description = "delays: constant (the bound) or uniform in [0, bound]",
     .choices = kChoiceNames<DelayDistribution>},
    {.name = "delay_seed",
     .scope = Scope::kSimulation,
     .kind = Kind::kNumber,
     .description = "seed of the uniform delays, an integer in [0, 2^53]",
     .simulation_number = &SimulationOptions::delay_seed},
    {.name = "derive_zeta2",
     .scope = Scope::kTheory,
     .kind = Kind::kBoolean,
     .description = "derive zeta2 from the leader orbit instead of theory.zeta2",
     .theory_flag = &TheoryOptions::derive_zeta2},
}};

char LowerAscii(char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); }

// Levenshtein distance, optionally ignoring ASCII case.
std::size_t EditDistance(std::string_view a, std::string_view b, bool ignore_case = false) {
  std::vector<std::size_t> previous(b.size() + 1), current(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) previous[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    current[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const bool same =
          ignore_case ? LowerAscii(a[i - 1]) == LowerAscii(b[j - 1]) : a[i - 1] == b[j - 1];
      const std::size_t substitution = same ? 0 : 1;
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, previous[j - 1] + substitution});
    }
    std::swap(previous, current);
  }
  return previous[b.size()];
}

std::size_t EditDistanceIgnoringCase(std::string_view a, std::string_view b) {
  return EditDistance(a, b, /*ignore_case=*/true);
}

bool StartsWithIgnoringCase(std::string_view text, std::string_view prefix) {
  if (prefix.size() > text.size()) return false;
  return std::equal(prefix.begin(), prefix.end(), text.begin(),
                    [](char x, char y) { return LowerAscii(x) == LowerAscii(y); });
}

}  // namespace

std::span<const Parameter> Parameters() { return kParameters; }

const Parameter* FindParameter(std::string_view name) {
  for (const Parameter& parameter : kParameters) {
    if (parameter.name == name) return &parameter;
  }
  return nullptr;
}

std::string_view SectionName(ParameterScope scope) {
  switch (scope) {
    case ParameterScope::kDesignShared:
    case ParameterScope::kPerFollower:
      return "design";
    case ParameterScope::kSimulation:
      return "simulation";
    case ParameterScope::kTheory:
      return "theory";
  }
  return "design";
}

std::vector<std::string> ClosestNames(std::string_view name,
                                      std::span<const std::string_view> candidates) {
  constexpr std::size_t kMaxDistance = 2;
  constexpr std::size_t kMaxSuggestions = 5;
  struct Match {
    std::size_t distance;        // ignoring case
    std::size_t exact_distance;  // tie-break: x_haat is closer to x_hat than to X_hat
    std::size_t order;
    std::string_view candidate;
  };
  std::vector<Match> near, prefixed;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const std::string_view candidate = candidates[k];
    if (candidate == name) continue;  // not a "close" name, the name itself
    const std::size_t distance = EditDistanceIgnoringCase(name, candidate);
    // A short name is one edit from every other short name ("Q" vs "A"):
    // allow at most half its length in edits.
    if (distance <= std::min(kMaxDistance, name.size() / 2)) {
      near.push_back({distance, EditDistance(name, candidate), k, candidate});
    } else if (!name.empty() && StartsWithIgnoringCase(candidate, name)) {
      prefixed.push_back({distance, distance, k, candidate});
    }
  }
  // Best first; ties keep the candidates' order (the table's, for parameters).
  std::sort(near.begin(), near.end(), [](const Match& x, const Match& y) {
    if (x.distance != y.distance) return x.distance < y.distance;
    if (x.exact_distance != y.exact_distance) return x.exact_distance < y.exact_distance;
    return x.order < y.order;
  });
  std::vector<std::string> names;
  // Only the best and the next-best distance: "iota_s" suggests iota_S and
  // iota_v, not every name two edits away.
  const std::size_t cutoff = near.empty() ? 0 : near.front().distance + 1;
  for (const Match& match : near) {
    if (match.distance <= cutoff && names.size() < kMaxSuggestions) {
      names.emplace_back(match.candidate);
    }
  }
  for (const Match& match : prefixed) {
    if (names.size() < kMaxSuggestions) names.emplace_back(match.candidate);
  }
  return names;
}

std::vector<std::string> ClosestNames(std::string_view name) {
  std::vector<std::string_view> candidates;
  candidates.reserve(kParameters.size());
  for (const Parameter& parameter : kParameters) candidates.push_back(parameter.name);
  return ClosestNames(name, candidates);
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string joined;
  for (const std::string& name : names) {
    if (!joined.empty()) joined += ", ";
    joined += name;
  }
  return joined;
}

}  // namespace petune::io
