// The two bounds every filter of D̃ is judged against, each the diffusion policy of "dp" on a
// subset of D ∪ D̃ (same network, schedule and steps):
//   clean_only  D̃ thrown away: what filtering must beat to be worth anything;
//   oracle      D ∪ D̃ without the transitions labelled perturbed (action noise applied, or a
//               trajectory past its first deviating step): the best a filter can do.
// A DSP result between the two reads as the share of the possible gain its filter gets.
#include <memory>

#include "baselines/diffusion_on.hpp"
#include "core/error.hpp"
#include "core/method.hpp"

namespace dspbench {

namespace {

class CleanOnly : public Method {
 public:
  std::unique_ptr<Policy> train(const Dataset& clean, const Dataset& perturbed, const Profile& profile,
                                const TrainOptions& train, Rng& rng, TrainOutcome& outcome) override {
    DSP_DEMAND(clean.size() > 0, "clean_only: --clean must be positive (it trains on the clean set D alone)");
    outcome.options.emplace_back("bound.kept", "D only; D~ (" + std::to_string(perturbed.size()) + " transitions) unused");
    return baselines::train_diffusion_on(clean, "clean_only", profile, train, rng, outcome);
  }
};

class OracleFilter : public Method {
 public:
  std::unique_ptr<Policy> train(const Dataset& clean, const Dataset& perturbed, const Profile& profile,
                                const TrainOptions& train, Rng& rng, TrainOutcome& outcome) override {
    const Dataset mix = clean.concatenated(perturbed);
    std::vector<uint8_t> keep(mix.size());
    for (int i = 0; i < mix.size(); ++i) keep[i] = mix.perturbed[i] ? 0 : 1;
    const Dataset kept = mix.select(keep);
    outcome.options.emplace_back("bound.kept", "D and the unlabelled transitions of D~ (" +
                                                   std::to_string(kept.size() - clean.size()) + " of " +
                                                   std::to_string(perturbed.size()) + ")");
    return baselines::train_diffusion_on(kept, "oracle", profile, train, rng, outcome);
  }
};

}  // namespace

std::unique_ptr<Method> make_clean_only_method() { return std::make_unique<CleanOnly>(); }
std::unique_ptr<Method> make_oracle_method() { return std::make_unique<OracleFilter>(); }

}  // namespace dspbench
