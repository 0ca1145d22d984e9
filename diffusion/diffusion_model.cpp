#include "diffusion/diffusion_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "core/number_text.hpp"
#include "nn/compute_threads.hpp"
#include "nn/gemm.hpp"

namespace dspbench::diffusion {

namespace {

std::string format_float(double v) { return text::float_text(v); }

PearceConfig network_config(const DiffusionOptions& o) {
  DSP_DEMAND(o.obs_dim > 0 && o.act_dim > 0, "DiffusionOptions needs obs_dim and act_dim > 0");
  DSP_DEMAND(o.guidance_weight == 1.0f,
             "only guidance_weight = 1 (pure conditional sampling) is implemented, got " << o.guidance_weight);
  DSP_DEMAND(o.sample_steps >= 1, "sample_steps must be >= 1, got " << o.sample_steps);
  DSP_DEMAND(o.ema_rate >= 0.0f && o.ema_rate <= 1.0f, "ema_rate must be in [0, 1], got " << o.ema_rate);
  DSP_DEMAND(o.temperature >= 0.0f, "temperature must be >= 0, got " << o.temperature);
  nn::require_precision(o.precision);
  return PearceConfig{o.obs_dim, o.act_dim, o.obs_steps, o.emb_dim, o.hidden_dim, o.precision};
}

nn::AdamWOptions adam_options(const DiffusionOptions& o) {
  return nn::AdamWOptions{o.lr, o.beta1, o.beta2, o.adam_eps, o.weight_decay};
}

}  // namespace

std::vector<std::pair<std::string, std::string>> option_pairs(const DiffusionOptions& o) {
  auto b = [](bool v) { return std::string(v ? "true" : "false"); };
  std::vector<std::pair<std::string, std::string>> pairs = {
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
  if (o.precision != nn::Precision::kFp32) pairs.emplace_back("precision", nn::precision_name(o.precision));
  return pairs;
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
  kept_obs_.resize(batch_size, static_cast<Eigen::Index>(options.obs_dim) * options.obs_steps);
  kept_act_.resize(batch_size, options.act_dim);
  kept_eps_.resize(batch_size, options.act_dim);
  kept_t_.resize(batch_size);
  kept_w_.resize(batch_size);
  row_loss_.resize(batch_size);
}

float DiffusionModel::compute_gradients(const MatRM& obs, const MatRM& act, const float* t, const MatRM& eps,
                                        const float* sample_weight) {
  const Eigen::Index b = batch_size_, a = options_.act_dim;
  DSP_DEMAND(obs.rows() == b && act.rows() == b && eps.rows() == b,
             "training batch must have " << b << " rows, got obs " << obs.rows() << ", act " << act.rows());
  DSP_DEMAND(act.cols() == a && eps.cols() == a, "actions must have " << a << " columns, got " << act.cols());

  double weight_sum = 0.0;
  Eigen::Index kept = 0;
  for (Eigen::Index i = 0; i < b; ++i) {
    const float w = sample_weight ? sample_weight[i] : 1.0f;
    DSP_DEMAND(w >= 0.0f, "sample weights must be >= 0, got " << w);
    weight_sum += w;
    kept += w > 0.0f;
  }
  if (weight_sum == 0.0) {
    params_.zero_grads();
    return 0.0f;
  }

  // A dropped sample (weight 0) adds exact zeros to every gradient sum, so the network runs
  // on the kept rows only, gathered in order: the same bits, for a fraction of the work.
  const bool gather = kept < b;
  if (gather) {
    const Eigen::Index cols = obs.cols();
    if (kept_obs_.cols() != cols) kept_obs_.resize(b, cols);
    for (Eigen::Index i = 0, j = 0; i < b; ++i) {
      if (!(sample_weight[i] > 0.0f)) continue;
      kept_obs_.row(j) = obs.row(i);
      kept_act_.row(j) = act.row(i);
      kept_eps_.row(j) = eps.row(i);
      kept_t_[j] = t[i];
      kept_w_[j] = sample_weight[i];
      ++j;
    }
  }
  const Eigen::Index n = kept;
  const nn::ConstRefRM obs_k = gather ? nn::ConstRefRM(kept_obs_.topRows(n)) : nn::ConstRefRM(obs);
  const nn::ConstRefRM act_k = gather ? nn::ConstRefRM(kept_act_.topRows(n)) : nn::ConstRefRM(act);
  const nn::ConstRefRM eps_k = gather ? nn::ConstRefRM(kept_eps_.topRows(n)) : nn::ConstRefRM(eps);
  const float* t_k = gather ? kept_t_.data() : t;
  const float* w_k = gather ? kept_w_.data() : sample_weight;

  auto x_t = x_t_.topRows(n);
  auto d_out = d_out_.topRows(n);
  const double scale = 1.0 / (static_cast<double>(a) * weight_sum);
  network_.resize(train_ws_, n);
  // Forward and the backward to every layer's output gradient are row-independent: with two
  // compute threads each takes half of the rows end to end. The parameter gradients then
  // reduce over all rows, each thread writing a disjoint share. Either way every number is
  // computed by the same operations in the same order as on one thread.
  constexpr Eigen::Index kMinRowsToSplit = 64;
  nn::for_each_part(n >= kMinRowsToSplit, [&](int part, int parts) {
    const nn::ScopedComputeThreads one_thread(1);
    const auto [r0, r1] = nn::part_range(n, part, parts, 8);
    const Eigen::Index rows = r1 - r0;
    PearceWorkspace& ws = parts == 1 ? train_ws_ : slice_ws_[part];
    if (parts > 1) network_.slice_rows(train_ws_, r0, rows, ws);
    for (Eigen::Index i = r0; i < r1; ++i) {
      const float alpha = static_cast<float>(schedule_.alpha(t_k[i]));
      const float sigma = static_cast<float>(schedule_.sigma(t_k[i]));
      x_t.row(i) = alpha * act_k.row(i) + sigma * eps_k.row(i);
    }
    network_.forward_condition(params_, obs_k.middleRows(r0, rows), ws, true);
    network_.forward_denoiser(params_, x_t.middleRows(r0, rows), t_k + r0, ws, true);
    const nn::ConstRefRM& target = options_.predict_noise ? eps_k : act_k;
    for (Eigen::Index i = r0; i < r1; ++i) {
      const float w = w_k ? w_k[i] : 1.0f;
      d_out.row(i) = ws.out.row(i - r0) - target.row(i);
      row_loss_[i] = static_cast<double>(w) * d_out.row(i).squaredNorm();
      // d/d out of w·|out − target|²/(A·Σw)
      d_out.row(i) *= static_cast<float>(2.0 * w * scale);
    }
    network_.backward_inputs(params_, d_out.middleRows(r0, rows), ws);
  });
  nn::for_each_part(n >= kMinRowsToSplit, [&](int part, int parts) {
    const nn::ScopedComputeThreads one_thread(1);
    network_.backward_params(params_, obs_k, x_t, d_out, train_ws_, part, parts);
  });
  double loss = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) loss += row_loss_[i];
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
  const bool finite = optimizer_.step(params_, ema_.values(), options_.ema_rate);
  if (!std::isfinite(loss) || !finite) non_finite_ = true;
  return loss;
}

void DiffusionModel::sample(const MatRM& obs, MatRM& actions_out, Rng& rng, bool use_ema) {
  const Eigen::Index b = obs.rows(), a = options_.act_dim;
  DSP_DEMAND(b > 0, "sample needs at least one observation");
  const nn::ParameterStore& weights = use_ema ? ema_ : params_;
  const int steps = options_.sample_steps;
  // Every draw first, in the order of the step loop (initial x, then the noise of steps
  // T..2), so that each row sees the same numbers however the rows are split.
  x_.resize(b, a);
  noise_.resize(b * std::max(steps - 1, 0), a);
  for (Eigen::Index i = 0; i < x_.size(); ++i) x_.data()[i] = options_.temperature * static_cast<float>(rng.normal());
  for (Eigen::Index i = 0; i < noise_.size(); ++i) noise_.data()[i] = static_cast<float>(rng.normal());

  denoise(weights, obs, actions_out, /*deterministic=*/false);
}

void DiffusionModel::sample_deterministic(const MatRM& obs, MatRM& actions_out, bool use_ema) {
  DSP_DEMAND(obs.rows() > 0, "sample needs at least one observation");
  x_.setZero(obs.rows(), options_.act_dim);
  denoise(use_ema ? ema_ : params_, obs, actions_out, /*deterministic=*/true);
}

void DiffusionModel::denoise(const nn::ParameterStore& weights, const MatRM& obs, MatRM& actions_out,
                             bool deterministic) {
  const Eigen::Index b = obs.rows();
  // Samples are independent: with two compute threads each denoises half of the rows end to
  // end in its own workspace, with no hand-off per layer.
  constexpr Eigen::Index kMinRowsToSplit = 64;
  nn::for_each_part(b >= kMinRowsToSplit, [&](int part, int parts) {
    const nn::ScopedComputeThreads one_thread(1);
    const auto [r0, r1] = nn::part_range(b, part, parts, 8);
    denoise_rows(weights, obs, r0, r1 - r0, sample_ws_[part], deterministic);
  });
  if (options_.clip_actions) x_ = x_.cwiseMax(-1.0f).cwiseMin(1.0f);
  actions_out = x_;
}

void DiffusionModel::denoise_rows(const nn::ParameterStore& weights, const MatRM& obs, Eigen::Index r0,
                                  Eigen::Index n, PearceWorkspace& ws, bool deterministic) {
  const Eigen::Index b = obs.rows();
  network_.resize(ws, n);
  network_.forward_condition(weights, obs.middleRows(r0, n), ws, false);
  network_.prepare_shared_condition(weights, ws);
  auto x = x_.middleRows(r0, n);
  auto& pred = ws.out;
  for (int i = options_.sample_steps; i >= 1; --i) {
    const float alpha = static_cast<float>(coeffs_.alpha[i]);
    const float sigma = static_cast<float>(coeffs_.sigma[i]);
    network_.forward_denoiser_shared_time(weights, x, static_cast<float>(coeffs_.t[i]), ws);
    // pred becomes ε̂, with x̂0 = (x − σ ε̂)/α kept inside [−1, 1] when clipping.
    if (options_.predict_noise) {
      if (options_.clip_actions) {
        pred.array() = pred.array().max((x.array() - alpha) / sigma).min((x.array() + alpha) / sigma);
      }
    } else {
      if (options_.clip_actions) pred = pred.cwiseMax(-1.0f).cwiseMin(1.0f);
      pred = (x - alpha * pred) / sigma;
    }
    const float ratio = static_cast<float>(coeffs_.ratio[i]);
    if (deterministic) {  // DDIM, η = 0: α_{i−1} x̂0 + σ_{i−1} ε̂, no fresh noise
      x = ratio * (x - sigma * pred) + static_cast<float>(coeffs_.sigma[i - 1]) * pred;
      continue;
    }
    const float eps_coeff = static_cast<float>(coeffs_.eps_coeff[i]);
    x = ratio * (x - sigma * pred) + eps_coeff * pred;
    if (i > 1) {
      // Noise of step i: block (T − i) of noise_, rows r0.. of it.
      const Eigen::Index block = options_.sample_steps - i;
      x += static_cast<float>(coeffs_.std[i]) * noise_.middleRows(block * b + r0, n);
    }
  }
}

}  // namespace dspbench::diffusion
