#include "core/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace dspbench {

namespace {
void fsync_directory_of(const std::filesystem::path& path) {
  const auto dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}
}  // namespace

void write_file_atomically(const std::string& path, const std::string& content) {
  const std::filesystem::path target(path);
  // Host and pid: processes on different nodes writing into one shared directory never share a temporary.
  char host[64] = {0};
  ::gethostname(host, sizeof(host) - 1);
  const std::string temporary = path + ".tmp." + host + "." + std::to_string(::getpid());
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  DSP_DEMAND(fd >= 0, "cannot write '" << path << "': " << std::strerror(errno));
  size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int saved = errno;
      ::close(fd);
      ::unlink(temporary.c_str());
      DSP_DEMAND(false, "cannot write '" << path << "': " << std::strerror(saved));
    }
    written += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int saved = errno;
    ::unlink(temporary.c_str());
    DSP_DEMAND(false, "cannot write '" << path << "': " << std::strerror(saved));
  }
  if (::rename(temporary.c_str(), path.c_str()) != 0) {
    const int saved = errno;
    ::unlink(temporary.c_str());
    DSP_DEMAND(false, "cannot move the finished file into '" << path << "': " << std::strerror(saved));
  }
  fsync_directory_of(target);
}

std::string read_file(const std::string& path) {
  std::error_code ec;
  DSP_DEMAND(!std::filesystem::is_directory(path, ec), "cannot read '" << path << "': it is a directory");
  // Checked before opening: a device never ends (/dev/zero), a FIFO blocks the open.
  const auto status = std::filesystem::status(path, ec);
  DSP_DEMAND(!std::filesystem::exists(status) || std::filesystem::is_regular_file(status),
             "cannot read '" << path << "': not a regular file");
  std::ifstream in(path, std::ios::binary);
  DSP_DEMAND(in.good(), "cannot read '" << path << "': " << (file_exists(path) ? "unreadable" : "no such file"));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

bool file_exists(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}

void make_directories(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  DSP_DEMAND(!ec && std::filesystem::is_directory(path), "cannot create directory '" << path << "': " << ec.message());
}

std::string directory_of(const std::string& path) {
  const std::filesystem::path p(path);
  return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

void demand_writable_directory(const std::string& dir) {
  std::error_code ec;
  DSP_DEMAND(std::filesystem::exists(dir, ec), "cannot write into '" << dir << "': no such directory");
  DSP_DEMAND(std::filesystem::is_directory(dir, ec), "cannot write into '" << dir << "': not a directory");
  char host[64] = {0};
  ::gethostname(host, sizeof(host) - 1);
  const std::string probe = dir + "/.dspbench_probe." + host + "." + std::to_string(::getpid());
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  DSP_DEMAND(fd >= 0, "cannot write into '" << dir << "': " << std::strerror(errno));
  // One byte really written and synced: a full disk fails here, not after hours of training.
  const bool ok = ::write(fd, "x", 1) == 1 && ::fsync(fd) == 0;
  const int saved = errno;
  ::close(fd);
  ::unlink(probe.c_str());
  DSP_DEMAND(ok, "cannot write into '" << dir << "': " << std::strerror(saved));
}

}  // namespace dspbench
