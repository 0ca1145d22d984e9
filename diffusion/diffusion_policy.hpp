// The diffusion model as a Policy, and the training loop shared by "dp" and "dsp".
#pragma once

#include <memory>

#include "core/batch_sampler.hpp"
#include "core/dataset.hpp"
#include "core/method.hpp"
#include "diffusion/diffusion_model.hpp"

namespace dspbench::diffusion {

// The profile's choices (width, schedule, EMA) on top of CleanDiffuser's defaults.
DiffusionOptions diffusion_options_for(const Profile& profile, int obs_dim, int act_dim);

// Normalises raw inputs, samples with the EMA weights, maps actions back to raw units.
// The model is shared: a checkpoint evaluates the model while it is still being trained.
class DiffusionPolicy : public Policy {
 public:
  DiffusionPolicy(std::shared_ptr<DiffusionModel> model, MinMaxNormalizer in, MinMaxNormalizer out)
      : model_(std::move(model)), in_(std::move(in)), out_(std::move(out)) {}
  void act(const MatRM& inputs, MatRM& actions, Rng& rng) override;

 private:
  std::shared_ptr<DiffusionModel> model_;
  MinMaxNormalizer in_, out_;
  MatRM scratch_;
};

// The checkpoints of one run (TrainOptions::checkpoints) with the policy they evaluate, and the
// snapshots taken at them.
class CheckpointPolicy {
 public:
  CheckpointPolicy(const Checkpoints& hook, std::shared_ptr<DiffusionModel> model, const NormalizedDataset& data)
      : hook_(hook), policy_(std::move(model), data.input_norm, data.action_norm) {}
  // After training step `step` (1-based, all stages): evaluates when due and, when training goes
  // on, saves a snapshot. False, with outcome.stopped_early set, when the hook ends training.
  bool keep_training(int step, TrainOutcome& outcome) {
    if (!evaluate(step, outcome)) return false;
    save(step);
    return true;
  }
  // The two halves of keep_training, for a loop with work of its own between them.
  bool evaluate(int step, TrainOutcome& outcome);
  void save(int step) const {
    if (state) hook_.save(step, state);
  }

  // The method's whole training state as a snapshot holds it; unset, no snapshot is taken.
  StateWriter state;

 private:
  const Checkpoints& hook_;
  DiffusionPolicy policy_;
};

// What every diffusion method trains on one dataset (dp and the bounds on their set, DSP on
// D ∪ D̃): the normalised data, the model (initialised from rng's "init" child) and its
// checkpoints; the options are recorded in `outcome`. The normalisers are fitted on `fit_on`
// when given (DSP's normalizer = "clean": on D), else on the set itself.
struct DiffusionTraining {
  NormalizedDataset data;
  DiffusionOptions options;
  std::shared_ptr<DiffusionModel> model;
  CheckpointPolicy checkpoints;

  DiffusionTraining(const Dataset& set, const Profile& profile, const TrainOptions& train, const Rng& rng,
                    TrainOutcome& outcome, const Dataset* fit_on = nullptr);
  // The trained policy: the model's EMA weights behind the data's normalisers.
  std::unique_ptr<Policy> policy() const;
};

// Every option of the model and of the data handling, into outcome.options.
void record_diffusion_options(TrainOutcome& outcome, const DiffusionOptions& options,
                              const NormalizationOptions& normalization);

// Unfiltered updates on batches from `sampler`: training steps after_step + 1 .. last_step
// (1-based, counted over all stages; none when after_step >= last_step, as for a run resumed
// past them). Returns false when the loss or the weights turn non-finite (the step and the
// cause are recorded in `outcome`) or when a checkpoint ends training (outcome.stopped_early).
bool train_unfiltered(DiffusionModel& model, BatchSampler& sampler, int after_step, int last_step, Rng& rng,
                      TrainOutcome& outcome, CheckpointPolicy* checkpoints = nullptr);
// Records a divergence at `step` if the loss or the weights are non-finite; returns true then.
bool record_divergence(const DiffusionModel& model, float loss, int step, TrainOutcome& outcome);

}  // namespace dspbench::diffusion
