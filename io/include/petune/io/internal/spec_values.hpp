// Internal to petune's own targets, not installed (docs/library.md).
// The value readers of petune's spec files (tuning specs, pareto and
// scenarios sections): each throws an InputError naming the field.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace petune::io::spec_json {

// `j` is an object whose keys are all in `keys` (else the nearest ones are
// suggested).
void CheckKeys(const nlohmann::json& j, const std::string& path,
               const std::vector<std::string_view>& keys);
// A finite number.
double Number(const nlohmann::json& j, const std::string& path);
// An integer in [lo, hi].
std::int64_t Integer(const nlohmann::json& j, const std::string& path, std::int64_t lo,
                     std::int64_t hi);
std::string String(const nlohmann::json& j, const std::string& path);

// A finite decimal number written as JSON writes one ("400", "-1.5e-3";
// not 0x5, inf, nan, " 4"), subnormals such as 5e-324 included (std::stod
// refuses those as out of range). Empty when `text` is not one.
std::optional<double> ParseDecimal(const std::string& text);

}  // namespace petune::io::spec_json
