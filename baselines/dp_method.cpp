// "dp": the diffusion policy trained on everything it is given, unfiltered (the paper's
// "Perturbed" column when Ñ > 0; plain diffusion-policy imitation on clean data otherwise).
#include <limits>
#include <memory>

#include "core/error.hpp"
#include "core/fault.hpp"
#include "core/method.hpp"
#include "core/rng.hpp"
#include "dsp/diffusion_policy.hpp"

namespace dspbench {

namespace {

class DiffusionOnMix : public Method {
 public:
  std::unique_ptr<Policy> train(const Dataset& clean, const Dataset& perturbed, const Profile& profile,
                                const TrainOptions&, Rng& rng, TrainOutcome& outcome) override {
    const Dataset mix = clean.concatenated(perturbed);
    DSP_DEMAND(mix.size() > 0, "dp: no training data (clean and perturbed sets are both empty)");
    const NormalizedDataset data = NormalizedDataset::fit(mix);
    const dsp::DiffusionOptions options = dsp::diffusion_options_for(profile, mix.input_dim(), mix.act_dim());
    Rng init_rng = rng.child("init");
    auto model = std::make_unique<dsp::DiffusionModel>(options, profile.batch_size, init_rng);
    dsp::record_diffusion_options(outcome, options);
    BatchSampler sampler(data.inputs, data.actions, data.perturbed, data.from_perturbed, profile.batch_size);
    Rng train_rng = rng.child("train");
    const int fault = fault_step("dp.weights");  // test hook (core/fault.hpp); -1 in real runs
    if (fault > 0 && fault < profile.dp_steps) {
      if (dsp::train_unfiltered(*model, sampler, fault, 0, train_rng, outcome)) {
        model->parameters().values()[0] = std::numeric_limits<float>::quiet_NaN();
        dsp::train_unfiltered(*model, sampler, profile.dp_steps - fault, fault, train_rng, outcome);
      }
    } else {
      dsp::train_unfiltered(*model, sampler, profile.dp_steps, 0, train_rng, outcome);
    }
    return std::make_unique<dsp::DiffusionPolicy>(std::move(model), data.input_norm, data.action_norm);
  }
};

}  // namespace

std::unique_ptr<Method> make_dp_method() { return std::make_unique<DiffusionOnMix>(); }

}  // namespace dspbench
