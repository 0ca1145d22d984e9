#include "core/provenance.hpp"

#include <unistd.h>

#include <Eigen/Core>
#include <LinearMath/btScalar.h>
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <numeric>

#include "core/build_info.hpp"

namespace dspbench {

namespace {
// From Bullet's own headers (BT_BULLET_VERSION, e.g. 324 → "3.24"): Debian's FindBullet sets no
// version variable, and a Bullet upgrade must change the cache key.
std::string bullet_version() {
  const int v = btGetVersion();
  char out[32];
  std::snprintf(out, sizeof(out), "%d.%02d", v / 100, v % 100);
  return out;
}
}  // namespace

KeyValues build_provenance() {
  return {
      {"dspbench_version", build_info::kVersion},
      {"git_commit", build_info::kGitCommit},
      {"source_digest", build_info::kSourceDigest},
      {"compiler", build_info::kCompiler},
      {"build_type", build_info::kBuildType},
      {"cxx_flags", build_info::kCxxFlags},
      {"bullet_version", bullet_version()},
      {"eigen_version", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                            std::to_string(EIGEN_MINOR_VERSION)},
      {"eigen_simd", Eigen::SimdInstructionSetsInUse()},
  };
}

KeyValues run_context() {
  char host[256] = {0};
  ::gethostname(host, sizeof(host) - 1);
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  ::gmtime_r(&now, &utc);
  char date[32];
  std::strftime(date, sizeof(date), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return {{"host", host}, {"date", date}};
}

uint64_t fnv1a64(const void* data, size_t size, uint64_t seed) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  uint64_t h = seed;
  for (size_t i = 0; i < size; ++i) {
    h ^= bytes[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string hex_digest(const std::string& text) {
  char out[17];
  std::snprintf(out, sizeof(out), "%016llx", static_cast<unsigned long long>(fnv1a64(text.data(), text.size())));
  return out;
}

std::string canonical_text(const KeyValues& config) {
  std::string text;
  for (const auto& [key, value] : config) text += key + "=" + value + ";";
  return text;
}

size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), size_t{0});
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) == std::tolower(static_cast<unsigned char>(b[j - 1]));
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string unknown_name_message(const std::string& what, const std::string& given,
                                 const std::vector<std::string>& known) {
  std::string message = "unknown " + what + " '" + given + "'";
  if (!known.empty()) {
    const auto nearest = std::min_element(known.begin(), known.end(), [&](const auto& x, const auto& y) {
      return edit_distance(given, x) < edit_distance(given, y);
    });
    if (edit_distance(given, *nearest) <= std::max<size_t>(2, nearest->size() / 3))
      message += "; did you mean '" + *nearest + "'?";
    message += " (known:";
    for (size_t i = 0; i < known.size(); ++i) message += (i ? ", " : " ") + known[i];
    message += ")";
  }
  return message;
}

}  // namespace dspbench
