#include "dsp/diffusion_model.hpp"

#include <cmath>
#include <cstdio>

#include "core/error.hpp"

namespace dspbench::dsp {

namespace {

std::string format_float(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

PearceConfig network_config(const DiffusionOptions& o) {
  DSP_DEMAND(o.obs_dim > 0 && o.act_dim > 0, "DiffusionOptions needs obs_dim and act_dim > 0");
  DSP_DEMAND(o.guidance_weight == 1.0f,
             "only guidance_weight = 1 (pure conditional sampling) is implemented, got " << o.guidance_weight);
  DSP_DEMAND(o.sample_steps >= 1, "sample_steps must be >= 1, got " << o.sample_steps);
  DSP_DEMAND(o.ema_rate >= 0.0f && o.ema_rate <= 1.0f, "ema_rate must be in [0, 1], got " << o.ema_rate);
  DSP_DEMAND(o.temperature >= 0.0f, "temperature must be >= 0, got " << o.temperature);
  return PearceConfig{o.obs_dim, o.act_dim, o.obs_steps, o.emb_dim, o.hidden_dim};
}

nn::AdamWOptions adam_options(const DiffusionOptions& o) {
  return nn::AdamWOptions{o.lr, o.beta1, o.beta2, o.adam_eps, o.weight_decay};
}

}  // namespace

std::vector<std::pair<std::string, std::string>> option_pairs(const DiffusionOptions& o) {
  auto b = [](bool v) { return std::string(v ? "true" : "false"); };
  return {
      {"obs_dim", std::to_string(o.obs_dim)},
      {"act_dim", std::to_string(o.act_dim)},
      {"obs_steps", std::to_string(o.obs_steps)},
      {"emb_dim", std::to_string(o.emb_dim)},
      {"hidden_dim", std::to_string(o.hidden_dim)},
      {"schedule", o.schedule},
      {"predict_noise", b(o.predict_noise)},
      {"sample_steps", std::to_string(o.sample_steps)},
      {"ema_rate", format_float(o.ema_rate)},
      {"lr", format_float(o.lr)},
      {"weight_decay", format_float(o.weight_decay)},
      {"beta1", format_float(o.beta1)},
      {"beta2", format_float(o.beta2)},
      {"adam_eps", format_float(o.adam_eps)},
      {"temperature", format_float(o.temperature)},
      {"clip_actions", b(o.clip_actions)},
      {"guidance_weight", format_float(o.guidance_weight)},
  };
}

DiffusionModel::DiffusionModel(const DiffusionOptions& options, int batch_size, Rng& init_rng)
    : options_(options),
      batch_size_(batch_size),
      schedule_(parse_schedule(options.schedule)),
      coeffs_(ddpm_coefficients(schedule_, options.sample_steps)),
      network_(params_, network_config(options)),
      optimizer_(params_.size(), adam_options(options)) {
  DSP_DEMAND(batch_size > 0, "batch_size must be positive, got " << batch_size);
  network_.init(params_, init_rng);
  ema_ = params_;
  network_.resize(train_ws_, batch_size);
  x_t_.resize(batch_size, options.act_dim);
  eps_.resize(batch_size, options.act_dim);
  d_out_.resize(batch_size, options.act_dim);
  t_.resize(batch_size);
}

float DiffusionModel::compute_gradients(const MatRM& obs, const MatRM& act, const float* t, const MatRM& eps,
                                        const float* sample_weight) {
  const Eigen::Index b = batch_size_, a = options_.act_dim;
  DSP_DEMAND(obs.rows() == b && act.rows() == b && eps.rows() == b,
             "training batch must have " << b << " rows, got obs " << obs.rows() << ", act " << act.rows());
  DSP_DEMAND(act.cols() == a && eps.cols() == a, "actions must have " << a << " columns, got " << act.cols());

  double weight_sum = 0.0;
  for (Eigen::Index i = 0; i < b; ++i) {
    const float w = sample_weight ? sample_weight[i] : 1.0f;
    DSP_DEMAND(w >= 0.0f, "sample weights must be >= 0, got " << w);
    weight_sum += w;
  }
  if (weight_sum == 0.0) {
    params_.zero_grads();
    return 0.0f;
  }

  for (Eigen::Index i = 0; i < b; ++i) {
    const float alpha = static_cast<float>(schedule_.alpha(t[i]));
    const float sigma = static_cast<float>(schedule_.sigma(t[i]));
    x_t_.row(i) = alpha * act.row(i) + sigma * eps.row(i);
  }
  network_.forward_condition(params_, obs, train_ws_, true);
  network_.forward_denoiser(params_, x_t_, t, train_ws_, true);

  const MatRM& target = options_.predict_noise ? eps : act;
  d_out_ = train_ws_.out - target;
  double loss = 0.0;
  const double scale = 1.0 / (static_cast<double>(a) * weight_sum);
  for (Eigen::Index i = 0; i < b; ++i) {
    const float w = sample_weight ? sample_weight[i] : 1.0f;
    loss += static_cast<double>(w) * d_out_.row(i).squaredNorm();
    // d/d out of w·|out − target|²/(A·Σw); exactly 0 for dropped samples (also if out is NaN).
    if (w == 0.0f) {
      d_out_.row(i).setZero();
    } else {
      d_out_.row(i) *= static_cast<float>(2.0 * w * scale);
    }
  }
  network_.backward(params_, obs, x_t_, d_out_, train_ws_);
  return static_cast<float>(loss * scale);
}

float DiffusionModel::train_step(const MatRM& obs, const MatRM& act, const float* sample_weight, Rng& rng) {
  const Eigen::Index b = batch_size_;
  for (Eigen::Index i = 0; i < b; ++i) t_[i] = static_cast<float>(rng.uniform(schedule_.t_min(), schedule_.t_max()));
  for (Eigen::Index i = 0; i < eps_.size(); ++i) eps_.data()[i] = static_cast<float>(rng.normal());

  bool any = sample_weight == nullptr;
  for (Eigen::Index i = 0; i < b && !any; ++i) any = sample_weight[i] > 0.0f;
  if (!any) return 0.0f;

  const float loss = compute_gradients(obs, act, t_.data(), eps_, sample_weight);
  optimizer_.step(params_);
  nn::ema_update(ema_.values(), params_.values(), params_.size(), options_.ema_rate);
  if (!std::isfinite(loss) || !params_.all_finite()) non_finite_ = true;
  return loss;
}

void DiffusionModel::sample(const MatRM& obs, MatRM& actions_out, Rng& rng, bool use_ema) {
  const Eigen::Index b = obs.rows(), a = options_.act_dim;
  DSP_DEMAND(b > 0, "sample needs at least one observation");
  const nn::ParameterStore& weights = use_ema ? ema_ : params_;
  network_.resize(sample_ws_, b);
  x_.resize(b, a);
  noise_.resize(b, a);

  network_.forward_condition(weights, obs, sample_ws_, false);
  network_.prepare_shared_condition(weights, sample_ws_);
  for (Eigen::Index i = 0; i < x_.size(); ++i) {
    x_.data()[i] = options_.temperature * static_cast<float>(rng.normal());
  }
  MatRM& pred = sample_ws_.out;
  for (int i = options_.sample_steps; i >= 1; --i) {
    const float alpha = static_cast<float>(coeffs_.alpha[i]);
    const float sigma = static_cast<float>(coeffs_.sigma[i]);
    network_.forward_denoiser_shared_time(weights, x_, static_cast<float>(coeffs_.t[i]), sample_ws_);
    // pred becomes ε̂, with x̂0 = (x − σ ε̂)/α kept inside [−1, 1] when clipping.
    if (options_.predict_noise) {
      if (options_.clip_actions) {
        pred.array() = pred.array().max((x_.array() - alpha) / sigma).min((x_.array() + alpha) / sigma);
      }
    } else {
      if (options_.clip_actions) pred = pred.cwiseMax(-1.0f).cwiseMin(1.0f);
      pred = (x_ - alpha * pred) / sigma;
    }
    const float ratio = static_cast<float>(coeffs_.ratio[i]);
    const float eps_coeff = static_cast<float>(coeffs_.eps_coeff[i]);
    x_ = ratio * (x_ - sigma * pred) + eps_coeff * pred;
    if (i > 1) {
      for (Eigen::Index k = 0; k < noise_.size(); ++k) noise_.data()[k] = static_cast<float>(rng.normal());
      x_ += static_cast<float>(coeffs_.std[i]) * noise_;
    }
  }
  if (options_.clip_actions) x_ = x_.cwiseMax(-1.0f).cwiseMin(1.0f);
  actions_out = x_;
}

}  // namespace dspbench::dsp
