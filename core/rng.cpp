#include "core/rng.hpp"

#include <cmath>

namespace dspbench {

uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

namespace {
uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
uint64_t fnv1a(std::string_view text) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}
}  // namespace

uint64_t derive_seed(uint64_t seed, std::string_view tag) {
  uint64_t state = seed ^ fnv1a(tag);
  splitmix64(state);
  return splitmix64(state);
}

Rng::Rng(uint64_t seed) {
  uint64_t state = seed;
  for (auto& word : s_) word = splitmix64(state);
}

uint64_t Rng::next_u64() {
  const uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

uint64_t Rng::below(uint64_t n) {
  if (n <= 1) return 0;
  // Lemire-free rejection: discard the biased top slice of the 64-bit range.
  const uint64_t limit = UINT64_MAX - (UINT64_MAX % n);
  uint64_t x;
  do {
    x = next_u64();
  } while (x >= limit);
  return x % n;
}

double Rng::normal() {
  if (has_spare_normal_) {
    has_spare_normal_ = false;
    return spare_normal_;
  }
  double u1;
  do {
    u1 = uniform();
  } while (u1 <= 0.0);
  const double u2 = uniform();
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * M_PI * u2;
  spare_normal_ = radius * std::sin(angle);
  has_spare_normal_ = true;
  return radius * std::cos(angle);
}

int Rng::poisson(double lambda) {
  const double limit = std::exp(-lambda);
  double product = uniform();
  int k = 0;
  while (product > limit) {
    ++k;
    product *= uniform();
  }
  return k;
}

Rng::State Rng::state() const {
  return {{s_[0], s_[1], s_[2], s_[3]}, spare_normal_, has_spare_normal_};
}

void Rng::restore(const State& state) {
  for (int i = 0; i < 4; ++i) s_[i] = state.words[i];
  spare_normal_ = state.spare_normal;
  has_spare_normal_ = state.has_spare_normal;
}

Rng Rng::child(std::string_view tag) const {
  uint64_t mix = s_[0] ^ rotl(s_[1], 13) ^ rotl(s_[2], 29) ^ rotl(s_[3], 47);
  return Rng(derive_seed(mix, tag));
}

Rng Rng::child(uint64_t index) const {
  uint64_t mix = s_[0] ^ rotl(s_[1], 13) ^ rotl(s_[2], 29) ^ rotl(s_[3], 47);
  uint64_t state = mix ^ (index * 0xD1B54A32D192ED03ull);
  splitmix64(state);
  return Rng(splitmix64(state));
}

}  // namespace dspbench
