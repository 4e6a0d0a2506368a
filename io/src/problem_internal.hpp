// Private to petune_io: the helpers the problem file's reader, writer,
// `--set` overrides and JSON file reader share (paths, errors, reading a
// choice by its table).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "petune/core/errors.hpp"
#include "petune/core/model.hpp"
#include "petune/io/choices.hpp"

namespace petune::io::internal {

using nlohmann::json;

// ---------------------------------------------------------------------------
// Paths and errors

inline std::string Join(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

inline std::string Indexed(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

// The follower (1-based, as the paper and `--set NAME.k` number them) that a
// path of the problem file is about: "system.followers[2].A" and
// "design.followers[2].K" are follower 3; 0 when the path names none.
int FollowerOfPath(const std::string& path);

// An InputError about one follower: path() is the JSON path (0-based
// indices, as in the file), what() also names the follower as the paper
// does, "design.followers[0].K (follower 1): expected 1x2, got 1x3".
class FollowerInputError : public InputError {
 public:
  FollowerInputError(const std::string& path, int follower, const std::string& message)
      : InputError(path, message),
        what_(OneLine(path) + " (follower " + std::to_string(follower) + "): " + OneLine(message)) {
  }
  const char* what() const noexcept override { return what_.c_str(); }

 private:
  std::string what_;
};

// Throws the InputError for `path`: a FollowerInputError naming `follower`
// when it is > 0.
[[noreturn]] inline void FailForFollower(const std::string& path, int follower,
                                         const std::string& message) {
  if (follower > 0) throw FollowerInputError(path, follower, message);
  throw InputError(path, message);
}

// Every error of the problem file goes through here, so that an error about
// one follower always names it.
[[noreturn]] inline void Fail(const std::string& path, const std::string& message) {
  FailForFollower(path, FollowerOfPath(path), message);
}

// Appended piece by piece: GCC 12 gives a false -Wrestrict on "'" + std::string.
inline std::string Quoted(std::string_view text) {
  std::string quoted = "'";
  quoted += text;
  quoted += '\'';
  return quoted;
}

// For messages: never throws, even on invalid UTF-8 in a string.
inline std::string SafeDump(const json& value) {
  return value.dump(-1, ' ', false, json::error_handler_t::replace);
}

// nlohmann's what() is "[json.exception.NAME.ID] DETAIL"; keep DETAIL, and
// drop its "parse error at line L, column C: " prefix (we compute our own).
inline std::string ExceptionDetail(const std::string& what) {
  std::string detail = what;
  if (detail.rfind("[json.exception.", 0) == 0) {
    const std::size_t end = detail.find("] ");
    if (end != std::string::npos) detail = detail.substr(end + 2);
  }
  if (detail.rfind("parse error", 0) == 0) {
    const std::size_t colon = detail.find(": ");
    if (colon != std::string::npos) detail = detail.substr(colon + 2);
  }
  return detail;
}

inline const json* Find(const json& object, std::string_view key) {
  const auto it = object.find(std::string(key));
  return it == object.end() ? nullptr : &*it;
}

// ---------------------------------------------------------------------------
// Reading JSON values (json_values.cpp; never lets a nlohmann type_error escape)

const json& Require(const json& object, const std::string& path, std::string_view key);
void RequireObject(const json& value, const std::string& path);
// Unknown keys are errors, with the closest allowed names as a hint.
void CheckKeys(const json& object, const std::string& path,
               std::span<const std::string_view> allowed);
double ReadNumber(const json& value, const std::string& path);
bool ReadBool(const json& value, const std::string& path);
// A follower number in the graph: an integer JSON token (2, not 2.0 or "2").
int ReadFollowerNumber(const json& value, const std::string& path);
// Row-major nested arrays; [] is the 0x0 matrix (Validate rejects it where a
// dimension must be at least 1).
Eigen::MatrixXd ReadMatrix(const json& value, const std::string& path);
Eigen::VectorXd ReadVector(const json& value, const std::string& path);
Eigen::MatrixXd ReadMatrixOr(const json& object, const std::string& path, std::string_view key,
                             Eigen::MatrixXd fallback);
// One object for all followers, or an array with one object per follower.
// Returns (entry, path) per follower.
std::vector<std::pair<const json*, std::string>> PerFollowerEntries(const json& value,
                                                                    const std::string& path,
                                                                    std::size_t follower_count);

// One of Enum's spellings (petune/io/choices.hpp), or an error listing them.
template <ChoiceEnum Enum>
Enum ReadChoice(const json& value, const std::string& path) {
  std::string expected;
  for (const auto& [name, choice] : ChoiceTable<Enum>::entries) {
    if (value.is_string() && value.get_ref<const std::string&>() == name) return choice;
    expected += (expected.empty() ? "\"" : " or \"") + std::string(name) + "\"";
  }
  Fail(path, "expected " + expected + ", got " +
                 (value.is_string() ? SafeDump(value) : std::string(value.type_name())));
}

}  // namespace petune::io::internal
