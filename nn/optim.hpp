// AdamW and EMA as single fused loops over a ParameterStore's flat buffers.
#pragma once

#include <cstdint>

#include "nn/parameter_store.hpp"

namespace dspbench::nn {

struct AdamWOptions {
  float lr = 1e-3f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float eps = 1e-8f;
  float weight_decay = 1e-2f;
};

// torch.optim.AdamW semantics: decoupled decay p ← p·(1 − lr·wd), then the bias-corrected
// Adam step p ← p − lr/(1−β1^t) · m / (sqrt(v)/sqrt(1−β2^t) + eps).
class AdamW {
 public:
  AdamW(std::size_t num_params, const AdamWOptions& options);
  // One update of every parameter; with `ema`, also ema ← rate·ema + (1 − rate)·p in the same
  // pass. Returns false when an updated parameter is not finite.
  bool step(ParameterStore& store, float* ema = nullptr, float ema_rate = 0.0f);
  int64_t step_count() const { return step_; }
  const AdamWOptions& options() const { return options_; }

  // Moments and step count, for snapshots (core/snapshot.hpp); the options are the model's.
  void save(SnapshotWriter& out) const { out(m_, v_, step_); }
  void restore(SnapshotReader& in) {
    in.same_size(m_, "the AdamW first moments");
    in.same_size(v_, "the AdamW second moments");
    in(step_);
  }

 private:
  AdamWOptions options_;
  FloatBuffer m_;
  FloatBuffer v_;
  int64_t step_ = 0;
};

// ema ← rate·ema + (1 − rate)·params, elementwise over n floats.
void ema_update(float* ema, const float* params, std::size_t n, float rate);

}  // namespace dspbench::nn
