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

DirectoryLock::DirectoryLock(const std::string& dir, const std::string& name, const std::string& what, Mode mode) {
  const std::string path = dir + "/" + name;
  // No O_TRUNC before the lock is ours: the holder's record must survive for the message.
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
  DSP_DEMAND(fd_ >= 0, "cannot lock '" << dir << "' (" << path << "): " << std::strerror(errno));
  const int operation = (mode == Mode::shared ? LOCK_SH : LOCK_EX) | LOCK_NB;
  int status = ::flock(fd_, operation);
  // Someone's holder() probe holds the file for an instant; a shared holder is not refused for it.
  for (int attempt = 0; status != 0 && errno == EWOULDBLOCK && mode == Mode::shared && attempt < 50; ++attempt) {
    ::usleep(20000);
    status = ::flock(fd_, operation);
  }
  if (status != 0) {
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
  // Shared holders each write theirs; the last one's is what a refused process is told.
  if (::ftruncate(fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t n = ::pwrite(fd_, record.data(), record.size(), 0);
  }
}

std::string DirectoryLock::holder(const std::string& dir, const std::string& name) {
  const std::string path = dir + "/" + name;
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return "";
  std::string who;
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) ::flock(fd, LOCK_UN);
  else if (errno == EWOULDBLOCK) who = holder_of(fd);
  ::close(fd);
  return who;
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock; the file stays for the next holder
}

}  // namespace dspbench
