// The DSP noise-prediction network (spec §2–§4): PearceObsCondition + PearceMlp, with
// hand-written forward and backward passes. Parameters of both nets share one store, so
// they are optimised and EMA-averaged together.
#pragma once

#include "core/tensor.hpp"
#include "nn/gemm.hpp"
#include "nn/layers.hpp"
#include "nn/parameter_store.hpp"

namespace dspbench::diffusion {

struct PearceConfig {
  int obs_dim = 0;    // per-frame observation size O
  int act_dim = 0;    // A
  int obs_steps = 1;  // To (frames of observation history, flattened per sample)
  int emb_dim = 128;  // E: action embedding, time embedding and per-frame condition width
  int hidden_dim = 512;
  // Of every matrix product, training and sampling (nn/gemm.hpp); weights stay fp32.
  nn::Precision precision = nn::Precision::kFp32;
};

// Linear → GroupNorm1d → GELU, with its activations.
struct FcBlock {
  nn::Linear linear;
  nn::GroupNorm1d norm;
};

// Every activation and gradient buffer of one batch. The buffers are views into one arena
// that only grows: a smaller batch (a stage-2 batch without its dropped samples, or one
// evaluation observation) re-seats the views without touching the heap.
struct PearceWorkspace {
  PearceWorkspace() = default;
  PearceWorkspace(const PearceWorkspace&) = delete;
  PearceWorkspace& operator=(const PearceWorkspace&) = delete;

  Eigen::Index batch = 0;     // rows in use
  Eigen::Index capacity = 0;  // rows the arena holds
  nn::FloatBuffer arena;
  using View = nn::MapRM;
  // condition net, on (B·To) frame rows
  View obs_pre{nullptr, 0, 0}, obs_deriv{nullptr, 0, 0}, obs_act{nullptr, 0, 0}, cond{nullptr, 0, 0};
  // action embedding
  View act_pre{nullptr, 0, 0}, act_deriv{nullptr, 0, 0}, act_act{nullptr, 0, 0};
  View time_arg{nullptr, 0, 0};  // t_b · f_k
  // trunk: cat_k = [h_k-ish, x, t] inputs; per FC block k: z, x_hat, rstd, gn out, gelu', gelu out
  View cat0{nullptr, 0, 0}, cat1{nullptr, 0, 0}, cat2{nullptr, 0, 0}, cat3{nullptr, 0, 0};
  View z[3]{{nullptr, 0, 0}, {nullptr, 0, 0}, {nullptr, 0, 0}};
  View x_hat[3]{{nullptr, 0, 0}, {nullptr, 0, 0}, {nullptr, 0, 0}};
  View rstd[3]{{nullptr, 0, 0}, {nullptr, 0, 0}, {nullptr, 0, 0}};
  View gn_out[3]{{nullptr, 0, 0}, {nullptr, 0, 0}, {nullptr, 0, 0}};
  View gelu_deriv[3]{{nullptr, 0, 0}, {nullptr, 0, 0}, {nullptr, 0, 0}};
  View fc_out[3]{{nullptr, 0, 0}, {nullptr, 0, 0}, {nullptr, 0, 0}};
  View out{nullptr, 0, 0};
  // sampling fast path: condition (+ bias) and time contributions to the first trunk layer
  View cond_proj{nullptr, 0, 0}, time_row{nullptr, 0, 0}, time_proj{nullptr, 0, 0};
  // sampling fast path: the weights every denoising step multiplies by, packed once per pass
  // (the action-embedding columns of the first trunk layer, then the two later trunk layers)
  nn::PackedB packed_w0_act, packed_w[2];
  // backward: running gradients, and per layer the output gradients the parameter pass needs
  View grad_a{nullptr, 0, 0}, grad_c{nullptr, 0, 0}, grad_cat0{nullptr, 0, 0}, grad_cond{nullptr, 0, 0};
  View d_gn[3]{{nullptr, 0, 0}, {nullptr, 0, 0}, {nullptr, 0, 0}};  // into GroupNorm k
  View d_z[3]{{nullptr, 0, 0}, {nullptr, 0, 0}, {nullptr, 0, 0}};   // into linear k
  View d_emb{nullptr, 0, 0}, d_frames{nullptr, 0, 0};                 // into act_in_, obs_in_
};

class PearceNetwork {
 public:
  PearceNetwork() = default;
  PearceNetwork(nn::ParameterStore& store, const PearceConfig& config);
  void init(nn::ParameterStore& store, Rng& rng) const;

  // Sizes `ws` for `batch` samples; allocates only when `batch` exceeds every earlier size.
  void resize(PearceWorkspace& ws, Eigen::Index batch) const;

  // Condition net: obs is B × (To·O); the condition stays in `ws` for forward_denoiser.
  void forward_condition(const nn::ParameterStore& store, const nn::ConstRefRM& obs, PearceWorkspace& ws,
                         bool training) const;
  // Denoiser on noisy actions x (B × A) at times t[0..B) using the condition in `ws`;
  // the prediction is ws.out (B × A).
  void forward_denoiser(const nn::ParameterStore& store, const nn::ConstRefRM& x, const float* t,
                        PearceWorkspace& ws, bool training) const;
  // Sampling fast path, numerically equivalent to forward_denoiser in eval mode (up to
  // float summation order). All samples share one t and the condition is fixed across
  // denoising steps, so the first trunk layer's condition and time terms are computed once
  // (per call, resp. as one row) instead of as part of a per-sample product: this removes
  // two thirds of that layer's work per step.
  // It also packs the trunk weights the denoising steps multiply by (PackedB: gemm's bits).
  // Call after forward_condition (eval) and before the first forward_denoiser_shared_time.
  void prepare_shared_condition(const nn::ParameterStore& store, PearceWorkspace& ws) const;
  void forward_denoiser_shared_time(const nn::ParameterStore& store, const nn::ConstRefRM& x, float t,
                                    PearceWorkspace& ws) const;

  // After training-mode forwards of both parts: writes every parameter gradient for the
  // output gradient d_out (B × A). = backward_inputs, then backward_params as one part.
  void backward(nn::ParameterStore& store, const nn::ConstRefRM& obs, const nn::ConstRefRM& x,
                const nn::ConstRefRM& d_out, PearceWorkspace& ws) const;
  // The two passes of backward. backward_inputs propagates d_out to every layer's output
  // gradient; rows are independent, so it may run on a row slice (slice_rows). The parameter
  // pass reduces over all rows; part `part` of `parts` writes a disjoint share of every
  // gradient, each element exactly as one part would.
  void backward_inputs(const nn::ParameterStore& store, const nn::ConstRefRM& d_out, PearceWorkspace& ws) const;
  void backward_params(nn::ParameterStore& store, const nn::ConstRefRM& obs, const nn::ConstRefRM& x,
                       const nn::ConstRefRM& d_out, const PearceWorkspace& ws, int part, int parts) const;

  // Seats `slice`'s views on rows [r0, r0 + n) of `full`'s (no copy, no allocation). The
  // slice must not be resized.
  void slice_rows(PearceWorkspace& full, Eigen::Index r0, Eigen::Index n, PearceWorkspace& slice) const;

  const PearceConfig& config() const { return config_; }
  int condition_dim() const { return config_.emb_dim * config_.obs_steps; }

 private:
  // With `packed`, block k's weights come from ws.packed_w[k - 1] (sampling fast path).
  void fc_forward(const nn::ParameterStore& store, int k, const nn::ConstRefRM& in, PearceWorkspace& ws,
                  bool training, bool packed = false) const;
  // GroupNorm + GELU of block k on ws.z[k].
  void fc_post(const nn::ParameterStore& store, int k, PearceWorkspace& ws, bool training) const;
  // Action embedding of x into cat0[:, 0:E].
  void embed_action(const nn::ParameterStore& store, const nn::ConstRefRM& x, PearceWorkspace& ws,
                    bool training) const;
  // Everything after block 0's linear layer (which left its output in ws.z[0]).
  void forward_trunk(const nn::ParameterStore& store, PearceWorkspace& ws, bool training, bool packed = false) const;
  // d_fc_out → ws.d_gn[k] → ws.d_z[k] (the gradient of block k's linear output).
  void fc_backward_input(const nn::ParameterStore& store, int k, const nn::ConstRefRM& d_fc_out,
                         PearceWorkspace& ws) const;
  // Calls fn(view, rows kind) for every view of ws in layout order; kind 0: batch rows,
  // 1: frame rows (batch · To), 2: one row.
  template <class Fn>
  static void for_each_view(PearceWorkspace& ws, Fn&& fn);

  PearceConfig config_;
  nn::Linear obs_in_, obs_out_;  // PearceObsCondition
  nn::Linear act_in_, act_out_;  // PearceMlp.act_emb
  FcBlock fc_[3];
  nn::Linear head_;
  Eigen::VectorXf frequencies_;  // positional-embedding frequencies f_k
};

}  // namespace dspbench::diffusion
