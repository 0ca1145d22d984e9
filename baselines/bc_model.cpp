#include "baselines/bc_model.hpp"

#include <cstdio>

#include "core/error.hpp"
#include "core/number_text.hpp"
#include "nn/gemm.hpp"

namespace dspbench::baselines {

namespace {
std::string format_float(double v) { return text::float_text(v); }

std::vector<int> layer_dims(const BcOptions& o) {
  DSP_DEMAND(o.obs_dim > 0 && o.act_dim > 0 && o.hidden_dim > 0 && o.hidden_layers >= 1,
             "BcOptions needs positive obs_dim, act_dim, hidden_dim and hidden_layers");
  nn::require_precision(o.precision);
  std::vector<int> dims{o.obs_dim};
  for (int i = 0; i < o.hidden_layers; ++i) dims.push_back(o.hidden_dim);
  dims.push_back(o.act_dim);
  return dims;
}
}  // namespace

std::vector<std::pair<std::string, std::string>> option_pairs(const BcOptions& o) {
  std::vector<std::pair<std::string, std::string>> pairs = {
      {"obs_dim", std::to_string(o.obs_dim)},
      {"act_dim", std::to_string(o.act_dim)},
      {"hidden_dim", std::to_string(o.hidden_dim)},
      {"hidden_layers", std::to_string(o.hidden_layers)},
      {"lr", format_float(o.lr)},
      {"weight_decay", format_float(o.weight_decay)},
      {"beta1", format_float(o.beta1)},
      {"beta2", format_float(o.beta2)},
      {"adam_eps", format_float(o.adam_eps)},
  };
  if (o.precision != nn::Precision::kFp32) pairs.emplace_back("precision", nn::precision_name(o.precision));
  return pairs;
}

BcModel::BcModel(const BcOptions& options, int batch_size, Rng& init_rng)
    : options_(options),
      batch_size_(batch_size),
      train_net_(params_, layer_dims(options), nn::Activation::kGELU, nn::Activation::kTanh, options.precision),
      optimizer_(params_.size(), nn::AdamWOptions{options.lr, options.beta1, options.beta2, options.adam_eps,
                                                  options.weight_decay}) {
  DSP_DEMAND(batch_size > 0, "batch_size must be positive, got " << batch_size);
  // The prediction net shares the train net's parameter slots (copying the layer list).
  predict_net_ = train_net_;
  train_net_.init(params_, init_rng);
  train_net_.resize(batch_size);
  d_out_.resize(batch_size, options.act_dim);
}

float BcModel::train_step(const MatRM& obs, const MatRM& act, Rng& /*rng*/) {
  DSP_DEMAND(obs.rows() == batch_size_ && act.rows() == batch_size_ && act.cols() == options_.act_dim,
             "BC batch must be " << batch_size_ << " rows with " << options_.act_dim << " action columns");
  const MatRM& out = train_net_.forward(params_, obs, true);
  d_out_ = out - act;
  const double n = static_cast<double>(d_out_.size());
  const double loss = static_cast<double>(d_out_.squaredNorm()) / n;
  d_out_ *= static_cast<float>(2.0 / n);
  train_net_.backward(params_, obs, d_out_);
  optimizer_.step(params_);
  return static_cast<float>(loss);
}

void BcModel::predict(const MatRM& obs, MatRM& out) {
  predict_net_.resize(obs.rows());
  out = predict_net_.forward(params_, obs, false);
}

}  // namespace dspbench::baselines
