// Internal to petune's own targets, not installed (docs/library.md).
// One writer per run directory: an advisory lock (flock) on DIR itself,
// held for the whole run, outputs included; DIR/.petune-lock names the
// holder's pid (replaced, never written through a link). A second tune or pareto run (or
// a second --resume) into the same directory is refused at once instead of
// interleaving its journal rows and outputs with the first's. The lock goes
// with the process, however it ends (the kernel releases it), so a killed
// run never leaves a stale lock behind.
#pragma once

#include <string>

namespace petune::tuning {

class RunDirectoryLock {
 public:
  // Takes the lock; DIR must exist. Throws InputError(option, ...) when
  // another process holds it (naming its pid) or when DIR is not writable.
  RunDirectoryLock(const std::string& dir, const std::string& option);
  ~RunDirectoryLock();
  RunDirectoryLock(const RunDirectoryLock&) = delete;
  RunDirectoryLock& operator=(const RunDirectoryLock&) = delete;

  static constexpr const char* kFileName = ".petune-lock";

 private:
  // Where directories cannot be locked (NFS emulates flock with fcntl locks,
  // which need a descriptor open for writing): the lock file itself, opened
  // without following a link.
  void LockTheFile(const std::string& path, const std::string& dir, const std::string& option);
  int fd_ = -1;  // DIR's, or the lock file's
};

}  // namespace petune::tuning
