// "dp": the diffusion policy trained on everything it is given, unfiltered (the paper's
// "Perturbed" column when Ñ > 0; plain diffusion-policy imitation on clean data otherwise).
#include <limits>
#include <memory>

#include "core/error.hpp"
#include "core/fault.hpp"
#include "baselines/diffusion_on.hpp"
#include "baselines/sections.hpp"
#include "core/method.hpp"
#include "core/rng.hpp"
#include "diffusion/diffusion_policy.hpp"

namespace dspbench {

namespace baselines {

// The paper's 100k steps unless a profile says otherwise; the bound keeps a step count within int.
const MethodSection& dp_section() {
  static const MethodSection section{"dp", {{"steps", "dp_steps", true, 100000, 1, 100000000}}};
  return section;
}

std::unique_ptr<Policy> train_diffusion_on(const Dataset& mix, const char* who, const Profile& profile,
                                           const TrainOptions& train, Rng& rng, TrainOutcome& outcome) {
  DSP_DEMAND(mix.size() > 0, who << ": no training data (clean and perturbed sets are both empty)");
  diffusion::DiffusionTraining t(mix, profile, train, rng, outcome);
  diffusion::DiffusionModel* model = t.model.get();
  diffusion::CheckpointPolicy& checkpoints = t.checkpoints;
  BatchSampler sampler(t.data.inputs, t.data.actions, t.data.perturbed, t.data.from_perturbed, profile.batch_size);
  Rng train_rng = rng.child("train");
  // Everything that changes from one step to the next (the batches are drawn from train_rng).
  auto state = [&](auto& io) { io(*model, train_rng, outcome); };
  checkpoints.state = state;
  const int done = train.resume.restore(state);
  const int steps = profile.integer_option(dp_section(), "steps");
  const int fault = fault_step("dp.weights");  // test hook (core/fault.hpp); -1 in real runs
  if (fault > 0 && fault < steps && done <= fault) {
    if (diffusion::train_unfiltered(*model, sampler, done, fault, train_rng, outcome, &checkpoints)) {
      model->parameters().values()[0] = std::numeric_limits<float>::quiet_NaN();
      diffusion::train_unfiltered(*model, sampler, fault, steps, train_rng, outcome, &checkpoints);
    }
  } else {
    diffusion::train_unfiltered(*model, sampler, done, steps, train_rng, outcome, &checkpoints);
  }
  return t.policy();
}

TrainOutcome dp_outcome_of(const TrainOutcome& run, const Dataset& data, const Profile& profile) {
  TrainOutcome out;
  // train_diffusion_on records nothing beyond DiffusionTraining's options.
  diffusion::record_diffusion_options(out, diffusion::diffusion_options_for(profile, data.input_dim(), data.act_dim()),
                                      profile.normalization());
  out.final_loss = run.final_loss;
  out.steps = run.steps;
  out.stopped_early = run.stopped_early;
  out.diverged = run.diverged;
  out.diverged_at_step = run.diverged_at_step;
  out.divergence_cause = run.divergence_cause;
  return out;
}

}  // namespace baselines

namespace {

class DiffusionOnMix : public Method {
 public:
  std::unique_ptr<Policy> train(const Dataset& clean, const Dataset& perturbed, const Profile& profile,
                                const TrainOptions& train, Rng& rng, TrainOutcome& outcome) override {
    return baselines::train_diffusion_on(clean.concatenated(perturbed), "dp", profile, train, rng, outcome);
  }
};

}  // namespace

std::unique_ptr<Method> make_dp_method() { return std::make_unique<DiffusionOnMix>(); }

}  // namespace dspbench
