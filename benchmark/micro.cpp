// dspbench_micro: Google Benchmark cases for the hot paths.
//   BM_Stage1Step  one DSP stage-1 training step (forward, backward, AdamW, EMA)
//   BM_Sample5     one 5-step DDPM sampling pass over a batch
//   BM_Stage2Step  sampling + per-sample error + the method's filter (mean threshold, D̃ half the batch) + masked update
//   BM_EnvStep     one env step (48 physics substeps) per registered task
//   BM_FmaPeak     this core's fp32 FMA peak, the reference of every "% of peak"
//   BM_Bf16DotPeak this core's bf16 dot-product peak (VDPBF16PS), the reference of bf16's "% of peak"
//   BM_Gemm        one GEMM of the step's shapes; BM_Stage1Gemms all of a stage-1 step's
//   *Bf16          the same case with bf16 operands and fp32 accumulation (profile precision = "bf16")
// Arguments are named obs/act/threads; --benchmark_format=json adds Google Benchmark's
// context block (date, host, CPU, build type).
#include <benchmark/benchmark.h>

#include <Eigen/Core>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif
#include <vector>

#include "core/rng.hpp"
#include "diffusion/diffusion_model.hpp"
#include "dsp/stage2_filter.hpp"
#include "dsp/thresholds/thresholds.hpp"
#include "envs/env.hpp"
#include "nn/compute_threads.hpp"
#include "nn/gemm.hpp"
#include "nn/parameter_store.hpp"

namespace dspbench {
namespace {

constexpr int kBatch = 256;

struct Fixture {
  diffusion::DiffusionOptions options;
  MatRM obs, act, predicted;
  Rng rng{1};
  std::unique_ptr<diffusion::DiffusionModel> model;

  Fixture(int obs_dim, int act_dim, nn::Precision precision = nn::Precision::kFp32) {
    options.obs_dim = obs_dim;
    options.act_dim = act_dim;
    options.precision = precision;
    Rng init(2);
    model = std::make_unique<diffusion::DiffusionModel>(options, kBatch, init);
    obs = MatRM::Random(kBatch, obs_dim);
    act = MatRM::Random(kBatch, act_dim);
    predicted.resize(kBatch, act_dim);
  }
};

void set_threads(const benchmark::State& state) { nn::set_compute_threads(static_cast<int>(state.range(2))); }

void BM_Stage1Step(benchmark::State& state) {
  set_threads(state);
  Fixture f(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) benchmark::DoNotOptimize(f.model->train_step(f.obs, f.act, nullptr, f.rng));
}

void BM_Sample5(benchmark::State& state) {
  set_threads(state);
  Fixture f(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) {
    f.model->sample(f.obs, f.predicted, f.rng, true);
    benchmark::ClobberMemory();
  }
}

void stage2_step(benchmark::State& state, nn::Precision precision) {
  set_threads(state);
  Fixture f(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), precision);
  std::vector<double> errors(kBatch), scratch;
  std::vector<float> weights(kBatch);
  // Half the batch from D̃, as a (25,25) mix draws it; the method's own filter (dsp/stage2_filter.hpp).
  std::vector<uint8_t> droppable(kBatch);
  for (int i = 0; i < kBatch; ++i) droppable[i] = i % 2;
  const auto& mean = thresholds::find_threshold("mean");
  for (auto _ : state) {
    f.model->sample(f.obs, f.predicted, f.rng, true);
    dsp::action_errors(f.predicted, f.act, errors);
    dsp::filter_samples(mean, errors, droppable, weights, scratch);
    benchmark::DoNotOptimize(f.model->train_step(f.obs, f.act, weights.data(), f.rng));
  }
}
void BM_Stage2Step(benchmark::State& state) { stage2_step(state, nn::Precision::kFp32); }

void network_args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"obs", "act", "threads"});
  b->Args({19, 5, 1})->Args({19, 5, 2})->Args({35, 10, 1})->Args({35, 10, 2});
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}

BENCHMARK(BM_Stage1Step)->Apply(network_args);
BENCHMARK(BM_Sample5)->Apply(network_args);
BENCHMARK(BM_Stage2Step)->Apply(network_args);

// False (and the case skipped) when this build or CPU cannot run bf16.
bool bf16_runs(benchmark::State& state) {
  if (nn::bf16_available()) return true;
  state.SkipWithError("no AVX-512 BF16 in this build or CPU");
  return false;
}

void BM_Stage1StepBf16(benchmark::State& state) {
  if (!bf16_runs(state)) return;
  set_threads(state);
  Fixture f(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), nn::Precision::kBf16);
  for (auto _ : state) benchmark::DoNotOptimize(f.model->train_step(f.obs, f.act, nullptr, f.rng));
}

void BM_Sample5Bf16(benchmark::State& state) {
  if (!bf16_runs(state)) return;
  set_threads(state);
  Fixture f(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), nn::Precision::kBf16);
  for (auto _ : state) {
    f.model->sample(f.obs, f.predicted, f.rng, true);
    benchmark::ClobberMemory();
  }
}

void BM_Stage2StepBf16(benchmark::State& state) {
  if (bf16_runs(state)) stage2_step(state, nn::Precision::kBf16);
}

BENCHMARK(BM_Stage1StepBf16)->Apply(network_args);
BENCHMARK(BM_Sample5Bf16)->Apply(network_args);
BENCHMARK(BM_Stage2StepBf16)->Apply(network_args);

// The FMA peak of one core, measured in the same run as the other cases so that a "% of peak"
// compares like with like: 16 independent chains of 512-bit FMAs (2 pipes × 4-cycle latency
// need at least 8 in flight), 2 flops per lane.
void BM_FmaPeak(benchmark::State& state) {
#if defined(__AVX512F__)
  constexpr int kChains = 16;
  constexpr long kRounds = 1 << 16;
  __m512 acc[kChains];
  for (int i = 0; i < kChains; ++i) acc[i] = _mm512_set1_ps(1.0f + 1e-7f * static_cast<float>(i));
  const __m512 mul = _mm512_set1_ps(0.9999999f), add = _mm512_set1_ps(1e-7f);
  for (auto _ : state) {
    for (long r = 0; r < kRounds; ++r) {
#pragma GCC unroll 16
      for (int i = 0; i < kChains; ++i) acc[i] = _mm512_fmadd_ps(acc[i], mul, add);
    }
    for (int i = 0; i < kChains; ++i) benchmark::DoNotOptimize(acc[i]);
  }
  state.counters["GFLOPs"] = benchmark::Counter(2.0 * 16 * kChains * kRounds * static_cast<double>(state.iterations()),
                                                benchmark::Counter::kIsRate, benchmark::Counter::kIs1000);
#else
  state.SkipWithError("built without AVX-512");
#endif
}
BENCHMARK(BM_FmaPeak)->Unit(benchmark::kMicrosecond)->UseRealTime();

// The bf16 counterpart of BM_FmaPeak: 16 independent chains of 512-bit VDPBF16PS, each 32
// bf16 products added into 16 fp32 lanes, counted as 64 flops (a multiply and an add per product).
void BM_Bf16DotPeak(benchmark::State& state) {
#if defined(__AVX512BF16__)
  if (!bf16_runs(state)) return;
  constexpr int kChains = 16;
  constexpr long kRounds = 1 << 16;
  __m512 acc[kChains];
  for (int i = 0; i < kChains; ++i) acc[i] = _mm512_set1_ps(1.0f + 1e-7f * static_cast<float>(i));
  const __m512bh x = _mm512_cvtne2ps_pbh(_mm512_set1_ps(0.5f), _mm512_set1_ps(1e-3f));
  const __m512bh y = _mm512_cvtne2ps_pbh(_mm512_set1_ps(-1e-3f), _mm512_set1_ps(0.25f));
  for (auto _ : state) {
    for (long r = 0; r < kRounds; ++r) {
#pragma GCC unroll 16
      for (int i = 0; i < kChains; ++i) acc[i] = _mm512_dpbf16_ps(acc[i], x, y);
    }
    for (int i = 0; i < kChains; ++i) benchmark::DoNotOptimize(acc[i]);
  }
  state.counters["GFLOPs"] = benchmark::Counter(64.0 * kChains * kRounds * static_cast<double>(state.iterations()),
                                                benchmark::Counter::kIsRate, benchmark::Counter::kIs1000);
#else
  state.SkipWithError("built without AVX-512 BF16");
#endif
}
BENCHMARK(BM_Bf16DotPeak)->Unit(benchmark::kMicrosecond)->UseRealTime();

// One GEMM of the training step's shapes: args m, n, k, op(a) transposed, op(b) transposed.
void gemm_case(benchmark::State& state, nn::Precision precision) {
  const Eigen::Index m = state.range(0), n = state.range(1), k = state.range(2);
  const bool ta = state.range(3) != 0, tb = state.range(4) != 0;
  const MatRM a = ta ? MatRM::Random(k, m) : MatRM::Random(m, k);
  const MatRM b = tb ? MatRM::Random(n, k) : MatRM::Random(k, n);
  MatRM c(m, n);
  for (auto _ : state) {
    nn::gemm(a, ta ? nn::Op::kTranspose : nn::Op::kNone, b, tb ? nn::Op::kTranspose : nn::Op::kNone, c, false,
             precision);
    benchmark::ClobberMemory();
  }
  state.counters["GFLOPs"] = benchmark::Counter(2.0 * m * n * k * state.iterations(), benchmark::Counter::kIsRate,
                                                benchmark::Counter::kIs1000);
}
void BM_Gemm(benchmark::State& state) { gemm_case(state, nn::Precision::kFp32); }
void BM_GemmBf16(benchmark::State& state) {
  if (bf16_runs(state)) gemm_case(state, nn::Precision::kBf16);
}
void gemm_shapes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"m", "n", "k", "ta", "tb"})
    ->Args({256, 512, 518, 0, 1})   // fc1/fc2 forward  Y = X·Wᵀ
    ->Args({256, 512, 384, 0, 1})   // fc0 forward
    ->Args({256, 512, 512, 0, 0})   // fc1/fc2 dX = dY·W
    ->Args({512, 518, 256, 1, 0})   // fc1/fc2 dW = dYᵀ·X
    ->Args({256, 128, 128, 0, 1})   // embedding layers
    ->Args({256, 5, 518, 0, 1})     // head forward
    ->Args({5, 518, 256, 1, 0})     // head dW
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
}
BENCHMARK(BM_Gemm)->Apply(gemm_shapes);
BENCHMARK(BM_GemmBf16)->Apply(gemm_shapes);

// Only the matrix products of one stage-1 step (obs 19, act 5), each on operands of its own
// like in the step, without the optimiser, normalisation, activations and copies: the floor
// below which no change outside the GEMM kernel can bring BM_Stage1Step.
// {m, n, k, op(a) transposed, op(b) transposed}, in the step's order.
constexpr int kStage1Gemms[][5] = {
    // forward: condition net, action embedding, three trunk layers, head
    {256, 128, 19, 0, 1}, {256, 128, 128, 0, 1}, {256, 128, 5, 0, 1}, {256, 128, 128, 0, 1},
    {256, 512, 384, 0, 1}, {256, 512, 518, 0, 1}, {256, 512, 518, 0, 1}, {256, 5, 518, 0, 1},
    // input gradients (the first trunk layer's only for its embedding and condition columns)
    {256, 512, 5, 0, 0}, {256, 512, 512, 0, 0}, {256, 512, 512, 0, 0}, {256, 128, 512, 0, 0},
    {256, 128, 512, 0, 0}, {256, 128, 128, 0, 0}, {256, 128, 128, 0, 0},
    // weight gradients
    {5, 518, 256, 1, 0}, {512, 518, 256, 1, 0}, {512, 518, 256, 1, 0}, {512, 384, 256, 1, 0},
    {128, 128, 256, 1, 0}, {128, 5, 256, 1, 0}, {128, 128, 256, 1, 0}, {128, 19, 256, 1, 0}};

void stage1_gemms(benchmark::State& state, nn::Precision precision) {
  nn::set_compute_threads(static_cast<int>(state.range(0)));
  // All operands in one arena on huge pages, as the step's parameters and activations are;
  // each starts on a 64-byte boundary.
  const auto padded = [](Eigen::Index rows, Eigen::Index cols) { return (rows * cols + 15) / 16 * 16; };
  Eigen::Index floats = 0;
  double flops = 0;
  for (const auto& g : kStage1Gemms) {
    const Eigen::Index m = g[0], n = g[1], k = g[2];
    floats += padded(m, k) + padded(k, n) + padded(m, n);
    flops += 2.0 * static_cast<double>(m * n * k);
  }
  nn::FloatBuffer arena(static_cast<size_t>(floats));
  Rng rng(4);
  for (float& x : arena) x = static_cast<float>(rng.uniform(-1.0, 1.0));
  struct Product {
    nn::MapRM a, b, c;
    nn::Op op_a, op_b;
  };
  std::vector<Product> products;
  float* next = arena.data();
  auto carve = [&](Eigen::Index rows, Eigen::Index cols) {
    nn::MapRM view(next, rows, cols);
    next += padded(rows, cols);
    return view;
  };
  for (const auto& g : kStage1Gemms) {
    const Eigen::Index m = g[0], n = g[1], k = g[2];
    const bool ta = g[3] != 0, tb = g[4] != 0;
    nn::MapRM a = ta ? carve(k, m) : carve(m, k);
    nn::MapRM b = tb ? carve(n, k) : carve(k, n);
    products.push_back({a, b, carve(m, n), ta ? nn::Op::kTranspose : nn::Op::kNone,
                        tb ? nn::Op::kTranspose : nn::Op::kNone});
  }
  for (auto _ : state) {
    for (auto& p : products) nn::gemm(p.a, p.op_a, p.b, p.op_b, p.c, false, precision);
    benchmark::ClobberMemory();
  }
  state.counters["GFLOPs"] =
      benchmark::Counter(flops * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate,
                         benchmark::Counter::kIs1000);
}
void BM_Stage1Gemms(benchmark::State& state) { stage1_gemms(state, nn::Precision::kFp32); }
void BM_Stage1GemmsBf16(benchmark::State& state) {
  if (bf16_runs(state)) stage1_gemms(state, nn::Precision::kBf16);
}
BENCHMARK(BM_Stage1Gemms)->ArgNames({"threads"})->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Stage1GemmsBf16)->ArgNames({"threads"})->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EnvStep(benchmark::State& state, std::string task) {
  auto env = make_env(task);
  const TaskSpec& spec = env->spec();
  Rng rng(3);
  uint64_t episode = 0;
  env->reset(episode);
  auto expert = env->make_expert(0, rng);
  int t = 0;
  for (auto _ : state) {
    if (t == spec.horizon) {
      state.PauseTiming();
      env->reset(++episode);
      expert = env->make_expert(0, rng);
      t = 0;
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(env->step(expert->act()));
    ++t;
  }
  state.counters["steps_per_second"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

const int kRegisterEnvSteps = [] {
  for (const auto& entry : task_registry())
    benchmark::RegisterBenchmark(("BM_EnvStep/" + entry.name).c_str(), BM_EnvStep, entry.name)
        ->Unit(benchmark::kMicrosecond)->UseRealTime();
  return 0;
}();

}  // namespace
}  // namespace dspbench

BENCHMARK_MAIN();
