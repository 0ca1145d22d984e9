#include "nn/optim.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "nn/compute_threads.hpp"

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace dspbench::nn {

namespace {

// Elements [begin, end) of one AdamW (+ EMA) update; false if a parameter became non-finite.
bool adamw_range(Eigen::Index begin, Eigen::Index end, float* p, const float* g, float* m, float* v, float* ema,
                 float b1, float b2, float decay, float scaled_step, float scaled_eps, float ema_rate) {
  Eigen::Index i = begin;
  float bad = 0.0f;  // x·0 is 0 for finite x and NaN otherwise
#if defined(__AVX512F__)
  const __m512 vb1 = _mm512_set1_ps(b1), vb1c = _mm512_set1_ps(1.0f - b1);
  const __m512 vb2 = _mm512_set1_ps(b2), vb2c = _mm512_set1_ps(1.0f - b2);
  const __m512 vdecay = _mm512_set1_ps(decay), vstep = _mm512_set1_ps(scaled_step);
  const __m512 veps = _mm512_set1_ps(scaled_eps), vzero = _mm512_setzero_ps();
  const __m512 vrate = _mm512_set1_ps(ema_rate), vratec = _mm512_set1_ps(1.0f - ema_rate);
  __m512 vbad = _mm512_setzero_ps();
  for (; i + 16 <= end; i += 16) {
    const __m512 gi = _mm512_loadu_ps(g + i);
    const __m512 mi = _mm512_add_ps(_mm512_mul_ps(vb1, _mm512_loadu_ps(m + i)), _mm512_mul_ps(vb1c, gi));
    const __m512 vi =
        _mm512_add_ps(_mm512_mul_ps(vb2, _mm512_loadu_ps(v + i)), _mm512_mul_ps(vb2c, _mm512_mul_ps(gi, gi)));
    const __m512 update = _mm512_div_ps(_mm512_mul_ps(vstep, mi), _mm512_add_ps(_mm512_sqrt_ps(vi), veps));
    const __m512 pi = _mm512_sub_ps(_mm512_mul_ps(_mm512_loadu_ps(p + i), vdecay), update);
    _mm512_storeu_ps(m + i, mi);
    _mm512_storeu_ps(v + i, vi);
    _mm512_storeu_ps(p + i, pi);
    vbad = _mm512_add_ps(vbad, _mm512_mul_ps(pi, vzero));
    if (ema) {
      const __m512 ei = _mm512_add_ps(_mm512_mul_ps(vrate, _mm512_loadu_ps(ema + i)), _mm512_mul_ps(vratec, pi));
      _mm512_storeu_ps(ema + i, ei);
    }
  }
  bad = _mm512_reduce_add_ps(vbad);
#endif
  // The same operations, in the same order, one element at a time.
  for (; i < end; ++i) {
    const float mi = b1 * m[i] + (1.0f - b1) * g[i];
    const float vi = b2 * v[i] + (1.0f - b2) * (g[i] * g[i]);
    const float pi = p[i] * decay - (scaled_step * mi) / (std::sqrt(vi) + scaled_eps);
    m[i] = mi;
    v[i] = vi;
    p[i] = pi;
    bad += pi * 0.0f;
    if (ema) ema[i] = ema_rate * ema[i] + (1.0f - ema_rate) * pi;
  }
  return bad == 0.0f;
}

}  // namespace

AdamW::AdamW(std::size_t num_params, const AdamWOptions& options)
    : options_(options), m_(num_params, 0.0f), v_(num_params, 0.0f) {
  DSP_DEMAND(options.lr >= 0.0f && options.beta1 >= 0.0f && options.beta1 < 1.0f && options.beta2 >= 0.0f &&
                 options.beta2 < 1.0f && options.eps > 0.0f && options.weight_decay >= 0.0f,
             "invalid AdamW options");
}

bool AdamW::step(ParameterStore& store, float* ema, float ema_rate) {
  DSP_DEMAND(store.size() == m_.size(), "AdamW built for " << m_.size() << " params, store has " << store.size());
  ++step_;
  // Bias corrections in double: β2^t for large t loses digits in float.
  const double bc1 = 1.0 - std::pow(static_cast<double>(options_.beta1), static_cast<double>(step_));
  const double bc2 = 1.0 - std::pow(static_cast<double>(options_.beta2), static_cast<double>(step_));
  // m/(sqrt(v)/sqrt(bc2) + eps) = sqrt(bc2)·m/(sqrt(v) + eps·sqrt(bc2)): one division
  // and one square root per element instead of two divisions.
  const float sqrt_bc2 = static_cast<float>(std::sqrt(bc2));
  const float scaled_step = static_cast<float>(options_.lr / bc1 * std::sqrt(bc2));
  const float scaled_eps = options_.eps * sqrt_bc2;
  const float decay = 1.0f - options_.lr * options_.weight_decay;
  const float b1 = options_.beta1, b2 = options_.beta2;
  const Eigen::Index n = static_cast<Eigen::Index>(m_.size());
  float* p = store.values();
  const float* g = store.grads();
  float* m = m_.data();
  float* v = v_.data();
  // One pass over memory updates the moments, the parameters and the EMA and checks
  // finiteness; elements are independent, so the compute threads split them.
  constexpr Eigen::Index kGrain = 1024;
  bool finite[kMaxComputeThreads] = {true, true};
  for_each_part(n >= 16 * kGrain, [&](int part, int parts) {
    const auto [begin, end] = part_range(n, part, parts, kGrain);
    finite[part] = adamw_range(begin, end, p, g, m, v, ema, b1, b2, decay, scaled_step, scaled_eps, ema_rate);
  });
  return finite[0] && finite[1];
}

void ema_update(float* ema, const float* params, std::size_t n, float rate) {
  const Eigen::Index len = static_cast<Eigen::Index>(n);
  Eigen::Map<Eigen::ArrayXf> e(ema, len);
  Eigen::Map<const Eigen::ArrayXf> p(params, len);
  e = rate * e + (1.0f - rate) * p;
}

}  // namespace dspbench::nn
