// Helpers shared by the io tests: loading the bundled examples, asserting an
// InputError's path, comparing problems bit for bit.
#pragma once

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "petune/core/errors.hpp"
#include "petune/core/model.hpp"
#include "petune/io/problem_io.hpp"
#include "problem_compare.hpp"

namespace petune::io::testing {

inline std::string ExamplePath(const std::string& name) {
  return std::string(PETUNE_SOURCE_DIR) + "/examples/" + name + "/problem.json";
}

inline nlohmann::json LoadExampleJson(const std::string& name) {
  return ReadJsonFile(ExamplePath(name));
}

// The bundled paper and heterogeneous examples as JSON.
inline nlohmann::json Paper() { return LoadExampleJson("paper"); }
inline nlohmann::json Heterogeneous() { return LoadExampleJson("heterogeneous"); }

// Whether what() starts as an error at `path` must: "path: ", and for a
// path with a follower's JSON index i (system.followers[i],
// design.followers[i], simulation.initial_estimates[i]) "path (follower
// i+1): ", the paper's number; a shared path may name the follower it does
// not fit ("design.followers.K (follower 2): ").
inline ::testing::AssertionResult StartsAsErrorAt(const std::string& what,
                                                  const std::string& path) {
  static const std::regex kIndexed(
      R"(^(system\.followers|design\.followers|simulation\.initial_estimates)\[(\d+)\])");
  std::smatch match;
  if (std::regex_search(path, match, kIndexed)) {
    const std::string prefix =
        path + " (follower " + std::to_string(std::stoi(match[2].str()) + 1) + "): ";
    if (what.rfind(prefix, 0) == 0) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "expected '" << prefix << "...', got: " << what;
  }
  static const std::regex kLabel(R"(^ \(follower [1-9][0-9]*\): )");
  if (what.rfind(path + ": ", 0) == 0 ||
      (what.rfind(path, 0) == 0 && std::regex_search(what.substr(path.size()), kLabel)))
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "expected '" << path << ": ...', got: " << what;
}

// Runs `action`, expects an InputError with exactly `path` whose what() is
// "path: ..." (naming the follower, see StartsAsErrorAt) and contains
// `fragment`. Returns what() for further checks.
template <typename Action>
std::string ExpectInputError(Action&& action, const std::string& path,
                             const std::string& fragment = "") {
  try {
    action();
  } catch (const InputError& error) {
    EXPECT_EQ(error.path(), path) << error.what();
    const std::string what = error.what();
    if (!path.empty()) {
      EXPECT_TRUE(StartsAsErrorAt(what, path));
    }
    EXPECT_NE(what.find(fragment), std::string::npos) << "'" << fragment << "' not in: " << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "not one line: " << what;
    return what;
  } catch (const std::exception& error) {
    ADD_FAILURE() << "expected InputError at " << path << ", got other exception: " << error.what();
    return "";
  }
  ADD_FAILURE() << "expected InputError at " << path << ", nothing thrown";
  return "";
}

// Parses `document` expecting an InputError at `path`.
inline std::string ExpectParseError(const nlohmann::json& document, const std::string& path,
                                    const std::string& fragment = "") {
  return ExpectInputError([&] { (void)ParseProblem(document); }, path, fragment);
}

// Every field of two problems, doubles compared by their bits (the field
// list is problem_compare.hpp's).
inline void ExpectIdentical(const Problem& a, const Problem& b) {
  for (const std::string& difference : Differences(a, b)) ADD_FAILURE() << difference;
}

}  // namespace petune::io::testing
