// Internal to petune's own targets, not installed (docs/library.md).
// The one answer of an optional backend that was not built (Ceres, pagmo2,
// Ipopt, the tuning wing): an InputError naming what was asked for, the
// backend it needs and the CMake option that builds it, so that a build
// without a backend still lists every method, metric and command.
#pragma once

#include <string>

#include "petune/core/errors.hpp"

namespace petune {

[[noreturn]] inline void ThrowUnavailable(const std::string& path, const std::string& what,
                                          const char* backend, const char* option) {
  throw InputError(path, what + " needs " + backend + ": petune was built with " + option + "=OFF");
}

}  // namespace petune
