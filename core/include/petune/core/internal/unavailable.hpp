// Internal to petune's own targets, not installed (docs/library.md).
// The one answer of an optional backend that was not built (Ceres, pagmo2,
// Ipopt, the tuning wing): an InputError naming what was asked for, the
// backend it needs and the CMake option that builds it, so that a build
// without a backend still lists every method, metric and command.
#pragma once

#include <string>

#include "petune/core/errors.hpp"

namespace petune {

// An InputError (exit status 2, the same message) whose type says that the
// build lacks a backend, so that callers (the method harness) can tell it
// from a bad input without reading the message.
class UnavailableError final : public InputError {
 public:
  using InputError::InputError;
};

[[noreturn]] inline void ThrowUnavailable(const std::string& path, const std::string& what,
                                          const char* backend, const char* option) {
  throw UnavailableError(path,
                         what + " needs " + backend + ": petune was built with " + option + "=OFF");
}

}  // namespace petune
