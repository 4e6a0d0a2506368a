// Typed errors thrown by petune's libraries. Only the CLI turns them into
// messages and exit codes (InputError -> 2).
#pragma once

#include <stdexcept>
#include <string>

namespace petune {

// Base of every petune error.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The input (problem file, override, spec) is invalid. `path` names the
// field in the file's terms, e.g. "system.followers[2].A"; what() is the
// one-line message "path: problem".
class InputError : public Error {
 public:
  InputError(std::string path, const std::string& message)
      : Error(path.empty() ? message : path + ": " + message), path_(std::move(path)) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// A numerical routine failed (singular Lyapunov equation, SLICOT error, ...).
class NumericalError : public Error {
 public:
  using Error::Error;
};

}  // namespace petune
