#include "nn/optim.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "nn/compute_threads.hpp"

namespace dspbench::nn {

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
  const float step_size = static_cast<float>(options_.lr / bc1);
  const float sqrt_bc2 = static_cast<float>(std::sqrt(bc2));
  const float decay = 1.0f - options_.lr * options_.weight_decay;
  const float b1 = options_.beta1, b2 = options_.beta2, eps = options_.eps;
  const Eigen::Index n = static_cast<Eigen::Index>(m_.size());
  float* p = store.values();
  const float* g = store.grads();
  // Chunks that stay in L1 make the updates (Adam, EMA, the finiteness check) one pass over
  // memory; chunks are independent, so the compute threads split them.
  constexpr Eigen::Index kChunk = 1024;
  bool finite[kMaxComputeThreads] = {true, true};
  for_each_part(n >= 16 * kChunk, [&](int part, int parts) {
    const auto [begin, end] = part_range(n, part, parts, kChunk);
    float bad = 0.0f;
    for (Eigen::Index start = begin; start < end; start += kChunk) {
      const Eigen::Index len = std::min(kChunk, end - start);
      Eigen::Map<Eigen::ArrayXf> pc(p + start, len);
      Eigen::Map<const Eigen::ArrayXf> gc(g + start, len);
      Eigen::Map<Eigen::ArrayXf> mc(m_.data() + start, len);
      Eigen::Map<Eigen::ArrayXf> vc(v_.data() + start, len);
      mc = b1 * mc + (1.0f - b1) * gc;
      vc = b2 * vc + (1.0f - b2) * gc.square();
      pc = pc * decay - step_size * mc / (vc.sqrt() / sqrt_bc2 + eps);
      // x*0 is 0 for finite x and NaN otherwise.
      bad += (pc * 0.0f).sum();
      if (ema) {
        Eigen::Map<Eigen::ArrayXf> ec(ema + start, len);
        ec = ema_rate * ec + (1.0f - ema_rate) * pc;
      }
    }
    finite[part] = bad == 0.0f;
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
