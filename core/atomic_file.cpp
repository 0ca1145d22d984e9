#include "core/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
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

std::string host_name() {
  char host[256] = {0};
  ::gethostname(host, sizeof(host) - 1);
  std::string h(host);
  // The name goes into file names: nothing that could be a path separator.
  for (char& c : h)
    if (c == '/' || c == '\0') c = '_';
  return h.empty() ? "host" : h;
}

std::string random_hex() {
  unsigned char bytes[8];
  size_t got = 0;
  while (got < sizeof(bytes)) {
    const ssize_t n = ::getrandom(bytes + got, sizeof(bytes) - got, 0);
    if (n < 0 && errno == EINTR) continue;
    DSP_DEMAND(n > 0, "cannot draw a random temporary name: " << std::strerror(errno));
    got += static_cast<size_t>(n);
  }
  char out[17];
  for (int i = 0; i < 8; ++i) std::snprintf(out + 2 * i, 3, "%02x", bytes[i]);
  return out;
}

// "<name>.tmp.<host>.<pid>.<16 random hex digits>": the random part makes the name
// unpredictable; host and pid let the next run tell a dead writer's leftover from a live one's.
// O_EXCL | O_NOFOLLOW: never opens a file or symlink someone planted under that name.
int open_temporary(const std::string& path, std::string& temporary) {
  const std::string prefix = path + ".tmp." + host_name() + "." + std::to_string(::getpid()) + ".";
  for (int attempt = 0; attempt < 16; ++attempt) {
    temporary = prefix + random_hex();
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd >= 0 || errno != EEXIST) return fd;
  }
  errno = EEXIST;
  return -1;
}

// Writes and syncs `content` into a fresh temporary beside `path`; returns its name.
std::string write_temporary(const std::string& path, const std::string& content) {
  std::string temporary;
  const int fd = open_temporary(path, temporary);
  DSP_DEMAND(fd >= 0, "cannot write '" << path << "': " << std::strerror(errno));
  size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int saved = errno;
      ::close(fd);
      ::unlink(temporary.c_str());
      DSP_FAIL("cannot write '" << path << "': " << std::strerror(saved));
    }
    written += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int saved = errno;
    ::close(fd);
    ::unlink(temporary.c_str());
    DSP_FAIL("cannot write '" << path << "': " << std::strerror(saved));
  }
  if (::close(fd) != 0) {
    const int saved = errno;
    ::unlink(temporary.c_str());
    DSP_FAIL("cannot write '" << path << "': " << std::strerror(saved));
  }
  return temporary;
}

// The writer of a temporary's name, when it is one of ours: its target's name, host and pid.
bool parse_temporary(const std::string& name, std::string& target, std::string& host, long& pid) {
  const size_t tmp = name.rfind(".tmp.");
  if (tmp == std::string::npos) return false;
  target = name.substr(0, tmp);
  std::string rest = name.substr(tmp + 5);  // <host>.<pid>[.<random>]
  size_t dot = rest.rfind('.');
  if (dot == std::string::npos) return false;
  const std::string last = rest.substr(dot + 1);
  const bool random_tail = last.size() == 16 && last.find_first_not_of("0123456789abcdef") == std::string::npos;
  if (random_tail) {
    rest.resize(dot);  // older builds wrote <host>.<pid> without the random part
    dot = rest.rfind('.');
    if (dot == std::string::npos) return false;
  }
  const std::string digits = rest.substr(dot + 1);
  if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) return false;
  host = rest.substr(0, dot);
  pid = std::stol(digits);
  return !host.empty() && pid > 0;
}

constexpr const char* kScratchTarget = ".scratch";

// The regular files directly in a scratch directory, then the directory itself (anything else
// in it, which we never put there, keeps it).
void remove_scratch(const std::string& dir) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    std::error_code type_ec;
    if (entry.symlink_status(type_ec).type() == std::filesystem::file_type::regular) ::unlink(entry.path().c_str());
  }
  ::rmdir(dir.c_str());
}
}  // namespace

void write_file_atomically(const std::string& path, const std::string& content) {
  write_files_atomically({{path, content}});
}

void write_files_atomically(const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<std::string> temporaries;
  try {
    for (const auto& [path, content] : files) temporaries.push_back(write_temporary(path, content));
  } catch (...) {
    for (const auto& t : temporaries) ::unlink(t.c_str());
    throw;
  }
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string& path = files[i].first;
    if (::rename(temporaries[i].c_str(), path.c_str()) != 0) {
      const int saved = errno;
      for (size_t j = i; j < files.size(); ++j) ::unlink(temporaries[j].c_str());
      DSP_FAIL("cannot move the finished file into '" << path << "': " << std::strerror(saved));
    }
    fsync_directory_of(std::filesystem::path(path));
  }
}

int remove_stale_temporaries(const std::string& dir, const std::function<bool(const std::string& target)>& ours) {
  const std::string here = host_name();
  int removed = 0;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    std::string target, host;
    long pid = 0;
    if (!parse_temporary(name, target, host, pid) || host != here) continue;
    if (pid == ::getpid()) continue;
    const bool scratch = target == kScratchTarget;
    if (!scratch && !ours(target)) continue;
    // Only a writer that is certainly gone: EPERM means the pid is alive (someone else's).
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    std::error_code type_ec;
    const auto type = entry.symlink_status(type_ec).type();
    if (scratch && type == std::filesystem::file_type::directory) {
      remove_scratch(entry.path().string());
      removed += !std::filesystem::exists(entry.path(), type_ec);
    } else if (!scratch && type == std::filesystem::file_type::regular && ::unlink(entry.path().c_str()) == 0) {
      ++removed;
    }
  }
  return removed;
}

ScratchDirectory::ScratchDirectory(const std::string& parent) : parent_(parent) {
  const std::string prefix = parent + "/" + kScratchTarget + ".tmp." + host_name() + "." + std::to_string(::getpid()) + ".";
  for (int attempt = 0; attempt < 16; ++attempt) {
    path_ = prefix + random_hex();
    if (::mkdir(path_.c_str(), 0700) == 0) return;
    if (errno != EEXIST) break;
  }
  const int saved = errno;
  DSP_FAIL("cannot create a scratch directory in '" << parent << "': " << std::strerror(saved));
}

ScratchDirectory::~ScratchDirectory() { remove_scratch(path_); }

bool ScratchDirectory::publish(const std::string& name) const {
  const std::string from = path_ + "/" + name;
  struct stat st {};
  if (::lstat(from.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
  const std::string to = parent_ + "/" + name;
  if (::rename(from.c_str(), to.c_str()) != 0) return false;
  fsync_directory_of(std::filesystem::path(to));
  return true;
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
  std::string probe;
  const int fd = open_temporary(dir + "/.dspbench_probe", probe);
  DSP_DEMAND(fd >= 0, "cannot write into '" << dir << "': " << std::strerror(errno));
  // One byte really written and synced: a full disk fails here, not after hours of training.
  const bool ok = ::write(fd, "x", 1) == 1 && ::fsync(fd) == 0;
  const int saved = errno;
  ::close(fd);
  ::unlink(probe.c_str());
  DSP_DEMAND(ok, "cannot write into '" << dir << "': " << std::strerror(saved));
}

}  // namespace dspbench
