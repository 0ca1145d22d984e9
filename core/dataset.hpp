// Labelled transitions: what every method trains on.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/tensor.hpp"

namespace dspbench {

// One row per transition. `inputs` is the policy's input (observation ⊕ desired goal),
// `actions` the action that was executed (the noisy one, for perturbed steps).
struct Dataset {
  MatRM inputs;
  MatRM actions;
  std::vector<uint8_t> perturbed;        // ground truth: this transition's action is not the clean expert's
  std::vector<uint8_t> from_perturbed;   // the episode belongs to the perturbed set D̃
  std::vector<int32_t> episode;          // episode index within the dataset
  int episodes = 0;

  int size() const { return static_cast<int>(inputs.rows()); }
  int input_dim() const { return static_cast<int>(inputs.cols()); }
  int act_dim() const { return static_cast<int>(actions.cols()); }
  int perturbed_count() const;
  // Rows [begin, end) of the transitions that satisfy `keep` (copying).
  Dataset select(const std::vector<uint8_t>& keep) const;
  // Concatenation, with episode indices of `other` shifted after this one's.
  Dataset concatenated(const Dataset& other) const;
};

// Per-dimension min-max map to [−1, 1] (CleanDiffuser's idiom). Dimensions whose range is
// below 1e-6 get range 1, so a constant dimension maps to −1 and stays finite.
struct MinMaxNormalizer {
  VecF low;
  VecF range;

  static MinMaxNormalizer fit(const MatRM& data);
  void normalize(MatRM& data) const;
  void unnormalize(MatRM& data) const;
  MatRM normalized(const MatRM& data) const {
    MatRM copy = data;
    normalize(copy);
    return copy;
  }
};

// A dataset mapped to the network's units, with the maps to go back. Fitted once on
// everything a method is given (D ∪ D̃).
struct NormalizedDataset {
  MinMaxNormalizer input_norm, action_norm;
  MatRM inputs, actions;
  std::vector<uint8_t> perturbed, from_perturbed;

  static NormalizedDataset fit(const Dataset& data);
};

}  // namespace dspbench
