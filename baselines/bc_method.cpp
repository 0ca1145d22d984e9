// BC: MLP regression of the (normalised) actions, trained on everything it is given.
#include <cmath>
#include <limits>
#include <memory>

#include "baselines/bc_model.hpp"
#include "baselines/sections.hpp"
#include "core/batch_sampler.hpp"
#include "core/fault.hpp"
#include "core/error.hpp"
#include "core/method.hpp"
#include "core/rng.hpp"
#include "nn/gemm.hpp"

namespace dspbench {

// BC's schedule and learning rate (ours: the paper gives neither for BC).
const MethodSection& baselines::bc_section() {
  static const MethodSection section{"bc",
                                     {{"steps", "bc_steps", true, 100000, 1, 100000000},
                                      {"lr", "bc_lr", false, 1e-3, 0, 1, MethodOption::Group::optimiser}}};
  return section;
}

namespace {

using baselines::BcModel;
using baselines::BcOptions;

class BcPolicy : public Policy {
 public:
  BcPolicy(std::shared_ptr<BcModel> model, MinMaxNormalizer in, MinMaxNormalizer out)
      : model_(std::move(model)), in_(std::move(in)), out_(std::move(out)) {}
  void act(const MatRM& inputs, MatRM& actions, Rng&) override {
    scratch_ = inputs;
    in_.normalize(scratch_);
    model_->predict(scratch_, actions);
    out_.unnormalize(actions);
  }

 private:
  std::shared_ptr<BcModel> model_;  // shared: a checkpoint evaluates the model mid-training
  MinMaxNormalizer in_, out_;
  MatRM scratch_;
};

class BehaviourCloning : public Method {
 public:
  std::unique_ptr<Policy> train(const Dataset& clean, const Dataset& perturbed, const Profile& profile,
                                const TrainOptions& train, Rng& rng, TrainOutcome& outcome) override {
    const Dataset mix = clean.concatenated(perturbed);
    DSP_DEMAND(mix.size() > 0, "bc: no training data (clean and perturbed sets are both empty)");
    const NormalizedDataset data = NormalizedDataset::fit(mix, profile.normalization());

    BcOptions options;
    options.obs_dim = mix.input_dim();
    options.act_dim = mix.act_dim();
    options.hidden_dim = profile.hidden_dim;
    options.lr = static_cast<float>(profile.option(baselines::bc_section(), "lr"));
    options.precision = nn::parse_precision(profile.precision);
    const int steps = profile.integer_option(baselines::bc_section(), "steps");
    for (const auto& [k, v] : baselines::option_pairs(options)) outcome.options.emplace_back("bc." + k, v);
    outcome.options.emplace_back("normalization", profile.normalization().describe());
    outcome.options.emplace_back("batching", "uniform with replacement");

    Rng init_rng = rng.child("init");
    auto model = std::make_shared<BcModel>(options, profile.batch_size, init_rng);
    BcPolicy checkpoint_policy(model, data.input_norm, data.action_norm);
    BatchSampler sampler(data.inputs, data.actions, data.perturbed, data.from_perturbed, profile.batch_size);
    Rng train_rng = rng.child("train");
    // Everything that changes from one step to the next (the batches are drawn from train_rng).
    auto state = [&](auto& io) { io(*model, train_rng, outcome); };
    const StateWriter write_state = state;
    const int done = train.resume.restore(state);
    const int fault_loss = fault_step("bc.loss"), fault_weights = fault_step("bc.weights");
    for (int s = done; s < steps; ++s) {
      sampler.draw(train_rng);
      float loss = model->train_step(sampler.inputs(), sampler.actions(), train_rng);
      if (s + 1 == fault_loss) loss = std::numeric_limits<float>::quiet_NaN();
      if (s + 1 == fault_weights) model->parameters().values()[0] = std::numeric_limits<float>::infinity();
      outcome.final_loss = loss;
      ++outcome.steps;
      const bool bad_loss = !std::isfinite(loss);
      // Weights are checked every 100 steps and at the last (non-finite weights make the next
      // loss non-finite anyway; a full scan per step would cost ~8% of a BC step).
      const bool check_weights = (s + 1) % 100 == 0 || s + 1 == steps || s + 1 == fault_weights;
      if (bad_loss || (check_weights && !model->parameters().all_finite())) {
        outcome.diverged = true;
        outcome.diverged_at_step = s + 1;
        outcome.divergence_cause = bad_loss ? "non-finite loss" : "non-finite weights";
        break;
      }
      if (train.checkpoints.due(s + 1) && !train.checkpoints.at(s + 1, checkpoint_policy)) {
        outcome.stopped_early = true;
        break;
      }
      train.checkpoints.save(s + 1, write_state);
    }
    return std::make_unique<BcPolicy>(model, data.input_norm, data.action_norm);
  }
};

}  // namespace

std::unique_ptr<Method> make_bc_method() { return std::make_unique<BehaviourCloning>(); }

}  // namespace dspbench
