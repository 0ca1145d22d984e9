// The only source of randomness in the suite.
//
// std:: distributions differ between standard libraries, so every draw is computed here
// from raw 64-bit words: the same seed gives the same bytes on any platform. An Rng is
// always passed down explicitly; there is no global engine.
#pragma once

#include <cstdint>
#include <string_view>

namespace dspbench {

// xoshiro256** seeded through splitmix64.
class Rng {
 public:
  explicit Rng(uint64_t seed);

  uint64_t next_u64();
  // Uniform on [0, 1) with 53 random bits.
  double uniform();
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Unbiased integer in [0, n).
  uint64_t below(uint64_t n);
  // Standard normal (Box–Muller; the spare value is cached, and is part of the state).
  double normal();
  double normal(double mean, double stddev) { return mean + stddev * normal(); }
  // Poisson(lambda), by inversion; lambda is small everywhere in the suite.
  int poisson(double lambda);
  bool bernoulli(double p) { return uniform() < p; }

  // An independent engine for a named sub-stream: children of one parent with different
  // tags never share state, and deriving a child does not advance the parent.
  Rng child(std::string_view tag) const;
  Rng child(uint64_t index) const;

  // The whole state (engine words and the cached normal), for snapshots (core/snapshot.hpp):
  // an engine restored from it continues its stream exactly where the saved one was.
  struct State {
    uint64_t words[4];
    double spare_normal;
    bool has_spare_normal;
  };
  State state() const;
  void restore(const State& state);

 private:
  Rng() = default;
  uint64_t s_[4] = {0, 0, 0, 0};
  double spare_normal_ = 0.0;
  bool has_spare_normal_ = false;
};

// Mixes a seed with a tag (FNV-1a of the tag through splitmix64): seeds for demos,
// evaluation and initialisation are derived from one user seed and never collide.
uint64_t derive_seed(uint64_t seed, std::string_view tag);
uint64_t splitmix64(uint64_t& state);

}  // namespace dspbench
