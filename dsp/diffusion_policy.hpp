// The diffusion model as a Policy, and the training loop shared by "dp" and "dsp".
#pragma once

#include <memory>

#include "core/batch_sampler.hpp"
#include "core/dataset.hpp"
#include "core/method.hpp"
#include "dsp/diffusion_model.hpp"

namespace dspbench::dsp {

// The profile's choices (width, schedule, EMA) on top of CleanDiffuser's defaults.
DiffusionOptions diffusion_options_for(const Profile& profile, int obs_dim, int act_dim);

// Normalises raw inputs, samples with the EMA weights, maps actions back to raw units.
class DiffusionPolicy : public Policy {
 public:
  DiffusionPolicy(std::unique_ptr<DiffusionModel> model, MinMaxNormalizer in, MinMaxNormalizer out)
      : model_(std::move(model)), in_(std::move(in)), out_(std::move(out)) {}
  void act(const MatRM& inputs, MatRM& actions, Rng& rng) override;

 private:
  std::unique_ptr<DiffusionModel> model_;
  MinMaxNormalizer in_, out_;
  MatRM scratch_;
};

// Every option of the model and of the data handling, into outcome.options.
void record_diffusion_options(TrainOutcome& outcome, const DiffusionOptions& options);

// `steps` unfiltered updates on batches from `sampler`. Returns false, and records the step
// and the cause in `outcome`, when the loss or the weights turn non-finite.
bool train_unfiltered(DiffusionModel& model, BatchSampler& sampler, int steps, int step_offset, Rng& rng,
                      TrainOutcome& outcome);
// Records a divergence at `step` if the loss or the weights are non-finite; returns true then.
bool record_divergence(const DiffusionModel& model, float loss, int step, TrainOutcome& outcome);

}  // namespace dspbench::dsp
