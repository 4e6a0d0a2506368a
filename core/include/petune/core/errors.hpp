// Typed errors thrown by petune's libraries. Only the CLI turns them into
// messages and exit codes (InputError -> 2).
#pragma once

#include <cstddef>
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
// Control characters of the path and the message (user text such as a JSON
// key or a --set assignment may hold any) are escaped ("\n", "\x01"), so
// what() is always one line.
class InputError : public Error {
 public:
  InputError(const std::string& path, const std::string& message)
      : InputError(Bounded(OneLine(path), kMaxPathBytes),
                   Bounded(OneLine(message), kMaxMessageBytes), 0) {}
  const std::string& path() const { return path_; }

  // A path or message longer than these is cut in the middle ("…[N bytes]…"):
  // a 60 MB key must not become a 60 MB line of stderr.
  static constexpr std::size_t kMaxPathBytes = 1024;
  static constexpr std::size_t kMaxMessageBytes = 4096;
  static std::string Bounded(std::string text, std::size_t limit) {
    if (text.size() <= limit) return text;
    const std::size_t head = limit * 3 / 4, tail = limit / 8;
    return text.substr(0, head) + "...[" + std::to_string(text.size() - head - tail) +
           " bytes]..." + text.substr(text.size() - tail);
  }

  // `text` with its control characters escaped: \n, \r, \t, else \xNN.
  static std::string OneLine(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
      const auto byte = static_cast<unsigned char>(c);
      if (byte >= 0x20) {
        out += c;
      } else if (c == '\n') {
        out += "\\n";
      } else if (c == '\r') {
        out += "\\r";
      } else if (c == '\t') {
        out += "\\t";
      } else {
        constexpr char kHex[] = "0123456789abcdef";
        out += "\\x";
        out += kHex[byte >> 4];
        out += kHex[byte & 0xf];
      }
    }
    return out;
  }

 private:
  InputError(std::string path, const std::string& message, int)
      : Error(path.empty() ? message : path + ": " + message), path_(std::move(path)) {}
  std::string path_;
};

// A run would need more work than the problem allows
// (simulation.step_limit): refused before it starts. An InputError, because
// raising the limit or changing the named parameter is the user's decision.
class WorkLimitError : public InputError {
 public:
  using InputError::InputError;
};

// A cancelled simulation (RunOptions::cancel) reached code that would turn
// its partial result into an evaluation (objectives::EvaluateResult). Not a
// petune::Error on purpose: the `catch (const Error&)` that penalises a bad
// design must not record a cancelled run as one; the run's driver catches
// this and stops.
class Cancelled : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A numerical routine failed (singular Lyapunov equation, SLICOT error, ...).
class NumericalError : public Error {
 public:
  using Error::Error;
};

}  // namespace petune
