// Behaviour-cloning baseline: a deterministic MLP regressor obs → action trained with MSE.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/rng.hpp"
#include "core/tensor.hpp"
#include "nn/mlp.hpp"
#include "nn/optim.hpp"
#include "nn/parameter_store.hpp"

namespace dspbench::baselines {

struct BcOptions {
  int obs_dim = 0;
  int act_dim = 0;
  int hidden_dim = 512;
  int hidden_layers = 3;  // obs → H → H → H → A
  float lr = 1e-3f;
  float weight_decay = 1e-5f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float adam_eps = 1e-8f;
  // Of the MLP's products (nn/gemm.hpp); listed in option_pairs only when not fp32.
  nn::Precision precision = nn::Precision::kFp32;
};

std::vector<std::pair<std::string, std::string>> option_pairs(const BcOptions& options);

// GELU hidden layers and a tanh output, so predictions are normalised actions in [−1, 1].
class BcModel {
 public:
  BcModel(const BcOptions& options, int batch_size, Rng& init_rng);

  // One AdamW step on normalised obs (B × O) and actions (B × A); returns the MSE (mean over
  // samples and action dims). rng is unused today (no stochastic regularisation) but keeps
  // the signature of the other policies.
  float train_step(const MatRM& obs, const MatRM& act, Rng& rng);
  // Any batch size; out is resized to obs.rows() × A.
  void predict(const MatRM& obs, MatRM& out);

  int64_t step_count() const { return optimizer_.step_count(); }
  const BcOptions& options() const { return options_; }
  nn::ParameterStore& parameters() { return params_; }

  // Weights and optimizer state, for snapshots (core/snapshot.hpp).
  void save(SnapshotWriter& out) const { out(params_, optimizer_); }
  void restore(SnapshotReader& in) { in(params_, optimizer_); }

 private:
  BcOptions options_;
  int batch_size_;
  nn::ParameterStore params_;
  nn::Mlp train_net_;
  nn::Mlp predict_net_;  // same layers and store, its own activation buffers
  nn::AdamW optimizer_;
  MatRM d_out_;
};

}  // namespace dspbench::baselines
