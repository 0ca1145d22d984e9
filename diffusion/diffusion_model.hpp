// The DSP diffusion policy: ContinuousDiffusionSDE (VP, ε- or x0-prediction) around a
// PearceNetwork, trained with AdamW + EMA and sampled with the N-step DDPM solver (spec §5–§7).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/rng.hpp"
#include "core/tensor.hpp"
#include "diffusion/noise_schedule.hpp"
#include "diffusion/pearce_network.hpp"
#include "nn/optim.hpp"
#include "nn/parameter_store.hpp"

namespace dspbench::diffusion {

struct DiffusionOptions {
  int obs_dim = 0;
  int act_dim = 0;
  int obs_steps = 1;
  int emb_dim = 128;
  int hidden_dim = 512;
  std::string schedule = "cosine";  // "linear" | "cosine"
  bool predict_noise = true;        // false: the network predicts x0
  int sample_steps = 5;
  float ema_rate = 0.995f;
  float lr = 2e-4f;
  float weight_decay = 1e-5f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float adam_eps = 1e-8f;
  float temperature = 1.0f;  // scales the sampler's initial noise only
  bool clip_actions = true;  // keep x̂0 and the final action in [−1, 1]
  // Classifier-free guidance weight. Only 1 (pure conditional) is implemented.
  float guidance_weight = 1.0f;
  // Operands of the network's matrix products (nn/gemm.hpp), training and sampling; the
  // weights, AdamW's moments and the EMA are fp32 either way. bf16 is refused on a CPU without
  // AVX-512 BF16.
  nn::Precision precision = nn::Precision::kFp32;
};

// Every option as (key, value) text, for provenance records. `precision` is listed only when it is
// not fp32, so that fp32 rows keep the method options they always had (profile.precision is in
// every row).
std::vector<std::pair<std::string, std::string>> option_pairs(const DiffusionOptions& options);

class DiffusionModel {
 public:
  // The EMA copy starts equal to the freshly initialised weights.
  DiffusionModel(const DiffusionOptions& options, int batch_size, Rng& init_rng);

  // One optimisation step on normalised obs (B × To·O) and actions (B × A, in [−1, 1]).
  // sample_weight (B values ≥ 0, nullptr = all 1) weights each sample's MSE in the mean;
  // weight 0 removes a sample from loss and gradient. If every weight is 0 nothing is
  // updated and 0 is returned. Returns the (weighted mean) loss.
  float train_step(const MatRM& obs, const MatRM& act, const float* sample_weight, Rng& rng);

  // Loss and parameter gradients (in parameters().grads()) for explicit diffusion times t
  // (B) and noise eps (B × A), without an optimizer step. Returns 0 (and zero gradients)
  // when all weights are 0. train_step = draws + this + AdamW + EMA.
  float compute_gradients(const MatRM& obs, const MatRM& act, const float* t, const MatRM& eps,
                          const float* sample_weight);

  // DDPM sampling for any batch size; actions_out is resized to obs.rows() × A.
  void sample(const MatRM& obs, MatRM& actions_out, Rng& rng, bool use_ema = true);
  // One deterministic action per observation: DDIM with η = 0 from x_T = 0 on the same time
  // grid (x_{i−1} = α_{i−1} x̂0 + σ_{i−1} ε̂), drawing nothing. DSP's "ddim" scoring reading.
  void sample_deterministic(const MatRM& obs, MatRM& actions_out, bool use_ema = true);

  int64_t step_count() const { return optimizer_.step_count(); }
  // Set once the loss or the weights became NaN/Inf; training continues regardless.
  bool non_finite() const { return non_finite_; }
  int batch_size() const { return batch_size_; }
  const DiffusionOptions& options() const { return options_; }
  const NoiseSchedule& schedule() const { return schedule_; }
  const DdpmCoefficients& sampler_coefficients() const { return coeffs_; }
  const PearceNetwork& network() const { return network_; }
  nn::ParameterStore& parameters() { return params_; }
  const nn::ParameterStore& parameters() const { return params_; }
  const nn::ParameterStore& ema_parameters() const { return ema_; }

  // Weights, EMA weights and optimizer state, for snapshots (core/snapshot.hpp): a restored model
  // trains and samples on exactly as the saved one would have. The buffers hold nothing between
  // steps.
  void save(SnapshotWriter& out) const { out(params_, ema_, optimizer_, non_finite_); }
  void restore(SnapshotReader& in) { in(params_, ema_, optimizer_, non_finite_); }

 private:
  DiffusionOptions options_;
  int batch_size_;
  NoiseSchedule schedule_;
  DdpmCoefficients coeffs_;
  nn::ParameterStore params_;
  PearceNetwork network_;
  nn::ParameterStore ema_;
  nn::AdamW optimizer_;
  bool non_finite_ = false;

  // training buffers (batch_size_ rows)
  PearceWorkspace train_ws_;
  MatRM x_t_, eps_, d_out_;
  std::vector<float> t_;
  // the kept samples of a weighted batch, gathered
  MatRM kept_obs_, kept_act_, kept_eps_;
  std::vector<float> kept_t_, kept_w_;
  std::vector<double> row_loss_;
  PearceWorkspace slice_ws_[2];  // row slices of train_ws_, one per compute thread
  // Runs the denoising loop on rows [r0, r0 + n) of x_ (and of obs) in `ws`.
  void denoise_rows(const nn::ParameterStore& weights, const MatRM& obs, Eigen::Index r0, Eigen::Index n,
                    PearceWorkspace& ws, bool deterministic = false);
  // The denoising loop over every row of x_ (split across the compute threads), then the clip.
  void denoise(const nn::ParameterStore& weights, const MatRM& obs, MatRM& actions_out, bool deterministic);

  // sampling buffers (resized to the batch sampled); one workspace per compute thread
  PearceWorkspace sample_ws_[2];
  MatRM x_, noise_;  // noise_: the noise of every step, stacked
};

}  // namespace dspbench::diffusion
