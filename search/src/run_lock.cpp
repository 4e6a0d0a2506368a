#include "petune/search/internal/run_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "petune/core/errors.hpp"

namespace petune::tuning {
namespace {

// The pid written by the holder, for the refusal's message (informative
// only; read without following a link or blocking on a FIFO).
std::string Holder(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return "";
  char pid[32] = {};
  const ssize_t n = ::read(fd, pid, sizeof pid - 1);
  ::close(fd);
  std::string holder = n > 0 ? std::string(pid, static_cast<std::size_t>(n)) : "";
  while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
  for (const char c : holder)
    if (c < '0' || c > '9') return "";
  return holder;
}

InputError InUse(const std::string& option, const std::string& dir, const std::string& path) {
  const std::string holder = Holder(path);
  return InputError(option, dir + " is in use by another petune run" +
                                (holder.empty() ? std::string() : " (pid " + holder + ")") +
                                "; wait for it to end or choose another directory");
}

// flock without waiting: 0, or the error after closing `fd` (set to -1).
int LockOrClose(int& fd) {
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return 0;
  const int e = errno;
  ::close(fd);
  fd = -1;
  return e;
}

}  // namespace

RunDirectoryLock::RunDirectoryLock(const std::string& dir, const std::string& option) {
  // The lock is on the directory itself: a lock file can be deleted under a
  // running holder (a second run would then lock a new file and replace
  // the first's journal); the directory cannot go while it holds the run.
  fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd_ < 0) throw InputError(option, "cannot write in " + dir + ": " + std::strerror(errno));
  const std::string path = (std::filesystem::path(dir) / kFileName).string();
  if (const int e = LockOrClose(fd_); e != 0) {
    if (e == EWOULDBLOCK) throw InUse(option, dir, path);
    if (e != EBADF && e != ENOLCK && e != EINVAL && e != EOPNOTSUPP)
      throw InputError(option, "cannot lock " + dir + ": " + std::strerror(e));
    LockTheFile(path, dir, option);  // a file system that locks no directories (NFS)
    return;
  }
  // Who holds it, in DIR/.petune-lock: a new file of an unpredictable name
  // renamed over it, so a symbolic or hard link planted there is replaced,
  // never written through. Failing to write it is an unwritable directory;
  // a full disk only loses the pid (the run then reports the disk itself).
  std::string temporary = path + ".tmp-XXXXXX";
  const int pid_fd = ::mkostemp(temporary.data(), O_CLOEXEC);
  const std::string me = std::to_string(::getpid()) + "\n";
  const bool written =
      pid_fd >= 0 && ::write(pid_fd, me.data(), me.size()) == static_cast<ssize_t>(me.size());
  const int e = errno;
  if (pid_fd >= 0) ::close(pid_fd);
  if (!written || ::rename(temporary.c_str(), path.c_str()) != 0) {
    const int why = written ? errno : e;
    if (pid_fd >= 0) ::unlink(temporary.c_str());
    if (why == ENOSPC || why == EDQUOT || why == EFBIG) return;
    ::close(fd_);
    fd_ = -1;
    throw InputError(option, "cannot write in " + dir + ": " + std::strerror(why));
  }
}

void RunDirectoryLock::LockTheFile(const std::string& path, const std::string& dir,
                                   const std::string& option) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0644);
  if (fd_ < 0 && errno == ELOOP)
    throw InputError(option, path + " is a symbolic link; petune does not follow links in a " +
                                 "run directory (remove it)");
  if (fd_ < 0) throw InputError(option, "cannot write in " + dir + ": " + std::strerror(errno));
  if (const int e = LockOrClose(fd_); e != 0) {
    if (e == EWOULDBLOCK) throw InUse(option, dir, path);
    throw InputError(option, "cannot lock " + path + ": " + std::strerror(e));
  }
  const std::string me = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t w = ::pwrite(fd_, me.data(), me.size(), 0);
  }
}

RunDirectoryLock::~RunDirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

}  // namespace petune::tuning
