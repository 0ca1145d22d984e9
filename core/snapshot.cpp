#include "core/snapshot.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/provenance.hpp"

namespace dspbench {

namespace {

constexpr char kMagic[] = "dspbench snapshot\n";
constexpr size_t kMagicSize = sizeof(kMagic) - 1;
// Bump when the payload of any method changes shape; a snapshot of another version is ignored.
constexpr uint32_t kFormatVersion = 1;
constexpr size_t kHeaderSize = kMagicSize + sizeof(uint32_t) + 2 * sizeof(uint64_t);

[[noreturn]] void refuse(const std::string& path, const std::string& reason) {
  throw SnapshotError("snapshot '" + path + "': " + reason);
}

}  // namespace

const char* SnapshotReader::take(size_t size, const char* what) {
  const size_t left = bytes_.size() - offset_;
  if (size > left) {
    std::ostringstream reason;
    reason << "truncated: " << what << " of " << size << " bytes at offset " << offset_ << ", " << left << " left";
    fail(reason.str());
  }
  const char* at = bytes_.data() + offset_;
  offset_ += size;
  return at;
}

void SnapshotReader::expect_end() const {
  if (offset_ != bytes_.size())
    fail(std::to_string(bytes_.size() - offset_) + " bytes left over after the state this build reads");
}

void SnapshotReader::fail(const std::string& reason) const { refuse(file_, reason); }

void write_snapshot(const std::string& path, const SnapshotWriter& payload) {
  const std::string& body = payload.bytes();
  const uint64_t length = body.size();
  const uint64_t checksum = fnv1a64(body.data(), body.size());
  std::string file;
  file.reserve(kHeaderSize + body.size());
  file.append(kMagic, kMagicSize);
  file.append(reinterpret_cast<const char*>(&kFormatVersion), sizeof kFormatVersion);
  file.append(reinterpret_cast<const char*>(&length), sizeof length);
  file.append(reinterpret_cast<const char*>(&checksum), sizeof checksum);
  file += body;
  write_file_atomically(path, file);
}

SnapshotReader read_snapshot(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) refuse(path, std::string("cannot be read: ") + std::strerror(errno));
  std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) refuse(path, "cannot be read: an I/O error");
  if (file.size() < kMagicSize || file.compare(0, kMagicSize, kMagic) != 0) refuse(path, "not a dspbench snapshot");
  if (file.size() < kHeaderSize) refuse(path, "truncated inside its header (" + std::to_string(file.size()) + " bytes)");
  uint32_t version = 0;
  uint64_t length = 0, checksum = 0;
  std::memcpy(&version, file.data() + kMagicSize, sizeof version);
  std::memcpy(&length, file.data() + kMagicSize + sizeof version, sizeof length);
  std::memcpy(&checksum, file.data() + kMagicSize + sizeof version + sizeof length, sizeof checksum);
  if (version != kFormatVersion)
    refuse(path, "format version " + std::to_string(version) + ", this build reads " + std::to_string(kFormatVersion));
  const uint64_t body = file.size() - kHeaderSize;
  if (body != length)
    refuse(path, (body < length ? "truncated: " : "too long: ") + std::to_string(body) + " payload bytes, its header says " +
                     std::to_string(length));
  if (fnv1a64(file.data() + kHeaderSize, body) != checksum) refuse(path, "checksum mismatch (the file is damaged)");
  file.erase(0, kHeaderSize);
  return SnapshotReader(std::move(file), path);
}

}  // namespace dspbench
