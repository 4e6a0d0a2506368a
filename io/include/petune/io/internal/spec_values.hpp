// Internal to petune's own targets, not installed (docs/library.md).
// The value readers of petune's spec files (tuning specs, pareto and
// scenarios sections): each throws an InputError naming the field.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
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

}  // namespace petune::io::spec_json
