#include "diffusion/diffusion_policy.hpp"

#include <cmath>

#include "core/rng.hpp"
#include "nn/gemm.hpp"

namespace dspbench::diffusion {

DiffusionOptions diffusion_options_for(const Profile& profile, int obs_dim, int act_dim) {
  DiffusionOptions o;
  o.obs_dim = obs_dim;
  o.act_dim = act_dim;
  o.hidden_dim = profile.hidden_dim;
  o.emb_dim = profile.emb_dim;
  o.schedule = profile.schedule;
  o.ema_rate = static_cast<float>(profile.ema_rate);
  o.temperature = static_cast<float>(profile.temperature);
  o.precision = nn::parse_precision(profile.precision);
  return o;
}

void DiffusionPolicy::act(const MatRM& inputs, MatRM& actions, Rng& rng) {
  scratch_ = inputs;
  in_.normalize(scratch_);
  model_->sample(scratch_, actions, rng, /*use_ema=*/true);
  out_.unnormalize(actions);
}

bool CheckpointPolicy::evaluate(int step, TrainOutcome& outcome) {
  if (!hook_.due(step)) return true;
  if (hook_.at(step, policy_)) return true;
  outcome.stopped_early = true;
  return false;
}

namespace {
std::shared_ptr<DiffusionModel> new_model(const DiffusionOptions& options, const Profile& profile, const Rng& rng) {
  Rng init_rng = rng.child("init");
  return std::make_shared<DiffusionModel>(options, profile.batch_size, init_rng);
}
}  // namespace

DiffusionTraining::DiffusionTraining(const Dataset& set, const Profile& profile, const TrainOptions& train,
                                     const Rng& rng, TrainOutcome& outcome, const Dataset* fit_on)
    : data(NormalizedDataset::fit(fit_on ? *fit_on : set, set, profile.normalization())),
      options(diffusion_options_for(profile, set.input_dim(), set.act_dim())),
      model(new_model(options, profile, rng)),
      checkpoints(train.checkpoints, model, data) {
  record_diffusion_options(outcome, options, profile.normalization());
}

std::unique_ptr<Policy> DiffusionTraining::policy() const {
  return std::make_unique<DiffusionPolicy>(model, data.input_norm, data.action_norm);
}

void record_diffusion_options(TrainOutcome& outcome, const DiffusionOptions& o, const NormalizationOptions& normalization) {
  for (const auto& [k, v] : option_pairs(o)) outcome.options.emplace_back("diffusion." + k, v);
  outcome.options.emplace_back("normalization", normalization.describe());
  outcome.options.emplace_back("batching", "uniform with replacement");
  outcome.options.emplace_back("policy_weights", "ema");
}

bool record_divergence(const DiffusionModel& model, float loss, int step, TrainOutcome& outcome) {
  if (std::isfinite(loss) && !model.non_finite()) return false;
  outcome.diverged = true;
  outcome.diverged_at_step = step;
  outcome.divergence_cause = std::isfinite(loss) ? "non-finite weights" : "non-finite loss";
  return true;
}

bool train_unfiltered(DiffusionModel& model, BatchSampler& sampler, int after_step, int last_step, Rng& rng,
                      TrainOutcome& outcome, CheckpointPolicy* checkpoints) {
  for (int step = after_step + 1; step <= last_step; ++step) {
    sampler.draw(rng);
    const float loss = model.train_step(sampler.inputs(), sampler.actions(), nullptr, rng);
    outcome.final_loss = loss;
    ++outcome.steps;
    if (record_divergence(model, loss, step, outcome)) return false;
    if (checkpoints && !checkpoints->keep_training(step, outcome)) return false;
  }
  return true;
}

}  // namespace dspbench::diffusion
