// DSP's stage-2 filter, the one rule the method and `BM_Stage2Step` share: score the samples
// with δ = ‖â − a‖², compute γ over the scored set (the whole mixed batch online, D̃ offline),
// and leave out of the loss every *droppable* sample with δ > γ. Droppable means "from D̃"
// unless the clean-too reading (TrainOptions::filter_clean) is chosen.
#pragma once

#include <cstdint>
#include <vector>

#include "core/tensor.hpp"
#include "dsp/thresholds/thresholds.hpp"

namespace dspbench::dsp {

// Squared action error of every row, in normalised action units.
void action_errors(const MatRM& predicted, const MatRM& actions, std::vector<double>& errors);

// What one filtering decision did.
struct FilterDecision {
  double gamma = 0;
  long droppable = 0, dropped = 0;
};

// γ over `errors` (log-space thresholds get a zero error floored to the smallest positive
// double first, so it still counts as the best-kept sample); weight[i] = 0 where droppable[i] and
// δᵢ > γ, 1 elsewhere (the loss weight of DiffusionModel::train_step). `scratch` holds the floored
// copy (log-space thresholds only); sized on first use, then reused, so a training loop allocates nothing.
FilterDecision filter_samples(const thresholds::ThresholdEntry& threshold, const std::vector<double>& errors,
                              const std::vector<uint8_t>& droppable, std::vector<float>& weights,
                              std::vector<double>& scratch);

}  // namespace dspbench::dsp
