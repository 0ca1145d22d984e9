// Training and sampling at the paper's size are bit-identical for 1 and 2 compute threads,
// in fp32 and in bf16, and allocate nothing on the heap after the first step.
#include <gtest/gtest.h>

#include <malloc.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <utility>
#include <vector>

#include "core/rng.hpp"
#include "diffusion/diffusion_model.hpp"
#include "nn/compute_threads.hpp"
#include "nn/gemm.hpp"

// Every heap allocation of the process is counted while g_counting is set: Eigen and
// std::vector reach malloc (or aligned_alloc) whichever allocator they use. AddressSanitizer
// owns malloc itself, so under it the counter is not installed and its tests skip.
#if defined(__SANITIZE_ADDRESS__)
#define DSPBENCH_COUNT_ALLOCATIONS 0
#else
#define DSPBENCH_COUNT_ALLOCATIONS 1
#endif

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
void count() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#if DSPBENCH_COUNT_ALLOCATIONS
extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void* malloc(size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(size_t n, size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t n) {
  count();
  return __libc_realloc(p, n);
}
void* aligned_alloc(size_t alignment, size_t n) {
  count();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, size_t alignment, size_t n) {
  count();
  *out = __libc_memalign(alignment, n);
  return *out ? 0 : ENOMEM;
}
}
#endif

namespace dspbench::diffusion {
namespace {

constexpr int kBatch = 256;

DiffusionOptions paper_options(nn::Precision precision = nn::Precision::kFp32) {
  DiffusionOptions o;
  o.obs_dim = 19;
  o.act_dim = 5;
  o.precision = precision;
  return o;
}

struct Batch {
  MatRM obs, act;
  std::vector<float> weights;
};

Batch make_batch(uint64_t seed) {
  Rng rng(seed);
  Batch b{MatRM(kBatch, 19), MatRM(kBatch, 5), std::vector<float>(kBatch)};
  for (Eigen::Index i = 0; i < b.obs.size(); ++i) b.obs.data()[i] = static_cast<float>(rng.uniform(-1, 1));
  for (Eigen::Index i = 0; i < b.act.size(); ++i) b.act.data()[i] = static_cast<float>(rng.uniform(-1, 1));
  for (int i = 0; i < kBatch; ++i) b.weights[i] = rng.uniform(0, 1) < 0.6 ? 1.0f : 0.0f;
  return b;
}

struct RunResult {
  std::vector<float> params, ema;
  MatRM sampled;
  std::vector<float> losses;
};

// Stage-1 steps, a sampling pass, then weighted (stage-2-like) steps and another pass.
RunResult run(int threads, nn::Precision precision = nn::Precision::kFp32) {
  const nn::ScopedComputeThreads scope(threads);
  Rng init(5), rng(6);
  DiffusionModel model(paper_options(precision), kBatch, init);
  RunResult r;
  for (int step = 0; step < 3; ++step) {
    const Batch b = make_batch(100 + step);
    r.losses.push_back(model.train_step(b.obs, b.act, nullptr, rng));
  }
  const Batch b = make_batch(200);
  model.sample(b.obs, r.sampled, rng);
  for (int step = 0; step < 2; ++step) {
    const Batch w = make_batch(300 + step);
    r.losses.push_back(model.train_step(w.obs, w.act, w.weights.data(), rng));
  }
  MatRM again;
  model.sample(b.obs, again, rng, false);
  r.sampled.conservativeResize(kBatch * 2, Eigen::NoChange);
  r.sampled.bottomRows(kBatch) = again;
  const auto& p = model.parameters().value_buffer();
  const auto& e = model.ema_parameters().value_buffer();
  r.params.assign(p.begin(), p.end());
  r.ema.assign(e.begin(), e.end());
  return r;
}

// Keeps the allocations of the counter test from being optimised away: volatile writes to a
// variable outside the function are never elided.
volatile const void* g_sink = nullptr;
void benchmark_sink(volatile const void* a, volatile const void* b) {
  g_sink = a;
  g_sink = b;
}

bool same_bytes(const float* a, const float* b, size_t n) { return std::memcmp(a, b, n * sizeof(float)) == 0; }

TEST(ComputeThreads, TrainingAndSamplingAreBitIdenticalForOneAndTwoThreads) {
  const RunResult one = run(1), two = run(2);
  ASSERT_EQ(one.params.size(), two.params.size());
  EXPECT_TRUE(same_bytes(one.params.data(), two.params.data(), one.params.size())) << "weights differ";
  EXPECT_TRUE(same_bytes(one.ema.data(), two.ema.data(), one.ema.size())) << "EMA weights differ";
  EXPECT_TRUE(same_bytes(one.losses.data(), two.losses.data(), one.losses.size())) << "losses differ";
  ASSERT_EQ(one.sampled.size(), two.sampled.size());
  EXPECT_TRUE(same_bytes(one.sampled.data(), two.sampled.data(), one.sampled.size())) << "sampled actions differ";
  // And a rerun on one thread repeats itself.
  const RunResult again = run(1);
  EXPECT_TRUE(same_bytes(one.params.data(), again.params.data(), one.params.size()));
}

// The same within bf16 (nn/gemm.hpp): its products have a fixed order of their own.
TEST(ComputeThreads, Bf16TrainingAndSamplingAreBitIdenticalForOneAndTwoThreads) {
  if (!nn::bf16_available()) GTEST_SKIP() << "this build or CPU has no AVX-512 BF16";
  const RunResult one = run(1, nn::Precision::kBf16), two = run(2, nn::Precision::kBf16);
  ASSERT_EQ(one.params.size(), two.params.size());
  EXPECT_TRUE(same_bytes(one.params.data(), two.params.data(), one.params.size())) << "weights differ";
  EXPECT_TRUE(same_bytes(one.ema.data(), two.ema.data(), one.ema.size())) << "EMA weights differ";
  EXPECT_TRUE(same_bytes(one.losses.data(), two.losses.data(), one.losses.size())) << "losses differ";
  ASSERT_EQ(one.sampled.size(), two.sampled.size());
  EXPECT_TRUE(same_bytes(one.sampled.data(), two.sampled.data(), one.sampled.size())) << "sampled actions differ";
  const RunResult again = run(2, nn::Precision::kBf16);
  EXPECT_TRUE(same_bytes(two.params.data(), again.params.data(), two.params.size()));
  // And it is another computation than fp32's.
  const RunResult fp32 = run(1);
  EXPECT_FALSE(same_bytes(one.params.data(), fp32.params.data(), one.params.size()));
}

TEST(ComputeThreads, SettingIsPerCallingThreadAndClamped) {
  nn::set_compute_threads(7);
  EXPECT_EQ(nn::compute_threads(), nn::kMaxComputeThreads);
  nn::set_compute_threads(0);
  EXPECT_EQ(nn::compute_threads(), 1);
  {
    const nn::ScopedComputeThreads scope(2);
    EXPECT_EQ(nn::compute_threads(), 2);
  }
  EXPECT_EQ(nn::compute_threads(), 1);
}

TEST(ComputeThreads, AllocationCounterSeesEigenAndStandardAllocations) {
  if (!DSPBENCH_COUNT_ALLOCATIONS) GTEST_SKIP() << "AddressSanitizer replaces malloc; allocations are not counted";
  g_allocations = 0;
  g_counting = true;
  {
    std::vector<float> v(1000);
    MatRM m(64, 64);
    benchmark_sink(v.data(), m.data());
  }
  g_counting = false;
  EXPECT_GE(g_allocations.load(), 2);
}

TEST(ComputeThreads, NoHeapAllocationInTheTrainingLoopAfterTheFirstStep) {
  if (!DSPBENCH_COUNT_ALLOCATIONS) GTEST_SKIP() << "AddressSanitizer replaces malloc; allocations are not counted";
  for (auto [threads, precision] : {std::pair{1, nn::Precision::kFp32}, std::pair{2, nn::Precision::kFp32},
                                    std::pair{1, nn::Precision::kBf16}, std::pair{2, nn::Precision::kBf16}}) {
    if (precision == nn::Precision::kBf16 && !nn::bf16_available()) continue;
    const nn::ScopedComputeThreads scope(threads);
    Rng init(5), rng(6);
    DiffusionModel model(paper_options(precision), kBatch, init);
    const Batch b = make_batch(1);
    MatRM sampled;
    // First stage-1 step, first sampling pass, first stage-2 step: buffers and the helper
    // thread come into being here.
    model.train_step(b.obs, b.act, nullptr, rng);
    model.sample(b.obs, sampled, rng);
    model.train_step(b.obs, b.act, b.weights.data(), rng);
    g_allocations = 0;
    g_counting = true;
    for (int step = 0; step < 3; ++step) {
      model.train_step(b.obs, b.act, nullptr, rng);
      model.sample(b.obs, sampled, rng);
      model.train_step(b.obs, b.act, b.weights.data(), rng);
    }
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << "heap allocations in the loop with " << threads << " compute threads in "
                                       << nn::precision_name(precision);
  }
}

}  // namespace
}  // namespace dspbench::diffusion
