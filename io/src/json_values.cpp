// Reading JSON values for the problem file: every wrong type, ragged matrix
// or non-finite number is an InputError naming the JSON path (never a
// nlohmann type_error).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <regex>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "petune/io/parameters.hpp"
#include "problem_internal.hpp"

namespace petune::io::internal {

int FollowerOfPath(const std::string& path) {
  static const std::regex kFollowerPath(
      R"(^(system\.followers|design\.followers|simulation\.initial_estimates)\[(\d{1,9})\])");
  std::smatch match;
  if (!std::regex_search(path, match, kFollowerPath)) return 0;
  return std::stoi(match[2].str()) + 1;
}

// ---------------------------------------------------------------------------
// Reading JSON values (never lets a nlohmann type_error escape)

const json& Require(const json& object, const std::string& path, std::string_view key) {
  const json* value = Find(object, key);
  if (value == nullptr) Fail(Join(path, key), "required");
  return *value;
}

void RequireObject(const json& value, const std::string& path) {
  if (!value.is_object()) {
    Fail(path, std::string("expected an object, got ") + value.type_name());
  }
}

// Unknown keys are errors, with the closest allowed names as a hint.
void CheckKeys(const json& object, const std::string& path,
               std::span<const std::string_view> allowed) {
  for (const auto& item : object.items()) {
    const std::string& key = item.key();
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    const std::vector<std::string> close = ClosestNames(key, allowed);
    std::string message = "unknown key";
    if (!close.empty()) {
      message += " (did you mean " + JoinNames(close) + "?)";
    } else {
      message +=
          " (allowed here: " + JoinNames(std::vector<std::string>(allowed.begin(), allowed.end())) +
          ")";
    }
    Fail(Join(path, key), message);  // InputError escapes control characters
  }
}

double ReadNumber(const json& value, const std::string& path) {
  if (!value.is_number()) Fail(path, std::string("expected a number, got ") + value.type_name());
  const double number = value.get<double>();
  if (!std::isfinite(number)) Fail(path, "expected a finite number, got " + SafeDump(value));
  return number;
}

bool ReadBool(const json& value, const std::string& path) {
  if (!value.is_boolean()) {
    Fail(path, std::string("expected true or false, got ") + value.type_name());
  }
  return value.get<bool>();
}

// A follower number in the graph: an integer JSON token (2, not 2.0 or "2").
int ReadFollowerNumber(const json& value, const std::string& path) {
  if (!value.is_number_integer()) {
    Fail(path, std::string("expected an integer follower number, got ") +
                   (value.is_number() ? SafeDump(value) : value.type_name()));
  }
  constexpr auto kMax = static_cast<std::int64_t>(std::numeric_limits<int>::max());
  if (value.is_number_unsigned()) {
    const auto number = value.get<std::uint64_t>();
    if (number > static_cast<std::uint64_t>(kMax)) Fail(path, "follower number out of range");
    return static_cast<int>(number);
  }
  const auto number = value.get<std::int64_t>();
  if (number < -kMax || number > kMax) Fail(path, "follower number out of range");
  return static_cast<int>(number);
}

// Row-major nested arrays; [] is the 0x0 matrix (Validate rejects it where a
// dimension must be at least 1).
Eigen::MatrixXd ReadMatrix(const json& value, const std::string& path) {
  if (!value.is_array()) {
    Fail(path,
         std::string("expected a matrix (array of rows, e.g. [[1, 0]]), got ") + value.type_name());
  }
  const std::size_t rows = value.size();
  if (rows == 0) return Eigen::MatrixXd(0, 0);
  for (std::size_t r = 0; r < rows; ++r) {
    if (value[r].is_array()) continue;
    if (value[r].is_number()) {
      Fail(path, "expected a matrix (array of rows, e.g. [[1, 0]]), got a flat array");
    }
    Fail(Indexed(path, r),
         std::string("expected a row (array of numbers), got ") + value[r].type_name());
  }
  const std::size_t cols = value[0].size();
  Eigen::MatrixXd matrix(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  for (std::size_t r = 0; r < rows; ++r) {
    const json& row = value[r];
    if (row.size() != cols) {
      Fail(Indexed(path, r), "ragged matrix: row of length " + std::to_string(row.size()) +
                                 ", but row 0 has length " + std::to_string(cols));
    }
    for (std::size_t c = 0; c < cols; ++c) {
      matrix(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) =
          ReadNumber(row[c], Indexed(Indexed(path, r), c));
    }
  }
  return matrix;
}

Eigen::VectorXd ReadVector(const json& value, const std::string& path) {
  if (!value.is_array()) {
    Fail(path, std::string("expected a vector (flat array of numbers), got ") + value.type_name());
  }
  Eigen::VectorXd vector(static_cast<Eigen::Index>(value.size()));
  for (std::size_t k = 0; k < value.size(); ++k) {
    if (value[k].is_array()) {
      Fail(path, "expected a vector (flat array of numbers, e.g. [0.2, 0.3]), got nested arrays");
    }
    vector(static_cast<Eigen::Index>(k)) = ReadNumber(value[k], Indexed(path, k));
  }
  return vector;
}

Eigen::MatrixXd ReadMatrixOr(const json& object, const std::string& path, std::string_view key,
                             Eigen::MatrixXd fallback) {
  const json* value = Find(object, key);
  return value == nullptr ? fallback : ReadMatrix(*value, Join(path, key));
}

// One object for all followers, or an array with one object per follower.
// Returns (entry, path) per follower.
std::vector<std::pair<const json*, std::string>> PerFollowerEntries(const json& value,
                                                                    const std::string& path,
                                                                    std::size_t follower_count) {
  std::vector<std::pair<const json*, std::string>> entries;
  if (value.is_object()) {
    entries.assign(follower_count, {&value, path});
  } else if (value.is_array()) {
    if (value.size() != follower_count) {
      Fail(path, "expected " + std::to_string(follower_count) +
                     " entries (one per follower), got " + std::to_string(value.size()));
    }
    for (std::size_t i = 0; i < follower_count; ++i) {
      RequireObject(value[i], Indexed(path, i));
      entries.emplace_back(&value[i], Indexed(path, i));
    }
  } else {
    Fail(path, "expected an object (for all followers) or an array of " +
                   std::to_string(follower_count) + " objects, got " + value.type_name());
  }
  return entries;
}

}  // namespace petune::io::internal
