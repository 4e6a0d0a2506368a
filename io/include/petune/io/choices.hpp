// The spellings of the model's choice enums (the problem file's
// simulation.trigger_rule, observer_input, petm_b_signal,
// noise_distribution, delay_distribution): one table per enum, read by the
// parser, the writer, the parameter table (--set, docs), the C code's
// comments and the command line's texts (Ceres' StringToX pattern).
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

#include "petune/core/model.hpp"

namespace petune::io {

template <typename Enum>
struct ChoiceEntry {
  std::string_view name;
  Enum value;
};

// Specialised once per enum: `entries`, the file's first spelling the default.
template <typename Enum>
struct ChoiceTable;

template <>
struct ChoiceTable<TriggerRule> {
  static constexpr ChoiceEntry<TriggerRule> entries[] = {{"or", TriggerRule::kOr},
                                                         {"and", TriggerRule::kAnd}};
};
template <>
struct ChoiceTable<ObserverInput> {
  static constexpr ChoiceEntry<ObserverInput> entries[] = {{"applied", ObserverInput::kApplied},
                                                           {"omega", ObserverInput::kOmega}};
};
template <>
struct ChoiceTable<PetmBSignal> {
  static constexpr ChoiceEntry<PetmBSignal> entries[] = {{"psi", PetmBSignal::kPsi},
                                                         {"output", PetmBSignal::kOutput}};
};
template <>
struct ChoiceTable<NoiseDistribution> {
  static constexpr ChoiceEntry<NoiseDistribution> entries[] = {
      {"gaussian", NoiseDistribution::kGaussian}, {"uniform", NoiseDistribution::kUniform}};
};
template <>
struct ChoiceTable<DelayDistribution> {
  static constexpr ChoiceEntry<DelayDistribution> entries[] = {
      {"constant", DelayDistribution::kConstant}, {"uniform", DelayDistribution::kUniform}};
};

template <typename Enum>
concept ChoiceEnum = requires {
  ChoiceTable<Enum>::entries;
};

// The spelling of `value` ("or", "applied", ...).
template <ChoiceEnum Enum>
constexpr std::string_view ToString(Enum value) {
  for (const ChoiceEntry<Enum>& e : ChoiceTable<Enum>::entries)
    if (e.value == value) return e.name;
  return ChoiceTable<Enum>::entries[0].name;
}

// False for a string that is no spelling of Enum (then *value is unchanged).
template <ChoiceEnum Enum>
constexpr bool FromString(std::string_view name, Enum* value) {
  for (const ChoiceEntry<Enum>& e : ChoiceTable<Enum>::entries)
    if (e.name == name) {
      *value = e.value;
      return true;
    }
  return false;
}

// The spellings in table order (the parameter table's `choices`).
template <ChoiceEnum Enum>
inline constexpr auto kChoiceNames = [] {
  constexpr auto& entries = ChoiceTable<Enum>::entries;
  std::array<std::string_view, std::size(entries)> names{};
  for (std::size_t k = 0; k < names.size(); ++k) names[k] = entries[k].name;
  return names;
}();

// The spellings joined by `separator`: "constant|uniform" for help texts.
template <ChoiceEnum Enum>
std::string JoinChoices(std::string_view separator) {
  std::string text;
  for (const ChoiceEntry<Enum>& e : ChoiceTable<Enum>::entries) {
    if (!text.empty()) text += separator;
    text += e.name;
  }
  return text;
}

}  // namespace petune::io
