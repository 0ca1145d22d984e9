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

// dp's outcome for a run that trained dp's model on dp's `data` with dp's random streams and
// steps, made by another method: DSP on clean data only, whose stage 2 has nothing to filter
// (benchmark/cell.cpp writes dp's row from that run). The run's numbers, dp's own options (what
// train_diffusion_on records), no filter. tests/benchmark/shared_work_test.cpp compares it with
// a real dp run.
TrainOutcome dp_outcome_of(const TrainOutcome& run, const Dataset& data, const Profile& profile);

}  // namespace dspbench::baselines
