// Snapshots of a training run in progress (results/cells/<key>.resume, CellStore::resume_path):
// what a cell killed mid-training needs to continue exactly as if it had never stopped.
//
// A writer appends values and a reader takes them back in the same order. So that the two
// orders cannot drift apart, each piece of state lists its values once, in a function of `io`
// that serves both directions:
//
//   template <class Io, class Self> static void snapshot_fields(Io& io, Self& x) { io(x.a, x.b); }
//   auto state = [&](auto& io) { io(model, train_rng, outcome); };
//
// Values: bool, arithmetic types, std::string, std::vector of any value, Rng, a struct with a
// static snapshot_fields(io, self), and a class with save(SnapshotWriter&) const and
// restore(SnapshotReader&) (for state whose restore must check sizes, like a model's weights).
//
// The file is the line "dspbench snapshot\n", a u32 format version, the u64 payload length, the
// u64 FNV-1a 64 of the payload, then the payload. Values are stored in the machine's byte order:
// a snapshot is only read back under the cache key it was written for, and that key names the
// build (sources, compiler, flags), so no other build ever reads it.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.hpp"
#include "core/rng.hpp"

namespace dspbench {

// A snapshot that cannot be used (unreadable, truncated, damaged, of another format version or
// another run); the text names the file and the reason. Whoever resumes catches this one type
// and starts from step 0 instead.
class SnapshotError : public Error {
 public:
  using Error::Error;
};

namespace snapshot_detail {
template <class T>
struct is_vector : std::false_type {};
template <class T, class A>
struct is_vector<std::vector<T, A>> : std::true_type {};
}  // namespace snapshot_detail

class SnapshotWriter {
 public:
  template <class... T>
  void operator()(const T&... values) {
    (put(values), ...);
  }
  const std::string& bytes() const { return bytes_; }

 private:
  // An empty vector's data() may be null, which memcpy and append must not see even for 0 bytes.
  void append(const void* data, size_t size) {
    if (size > 0) bytes_.append(static_cast<const char*>(data), size);
  }
  template <class T>
  void put(const T& value);

  std::string bytes_;
};

class SnapshotReader {
 public:
  // `payload` as written by a SnapshotWriter; `file` names the snapshot in every error.
  SnapshotReader(std::string payload, std::string file) : bytes_(std::move(payload)), file_(std::move(file)) {}

  template <class... T>
  void operator()(T&... values) {
    (get(values), ...);
  }
  // A vector whose length the reader already knows (a model's weights): a stored length that
  // differs is an error naming `what`.
  template <class T, class A>
  void same_size(std::vector<T, A>& values, const char* what);
  // Everything has been read; trailing bytes mean the writer wrote something the reader does not know.
  void expect_end() const;
  [[noreturn]] void fail(const std::string& reason) const;
  const std::string& file() const { return file_; }

 private:
  const char* take(size_t size, const char* what);
  template <class T>
  void get(T& value);

  std::string bytes_;
  std::string file_;
  size_t offset_ = 0;
};

// Writes `payload` to `path` atomically (core/atomic_file.hpp) with the magic, version, length
// and checksum; throws Error naming the path when it cannot.
void write_snapshot(const std::string& path, const SnapshotWriter& payload);
// The payload of the snapshot at `path`, checked; throws SnapshotError naming the file and the
// reason when it is unreadable, truncated, damaged or of another format version.
SnapshotReader read_snapshot(const std::string& path);

template <class T>
void SnapshotWriter::put(const T& value) {
  if constexpr (std::is_same_v<T, bool>) {
    const uint8_t byte = value ? 1 : 0;
    append(&byte, 1);
  } else if constexpr (std::is_arithmetic_v<T>) {
    append(&value, sizeof value);
  } else if constexpr (std::is_same_v<T, std::string>) {
    put(static_cast<uint64_t>(value.size()));
    append(value.data(), value.size());
  } else if constexpr (snapshot_detail::is_vector<T>::value) {
    put(static_cast<uint64_t>(value.size()));
    using Element = typename T::value_type;
    if constexpr (std::is_arithmetic_v<Element> && !std::is_same_v<Element, bool>) {
      append(value.data(), value.size() * sizeof(Element));
    } else {
      for (const Element& element : value) put(element);
    }
  } else if constexpr (std::is_same_v<T, Rng>) {
    const Rng::State s = value.state();
    (*this)(s.words[0], s.words[1], s.words[2], s.words[3], s.spare_normal, s.has_spare_normal);
  } else if constexpr (requires(SnapshotWriter& w, const T& x) { T::snapshot_fields(w, x); }) {
    T::snapshot_fields(*this, value);
  } else {
    value.save(*this);
  }
}

template <class T>
void SnapshotReader::get(T& value) {
  if constexpr (std::is_same_v<T, bool>) {
    const uint8_t byte = static_cast<uint8_t>(*take(1, "a flag"));
    if (byte > 1) fail("a flag holds " + std::to_string(byte) + " at offset " + std::to_string(offset_ - 1));
    value = byte == 1;
  } else if constexpr (std::is_arithmetic_v<T>) {
    std::memcpy(&value, take(sizeof value, "a number"), sizeof value);
  } else if constexpr (std::is_same_v<T, std::string>) {
    uint64_t size = 0;
    get(size);
    value.assign(take(size, "a text"), size);
  } else if constexpr (snapshot_detail::is_vector<T>::value) {
    uint64_t size = 0;
    get(size);
    using Element = typename T::value_type;
    // Every element takes at least one byte: a damaged length fails here, before any allocation.
    if (size > bytes_.size() - offset_) fail("a list of " + std::to_string(size) + " values runs past the end");
    value.resize(size);
    if constexpr (std::is_arithmetic_v<Element> && !std::is_same_v<Element, bool>) {
      const char* from = take(size * sizeof(Element), "a list");
      if (size > 0) std::memcpy(value.data(), from, size * sizeof(Element));
    } else {
      for (auto&& element : value) {
        Element e{};
        get(e);
        element = e;
      }
    }
  } else if constexpr (std::is_same_v<T, Rng>) {
    Rng::State s{};
    (*this)(s.words[0], s.words[1], s.words[2], s.words[3], s.spare_normal, s.has_spare_normal);
    value.restore(s);
  } else if constexpr (requires(SnapshotReader& r, T& x) { T::snapshot_fields(r, x); }) {
    T::snapshot_fields(*this, value);
  } else {
    value.restore(*this);
  }
}

template <class T, class A>
void SnapshotReader::same_size(std::vector<T, A>& values, const char* what) {
  static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
  uint64_t size = 0;
  get(size);
  if (size != values.size())
    fail(std::string(what) + " has " + std::to_string(size) + " values, this run " + std::to_string(values.size()));
  const char* from = take(size * sizeof(T), what);
  if (size > 0) std::memcpy(values.data(), from, size * sizeof(T));
}

}  // namespace dspbench
