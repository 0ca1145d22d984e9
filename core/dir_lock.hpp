// An advisory lock (flock) on a directory, so two runs that would compute the same files do not
// both do it. The lock file records who holds it, for the message of the one refused.
#pragma once

#include <string>

namespace dspbench {

class DirectoryLock {
 public:
  // exclusive: no other holder at all; shared: beside other shared holders only.
  enum class Mode { exclusive, shared };

  // Takes the lock `dir`/`name` without waiting (a shared lock retries for a moment, since a
  // probe holds the file exclusively for an instant); throws Error naming the directory and the
  // holder (pid, host, start time, command) when another process holds it. `what` is recorded.
  DirectoryLock(const std::string& dir, const std::string& name, const std::string& what, Mode mode = Mode::exclusive);
  ~DirectoryLock();
  // The record of whoever holds `dir`/`name` in another process, or "" when nobody does (a probe:
  // the lock is taken and dropped at once).
  static std::string holder(const std::string& dir, const std::string& name);
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace dspbench
