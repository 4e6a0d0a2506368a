// `--set NAME=VALUE` overrides (docs/design.md §5 parameter names), applied to a
// problem document before it is parsed. `NAME.k` addresses follower k
// (1-based, as the paper numbers them).
#include <algorithm>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "petune/io/parameters.hpp"
#include "petune/io/problem_io.hpp"
#include "problem_internal.hpp"

namespace petune::io {
namespace {

using namespace internal;  // NOLINT(google-build-using-namespace): this library's own helpers

json& SectionForOverride(json& document, std::string_view name) {
  json& section = document[std::string(name)];
  if (section.is_null()) section = json::object();
  if (!section.is_object()) {
    Fail("--set", "cannot apply: '" + std::string(name) + "' in the problem file is not an object");
  }
  return section;
}

std::size_t FollowerCountForOverride(const json& document, const std::string& target) {
  const json* system = Find(document, "system");
  const json* followers =
      system != nullptr && system->is_object() ? Find(*system, "followers") : nullptr;
  if (followers == nullptr || !followers->is_array()) {
    Fail("--set", Quoted(target) + " needs system.followers (an array) to count the followers");
  }
  return followers->size();
}

// design.followers as an array of N objects (expanding the one-object form),
// so that one follower's entry can be changed.
json& FollowerEntriesForOverride(json& design, std::size_t follower_count) {
  json& followers = design["followers"];
  if (followers.is_null()) {
    followers = json::array();
    for (std::size_t i = 0; i < follower_count; ++i) followers.push_back(json::object());
  } else if (followers.is_object()) {
    const json shared = followers;
    followers = json::array();
    for (std::size_t i = 0; i < follower_count; ++i) followers.push_back(shared);
  } else if (!followers.is_array() || followers.size() != follower_count) {
    Fail("--set", "cannot apply: design.followers must be one object or an array of " +
                      std::to_string(follower_count) + " objects");
  }
  for (const json& entry : followers) {
    if (!entry.is_object()) Fail("--set", "cannot apply: design.followers has a non-object entry");
  }
  return followers;
}

// `sigma` or `sigma.3`: the name and the optional 1-based follower number.
std::pair<std::string, std::optional<std::size_t>> SplitTarget(const std::string& target) {
  const std::size_t dot = target.find('.');
  if (dot == std::string::npos) return {target, std::nullopt};
  const std::string suffix = target.substr(dot + 1);
  const bool digits_only =
      !suffix.empty() && suffix.size() <= 9 &&
      std::all_of(suffix.begin(), suffix.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (!digits_only) {
    Fail("--set", Quoted(target) + ": expected NAME or NAME.k with k a follower number");
  }
  return {target.substr(0, dot), static_cast<std::size_t>(std::stoul(suffix))};
}

std::string ParameterHint(const std::string& name) {
  const std::vector<std::string> close = ClosestNames(name);
  return close.empty() ? "" : " (did you mean " + JoinNames(close) + "?)";
}

}  // namespace

void ApplyOverride(nlohmann::json& document, const std::string& assignment) {
  const std::size_t equals = assignment.find('=');
  if (equals == std::string::npos) {
    Fail("--set", "expected NAME=VALUE, got " + Quoted(assignment));
  }
  const std::string target = assignment.substr(0, equals);
  const std::string text = assignment.substr(equals + 1);
  if (target.empty()) Fail("--set", "missing parameter name in " + Quoted(assignment));
  if (text.empty()) Fail("--set", "missing value in " + Quoted(assignment));

  const auto [name, follower] = SplitTarget(target);
  const Parameter* parameter = FindParameter(name);
  if (parameter == nullptr) {
    Fail("--set", "unknown parameter " + Quoted(name) + ParameterHint(name));
  }

  // VALUE is JSON; a bare word (or, and, applied) is a string. The value's
  // type is checked when the document is parsed, with the field's path.
  // Nesting is bounded as in files (a deep value would overflow the stack
  // when the document is copied).
  struct TooDeep {};
  const json::parser_callback_t depth_check = [](int depth, json::parse_event_t event, json&) {
    if ((event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) &&
        static_cast<std::size_t>(depth) >= kMaxJsonDepth) {
      throw TooDeep{};
    }
    return true;
  };
  json value;
  try {
    value = json::parse(text, depth_check, /*allow_exceptions=*/false);  // only TooDeep escapes
  } catch (const TooDeep&) {
    Fail("--set", Quoted(target) + ": the value is nested deeper than " +
                      std::to_string(kMaxJsonDepth) + " arrays and objects");
  }
  if (value.is_discarded()) {
    if (parameter->kind != ParameterKind::kChoice) {
      Fail("--set", Quoted(assignment) + ": the value is not valid JSON");
    }
    value = text;
  }
  if (!document.is_object()) Fail("--set", "cannot apply: the problem document is not an object");

  const std::string key(name);
  if (parameter->scope != ParameterScope::kPerFollower) {
    if (follower) {
      Fail("--set", Quoted(name) + " is shared by all followers; " + Quoted(target) +
                        " cannot address one follower");
    }
    SectionForOverride(document, SectionName(parameter->scope))[key] = std::move(value);
    return;
  }

  if (!follower) {
    // The shared value applies only where no entry overrides it: drop the
    // entries' own values so the new one reaches every follower.
    json& design = SectionForOverride(document, "design");
    design[key] = std::move(value);
    if (json* entries = design.contains("followers") ? &design["followers"] : nullptr) {
      if (entries->is_object()) entries->erase(key);
      if (entries->is_array()) {
        for (json& entry : *entries) {
          if (entry.is_object()) entry.erase(key);
        }
      }
    }
    return;
  }
  const std::size_t follower_count = FollowerCountForOverride(document, target);
  if (*follower < 1 || *follower > follower_count) {
    Fail("--set", Quoted(target) + ": follower " + std::to_string(*follower) +
                      " does not exist (N = " + std::to_string(follower_count) + ")");
  }
  // Every check is done before the document is touched.
  json& design = SectionForOverride(document, "design");
  FollowerEntriesForOverride(design, follower_count)[*follower - 1][key] = std::move(value);
}

}  // namespace petune::io
