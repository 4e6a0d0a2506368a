// What the libFuzzer targets share: failing loudly, their environment
// switches, a private temporary file or directory (the readers under test
// read files), and running one stage while allowing only the exception type
// that stage may throw.
#pragma once

#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>
#include <string_view>

#include "petune/core/errors.hpp"

namespace petune_fuzz {

inline bool g_verbose = false;  // PETUNE_FUZZ_VERBOSE=1: say what became of each input

[[noreturn]] inline void Fail(const std::string& what) {
  std::fprintf(stderr, "%s: %s\n", program_invocation_short_name, what.c_str());
  std::fflush(stderr);
  std::abort();
}

inline bool EnvironmentFlag(const char* name) {
  const char* value = std::getenv(name);
  return value != nullptr && *value != '\0' && *value != '0';
}

// A new file (or directory) named after `name` in $PETUNE_FUZZ_TMPDIR, else
// tmpfs (rewriting a file on ext4 at every input waits for the disk: a
// truncated file is flushed on close), else /tmp.
inline std::string TemporaryPath(const char* name, bool directory) {
  const char* dir = std::getenv("PETUNE_FUZZ_TMPDIR");
  if (dir == nullptr || *dir == '\0') dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  std::string pattern = std::string(dir) + "/" + name + ".XXXXXX";
  if (directory) {
    if (mkdtemp(pattern.data()) == nullptr) Fail("cannot create a directory from " + pattern);
  } else {
    const int fd = mkstemp(pattern.data());
    if (fd < 0) Fail("cannot create a temporary file from " + pattern);
    close(fd);
  }
  return pattern;
}

inline void WriteInput(const std::string& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) Fail("cannot write " + path);
}

// Runs `action`: true when it completed, false when it threw `Allowed` (an
// InputError's message must be one line), aborts on any other exception.
template <typename Allowed, typename Action>
bool Only(const char* stage, Action&& action) {
  try {
    action();
    return true;
  } catch (const Allowed& error) {
    const std::string_view what = error.what();
    if (dynamic_cast<const petune::InputError*>(&error) != nullptr &&
        what.find_first_of("\n\r") != std::string_view::npos)
      Fail(std::string(stage) + ": InputError message is not one line: " + error.what());
    if (g_verbose) std::fprintf(stderr, "%s: %s\n", stage, error.what());
    return false;
  } catch (const std::exception& error) {
    Fail(std::string(stage) + ": unexpected exception type: " + error.what());
  } catch (...) {
    Fail(std::string(stage) + ": exception of unknown type");
  }
}

}  // namespace petune_fuzz
