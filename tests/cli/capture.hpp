// The end-to-end tests' one way of running a shell command: its standard
// output (append " 2>&1" to the command for stderr too) and exit status.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

struct Output {
  int status;  // the exit status; -1 when killed by a signal
  std::string out;
};

inline Output Capture(const std::string& command) {
  FILE* pipe = popen(command.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}
