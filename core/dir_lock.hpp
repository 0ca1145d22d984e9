// An advisory lock (flock) on a directory, so two runs that would compute the same files do not
// both do it. The lock file records who holds it, for the message of the one refused.
#pragma once

#include <string>

namespace dspbench {

class DirectoryLock {
 public:
  // Takes the lock `dir`/`name` without waiting; throws Error naming the directory and the
  // holder (pid, host, start time, command) when another process holds it. `what` is recorded.
  DirectoryLock(const std::string& dir, const std::string& name, const std::string& what);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace dspbench
