// Intra-op parallelism of one training or sampling call, for a cell that owns both cores.
//
// The setting is per calling thread: cells run side by side by the harness (one core each)
// keep 1, a cell given the whole machine sets 2. Work is split into contiguous parts whose
// results do not depend on the split (disjoint output columns or rows, each computed in the
// same order as on one thread), so every result is bit-identical for 1 and 2 threads.
//
// The helper thread of a caller is started on first use and then waits on an atomic flag
// (a short spin, then a futex wait), so dispatching one part costs about a microsecond and
// never allocates.
#pragma once

#include <algorithm>
#include <utility>

namespace dspbench::nn {

// The most threads one caller may use: the caller plus one helper.
constexpr int kMaxComputeThreads = 2;

// Threads the calling thread's nn kernels use (clamped to [1, kMaxComputeThreads]).
void set_compute_threads(int threads);
int compute_threads();

// Sets the calling thread's compute threads for a scope and restores the previous value.
class ScopedComputeThreads {
 public:
  explicit ScopedComputeThreads(int threads) : previous_(compute_threads()) { set_compute_threads(threads); }
  ~ScopedComputeThreads() { set_compute_threads(previous_); }
  ScopedComputeThreads(const ScopedComputeThreads&) = delete;
  ScopedComputeThreads& operator=(const ScopedComputeThreads&) = delete;

 private:
  int previous_;
};

namespace detail {
// Runs fn(ctx, part) for part in [0, parts): part 0 on the caller, the others on its helper.
void run_parts(int parts, void (*fn)(void*, int), void* ctx);
}  // namespace detail

// Calls body(part, parts) for each part: parts is compute_threads(), or 1 when `worth_it` is
// false (too little work to pay for the hand-off). The caller waits for all parts.
template <class Body>
void for_each_part(bool worth_it, Body&& body) {
  const int parts = worth_it ? compute_threads() : 1;
  if (parts == 1) {
    body(0, 1);
    return;
  }
  struct Ctx {
    Body* body;
    int parts;
  } ctx{&body, parts};
  detail::run_parts(parts, [](void* c, int part) {
    auto* x = static_cast<Ctx*>(c);
    (*x->body)(part, x->parts);
  }, &ctx);
}

// [begin, end) of part `part` of `parts` over n items, in contiguous blocks of `grain` items.
inline std::pair<long, long> part_range(long n, int part, int parts, long grain = 1) {
  const long blocks = (n + grain - 1) / grain;
  const long b0 = blocks * part / parts, b1 = blocks * (part + 1) / parts;
  return {std::min(n, b0 * grain), std::min(n, b1 * grain)};
}

}  // namespace dspbench::nn
