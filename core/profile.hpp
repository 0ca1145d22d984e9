// A profile is data, not a code path: how long to train, how many seeds and evaluation
// episodes. profiles/<name>.toml holds each; `--profile` takes a name or a path.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/dataset.hpp"
#include "core/provenance.hpp"

namespace dspbench {

struct Profile {
  std::string name;
  std::string description;
  std::vector<uint64_t> seeds = {1, 2, 3, 4, 5};
  int eval_episodes = 50;
  int batch_size = 256;
  int bc_steps = 100000;
  int dp_steps = 100000;
  int dsp_stage1_steps = 50000;
  int dsp_stage2_steps = 50000;
  int filter_log_every = 1000;   // stage-2 steps between filter-metric rows
  double perturb_share = 0.2;    // share of steps of a perturbed episode that get action noise
  // Where action-level noise acts (data/demonstrations.hpp): "executed" (the arm does the noisy
  // action) or "recorded" (the arm does the expert's; only D̃'s record is noisy).
  std::string action_noise = "executed";
  int hidden_dim = 512;          // the paper's width; smaller only in the smoke profile
  int emb_dim = 128;
  std::string schedule = "cosine";  // CleanDiffuser's default VP schedule
  double ema_rate = 0.995;          // CleanDiffuser's default
  double bc_lr = 1e-3;
  // Inputs' normaliser (core/dataset.hpp): range floor in raw units, clip of normalised values.
  double input_range_floor = 0.01;
  double input_clip = 1.5;
  // Success along training: every `eval_every` training steps (counted over all stages) the
  // current policy (EMA weights for the diffusion methods) is evaluated on the same
  // `eval_episodes` evaluation scenes; 0 = only at the end. The final row is unchanged.
  int eval_every = 0;
  // With eval_every: stop training once the last three checkpoints' success rates lie within
  // this distance of each other (a curve that is flat); 0 = train the whole schedule.
  double curve_stop_flat = 0;

  NormalizationOptions normalization() const { return {input_range_floor, input_clip}; }
  KeyValues describe() const;
};

// Loads a profile by name (from the profiles directory) or by path (anything ending in .toml).
// Errors name the file and the offending key; unknown keys are rejected.
Profile load_profile(const std::string& name_or_path);
Profile parse_profile(const std::string& toml_text, const std::string& source_name);
std::vector<std::string> profile_names();
std::string profiles_directory();

}  // namespace dspbench
