// The diffusion policy trained unfiltered on one dataset for [method.dp] steps: the
// "dp" method on D ∪ D̃ and the filter's two bounds ("clean_only", "oracle") on their subsets.
#pragma once

#include <memory>

#include "core/dataset.hpp"
#include "core/method.hpp"

namespace dspbench::baselines {

// `who` names the method in the error for empty data.
std::unique_ptr<Policy> train_diffusion_on(const Dataset& data, const char* who, const Profile& profile,
                                           const TrainOptions& train, Rng& rng, TrainOutcome& outcome);

}  // namespace dspbench::baselines
