// The profile's `precision` (nn/gemm.hpp) in the diffusion model: fp32, the default, keeps the
// bits it had before bf16 existed (a pinned digest); bf16 trains and samples bit-identically on
// one and two compute threads.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "core/rng.hpp"
#include "diffusion/diffusion_model.hpp"
#include "nn/compute_threads.hpp"
#include "nn/gemm.hpp"

namespace dspbench::diffusion {
namespace {

// FNV-1a over the bytes of floats.
struct Digest {
  uint64_t h = 1469598103934665603ull;
  void add(const float* x, size_t n) {
    const auto* p = reinterpret_cast<const unsigned char*>(x);
    for (size_t i = 0; i < n * sizeof(float); ++i) h = (h ^ p[i]) * 1099511628211ull;
  }
};

struct RunResult {
  std::vector<float> params, ema, losses;
  MatRM sampled;
  uint64_t digest = 0;
};

// A small model (the smoke profile's widths), three steps, a weighted step and a sampling pass.
RunResult small_run(int threads, nn::Precision precision = nn::Precision::kFp32) {
  const nn::ScopedComputeThreads scope(threads);
  DiffusionOptions o;
  o.precision = precision;
  o.obs_dim = 19;
  o.act_dim = 5;
  o.hidden_dim = 64;
  o.emb_dim = 32;
  constexpr int kBatch = 96;
  Rng init(11), rng(12), data(13);
  DiffusionModel model(o, kBatch, init);
  MatRM obs(kBatch, 19), act(kBatch, 5);
  std::vector<float> weights(kBatch);
  RunResult r;
  for (int step = 0; step < 4; ++step) {
    for (Eigen::Index i = 0; i < obs.size(); ++i) obs.data()[i] = static_cast<float>(data.uniform(-1, 1));
    for (Eigen::Index i = 0; i < act.size(); ++i) act.data()[i] = static_cast<float>(data.uniform(-1, 1));
    for (float& w : weights) w = data.uniform(0, 1) < 0.7 ? 1.0f : 0.0f;
    r.losses.push_back(model.train_step(obs, act, step == 3 ? weights.data() : nullptr, rng));
  }
  model.sample(obs, r.sampled, rng);
  const auto& p = model.parameters().value_buffer();
  const auto& e = model.ema_parameters().value_buffer();
  r.params.assign(p.begin(), p.end());
  r.ema.assign(e.begin(), e.end());
  Digest d;
  d.add(r.params.data(), r.params.size());
  d.add(r.ema.data(), r.ema.size());
  d.add(r.losses.data(), r.losses.size());
  d.add(r.sampled.data(), static_cast<size_t>(r.sampled.size()));
  r.digest = d.h;
  return r;
}

// Pinned on main at a2610d9, before `precision` existed, in the AVX-512 build (-O3 -march=native,
// GCC 12): fp32 must never move. (Eigen's fallback kernel without AVX-512 has other bits.)
TEST(Precision, Fp32DefaultKeepsItsPinnedDigest) {
  const RunResult one = small_run(1);
  EXPECT_EQ(small_run(2).digest, one.digest);
#if !defined(__AVX512F__)
  GTEST_SKIP() << "the digest is pinned for the AVX-512 kernels";
#elif defined(__SANITIZE_ADDRESS__) || !defined(NDEBUG)
  // The sanitizer build compiles at -O2 (CMakeLists.txt), which vectorises the code around the
  // GEMM differently: other bits, the same computation. The pin holds for the Release flags.
  GTEST_SKIP() << "the digest is pinned for the Release build's flags (-O3 -march=native -DNDEBUG)";
#else
  EXPECT_EQ(one.digest, 0x7869c386723fb360ull) << std::hex << one.digest;
#endif
}

// bf16 is a computation of its own, reproducible on 1 and 2 threads, and close to fp32: the losses
// of the same draws agree to bf16's precision.
TEST(Precision, Bf16RunIsReproducibleAndCloseToFp32) {
  if (!nn::bf16_available()) GTEST_SKIP() << "this build or CPU has no AVX-512 BF16";
  const RunResult bf16 = small_run(1, nn::Precision::kBf16), fp32 = small_run(1);
  EXPECT_EQ(small_run(2, nn::Precision::kBf16).digest, bf16.digest);
  EXPECT_NE(bf16.digest, fp32.digest);
  ASSERT_EQ(bf16.losses.size(), fp32.losses.size());
  for (size_t i = 0; i < bf16.losses.size(); ++i)
    EXPECT_NEAR(bf16.losses[i], fp32.losses[i], 0.02 * fp32.losses[i]) << "step " << i;
}

// Method options list the precision only when it is not fp32 (fp32 rows keep their options).
TEST(Precision, OptionPairsNameOnlyANonDefaultPrecision) {
  DiffusionOptions o;
  o.obs_dim = 3;
  o.act_dim = 2;
  for (const auto& kv : option_pairs(o)) EXPECT_NE(kv.first, "precision");
  o.precision = nn::Precision::kBf16;
  EXPECT_EQ(option_pairs(o).back(), (std::pair<std::string, std::string>{"precision", "bf16"}));
}

}  // namespace
}  // namespace dspbench::diffusion
