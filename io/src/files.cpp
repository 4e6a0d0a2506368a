#include "petune/io/internal/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "petune/core/errors.hpp"
#include "petune/io/problem_io.hpp"

namespace petune::io {

namespace {

// The permissions a plain open(…, 0666) would give under this process's
// umask (read from /proc: umask() itself would change it for every thread).
mode_t FileMode() {
  mode_t mask = 022;
  if (FILE* status = std::fopen("/proc/self/status", "re")) {
    char line[256];
    while (std::fgets(line, sizeof line, status) != nullptr) {
      unsigned value = 0;
      if (std::sscanf(line, "Umask: %o", &value) == 1) {
        mask = static_cast<mode_t>(value);
        break;
      }
    }
    std::fclose(status);
  }
  return static_cast<mode_t>(0666 & ~mask);
}

}  // namespace

void CheckJsonSize(const std::string& what, std::size_t bytes) {
  if (bytes <= kMaxJsonFileBytes) return;
  throw Error("cannot write " + what + ": " + std::to_string(bytes / 1000000) +
              " MB of JSON, above the " + std::to_string(kMaxJsonFileBytes >> 20) +
              " MiB that petune reads (what petune writes it must read back); use fewer followers");
}

void WriteFileAtomically(const std::string& path, std::string_view contents) {
  if (path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0)
    CheckJsonSize("'" + path + "'", contents.size());
  // A new file of an unpredictable name (mkstemp: O_CREAT | O_EXCL), so a
  // symbolic link planted at a guessable temporary name is never followed;
  // the rename replaces a link at `path` itself, not what it points to.
  std::string temporary = path + kTemporarySuffix + "XXXXXX";
  const int fd = ::mkostemp(temporary.data(), O_CLOEXEC);
  if (fd < 0) throw Error("cannot write '" + path + "': " + std::strerror(errno));
  ::fchmod(fd, FileMode());  // mkstemp's 0600 would hide outputs from the group
  // Any failure from here on: no temporary file left behind.
  const auto fail = [&](const char* what) {
    const int e = errno;
    ::close(fd);
    ::unlink(temporary.c_str());
    throw Error(std::string(what) + " '" + path + "': " + std::strerror(e));
  };
  for (std::size_t done = 0; done < contents.size();) {
    const ssize_t n = ::write(fd, contents.data() + done, contents.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("error while writing");
    done += static_cast<std::size_t>(n);
  }
  // Data on disk before the rename makes it visible (a crash must not leave
  // a renamed, empty file).
  if (::fdatasync(fd) != 0 && errno != EINVAL) fail("error while writing");
  ::close(fd);
  if (::rename(temporary.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(temporary.c_str());
    throw Error("cannot write '" + path + "': " + std::strerror(e));
  }
}

void WriteFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  std::ostringstream out;
  out.precision(17);
  write(out);
  WriteFileAtomically(path, out.view());
}

}  // namespace petune::io
