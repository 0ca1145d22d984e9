#include "core/dir_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include "core/error.hpp"

namespace dspbench {

namespace {
std::string holder_of(int fd) {
  char buffer[1024];
  const ssize_t n = ::pread(fd, buffer, sizeof(buffer) - 1, 0);
  std::string text(buffer, n > 0 ? static_cast<size_t>(n) : 0);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\0')) text.pop_back();
  return text.empty() ? "an unknown process" : text;
}
}  // namespace

DirectoryLock::DirectoryLock(const std::string& dir, const std::string& name, const std::string& what) {
  const std::string path = dir + "/" + name;
  // No O_TRUNC before the lock is ours: the holder's record must survive for the message.
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
  DSP_DEMAND(fd_ >= 0, "cannot lock '" << dir << "' (" << path << "): " << std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int saved = errno;
    const std::string holder = saved == EWOULDBLOCK ? holder_of(fd_) : "";
    ::close(fd_);
    fd_ = -1;
    DSP_DEMAND(saved != EWOULDBLOCK, "results directory '" << dir << "' is in use by " << holder << " (lock " << path
                                                            << "); wait for it, or use another --results or --shard");
    DSP_FAIL("cannot lock '" << dir << "' (" << path << "): " << std::strerror(saved));
  }
  char host[256] = {0};
  ::gethostname(host, sizeof(host) - 1);
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  ::gmtime_r(&now, &utc);
  char date[32];
  std::strftime(date, sizeof(date), "%Y-%m-%dT%H:%M:%SZ", &utc);
  const std::string record =
      "pid " + std::to_string(::getpid()) + " on " + host + " since " + date + " (" + what + ")\n";
  if (::ftruncate(fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t n = ::pwrite(fd_, record.data(), record.size(), 0);
  }
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock; the file stays for the next holder
}

}  // namespace dspbench
