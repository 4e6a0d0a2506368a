#include "petune/io/internal/files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>

#include "petune/core/errors.hpp"

namespace petune::io {

void WriteFileAtomically(const std::string& path, std::string_view contents) {
  const std::string temporary = path + ".tmp-" + std::to_string(::getpid());
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error("cannot write '" + path + "': " + std::strerror(errno));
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
