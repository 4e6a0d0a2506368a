#include "petune/io/internal/spec_values.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <regex>
#include <span>

#include "petune/core/errors.hpp"
#include "petune/io/parameters.hpp"

namespace petune::io::spec_json {

using nlohmann::json;

void CheckKeys(const json& j, const std::string& path, const std::vector<std::string_view>& keys) {
  if (!j.is_object()) throw InputError(path.empty() ? "spec" : path, "expected an object");
  for (const auto& [k, v] : j.items()) {
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) {
      const std::vector<std::string> close =
          ClosestNames(k, std::span<const std::string_view>(keys.data(), keys.size()));
      std::string msg = "unknown key";
      if (!close.empty()) msg += "; did you mean " + JoinNames(close) + "?";
      throw InputError(path.empty() ? k : path + "." + k, msg);
    }
  }
}

double Number(const json& j, const std::string& path) {
  if (!j.is_number()) throw InputError(path, "expected a number");
  const double x = j.get<double>();
  if (!std::isfinite(x)) throw InputError(path, "expected a finite number");
  return x;
}

std::int64_t Integer(const json& j, const std::string& path, std::int64_t lo, std::int64_t hi) {
  if (!j.is_number_integer() && !j.is_number_unsigned())
    throw InputError(path, "expected an integer");
  const std::int64_t x = j.get<std::int64_t>();
  if (x < lo || x > hi)
    throw InputError(path, "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return x;
}

std::string String(const json& j, const std::string& path) {
  if (!j.is_string()) throw InputError(path, "expected a string");
  return j.get<std::string>();
}

std::optional<double> ParseDecimal(const std::string& text) {
  static const std::regex kDecimal(R"(^[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?$)");
  if (!std::regex_match(text, kDecimal)) return std::nullopt;
  // strtod, not stod: an underflow (ERANGE with a subnormal or zero result)
  // is the nearest double, as JSON's readers take it; only an overflow fails.
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

}  // namespace petune::io::spec_json
