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
  // What the expert did at each transition (ExpertEvent bits), where known: generated
  // demonstrations record it; a dataset read from a file or built by hand leaves it empty.
  std::vector<uint8_t> expert_event;

  int size() const { return static_cast<int>(inputs.rows()); }
  int input_dim() const { return static_cast<int>(inputs.cols()); }
  int act_dim() const { return static_cast<int>(actions.cols()); }
  int perturbed_count() const;
  // Rows [begin, end) of the transitions that satisfy `keep` (copying).
  Dataset select(const std::vector<uint8_t>& keep) const;
  // Concatenation, with episode indices of `other` shifted after this one's.
  Dataset concatenated(const Dataset& other) const;
};

// The bits of Dataset::expert_event. A jaw change: the expert's jaw command changes sign from
// the previous step; a waypoint switch: the expert heads for another waypoint than at the
// previous step (its action changes direction). Unknown: the row came from a dataset without
// events, concatenated with one that has them.
enum ExpertEvent : uint8_t { kJawChange = 1, kWaypointSwitch = 2, kEventUnknown = 0x80 };

// Per-dimension min-max map to [−1, 1] (CleanDiffuser's idiom).
// With range_floor > 0, a column whose range is below the floor gets the floor as its range,
// centred on the column's midpoint: near-constant inputs (the end-effector roll and pitch of
// the yaw-mode PSM tasks vary only by motor-lag jitter, ~1e-4 rad) stay near 0 instead of being
// stretched to [−1, 1] (×10⁴), where a state a little off the demonstrations lands far outside
// the training range. With range_floor = 0 (the first releases' rule), only a range below 1e-6
// is replaced, by 1. clip > 0 clips normalised values to [−clip, clip] (0: no clip).
struct MinMaxNormalizer {
  VecF low;
  VecF range;
  float clip = 0;

  static MinMaxNormalizer fit(const MatRM& data, double range_floor = 0, double clip = 0);
  void normalize(MatRM& data) const;
  void unnormalize(MatRM& data) const;
  MatRM normalized(const MatRM& data) const {
    MatRM copy = data;
    normalize(copy);
    return copy;
  }
};

// How a method maps its inputs (observation ⊕ goal) to the network's units. The floor is in the
// inputs' raw units, which are SurRoL's: lengths in its scaled world (×5, so 0.01 is 2 mm) and
// angles in radians (0.01 rad is 0.57°). Actions keep the range < 1e-6 → 1 rule and no clip:
// every action column spans at least 0.4 in the demonstrations.
struct NormalizationOptions {
  double input_range_floor = 0.01;
  double input_clip = 1.5;  // normalised inputs in [−1.5, 1.5]: a quarter of the range beyond the data
  // For the result row's method_options.
  std::string describe() const;
};

// A dataset mapped to the network's units, with the maps to go back. Fitted once on
// everything a method is given (D ∪ D̃).
struct NormalizedDataset {
  MinMaxNormalizer input_norm, action_norm;
  MatRM inputs, actions;
  std::vector<uint8_t> perturbed, from_perturbed;

  static NormalizedDataset fit(const Dataset& data, const NormalizationOptions& options = {});
  // The maps fitted on `fit_on` alone (e.g. DSP's clean set D), applied to `data` (D ∪ D̃):
  // rows outside fit_on's ranges map outside [−1, 1] (inputs still clipped to the clip).
  static NormalizedDataset fit(const Dataset& fit_on, const Dataset& data, const NormalizationOptions& options);
};

}  // namespace dspbench
