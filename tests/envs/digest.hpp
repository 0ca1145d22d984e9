// Digest of an episode for determinism tests: FNV-1a (core/provenance) over the raw bytes of
// doubles, so bit-identical runs, and only those, give identical digests.
#pragma once

#include <cstdint>
#include <vector>

#include "core/provenance.hpp"
#include "core/tensor.hpp"

namespace dspbench::test_support {

struct Digest {
  uint64_t h = 0xcbf29ce484222325ull;
  void add(double v) { h = fnv1a64(&v, sizeof v, h); }
  void add(const VecD& v) { h = fnv1a64(v.data(), sizeof(double) * v.size(), h); }
  void add(const std::vector<double>& v) { h = fnv1a64(v.data(), sizeof(double) * v.size(), h); }
};

}  // namespace dspbench::test_support
