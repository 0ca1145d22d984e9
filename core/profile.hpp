// A profile is data, not a code path: how long to train, how many seeds and evaluation
// episodes. profiles/<name>.toml holds each; `--profile` takes a name or a path.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/dataset.hpp"
#include "core/provenance.hpp"

namespace dspbench {

// One key of a method's profile section, `[method.<section>]`. The method declares it (its
// registry entry names its section, core/method.hpp); the profile reader range-checks it.
struct MethodOption {
  std::string key;
  std::string column;  // its results column, profile.<column> (the names results have always had)
  bool integer = true;
  double fallback = 0, min = 0, max = 0;
  // Where its column sits in results: with the schedule (after profile.batch_size), with the
  // optimiser (after profile.ema_rate), or with the readings of the paper (at the end).
  enum class Group { schedule, optimiser, reading } group = Group::schedule;
  // A choice among names (a reading the paper leaves open): the profile gives one of them as a
  // TOML string, the value is its index (`fallback` the default's), results show the name.
  std::vector<std::string> choices = {};

  bool is_choice() const { return !choices.empty(); }
  // The value as results and `dspbench methods` show it.
  std::string text(double value) const;
};
// A method's profile section: its options, and a check across them ("" or what is wrong).
struct MethodSection {
  std::string name;
  std::vector<MethodOption> options;
  std::string (*check)(const std::map<std::string, double>& values) = nullptr;
  const MethodOption* option(const std::string& key) const;
};
// The sections a profile is read against, in results-column order.
using MethodSections = std::vector<const MethodSection*>;

struct Profile {
  std::string name;
  std::string description;
  std::vector<uint64_t> seeds = {1, 2, 3, 4, 5};
  int eval_episodes = 50;
  int batch_size = 256;
  double perturb_share = 0.2;    // share of steps of a perturbed episode that get action noise
  // Where action-level noise acts (data/demonstrations.hpp): "executed" (the arm does the noisy
  // action) or "recorded" (the arm does the expert's; only D̃'s record is noisy).
  std::string action_noise = "executed";
  // Which perturbed episodes D̃ keeps under action-level noise (data/demonstrations.hpp): "all"
  // (the default), or "successful": only episodes that succeed at some step, as SurRoL's own
  // generator keeps its episodes (surrol/data/data_generation.py). Trajectory-level D̃ is always
  // kept whole: its types are defined by what goes wrong, and some never succeed.
  std::string perturbed_kept = "all";
  // The diffusion sampler's temperature (the scale of its initial noise), for evaluation and for
  // DSP's scoring: CleanDiffuser's class default is 1, its tutorial samples at 0.5.
  double temperature = 1.0;
  // Operands of the networks' matrix products (nn/gemm.hpp): "fp32" (the default), or "bf16":
  // bf16 operands with fp32 accumulation, fp32 weights, AdamW and EMA; refused on a CPU without
  // AVX-512 BF16. Off by default until an A/B at the reference schedule shows equal distribution.
  std::string precision = "fp32";
  int hidden_dim = 512;          // the paper's width; smaller only in the smoke profile
  int emb_dim = 128;
  std::string schedule = "cosine";  // CleanDiffuser's default VP schedule
  double ema_rate = 0.995;          // CleanDiffuser's default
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

  // What `[method.<section>]` tables set, section → key → value. A key a profile does not set
  // takes its option's fallback (`option`), so a method reads the same value either way.
  std::map<std::string, std::map<std::string, double>> method_options;

  // The value of `section`'s `key`: set by the profile, else the option's fallback.
  double option(const MethodSection& section, const std::string& key) const;
  int integer_option(const MethodSection& section, const std::string& key) const {
    return static_cast<int>(option(section, key));
  }
  // A choice option's name (MethodOption::choices), and setting it by name.
  const std::string& choice_option(const MethodSection& section, const std::string& key) const;
  void set_choice(const MethodSection& section, const std::string& key, const std::string& name);
  void set_option(const MethodSection& section, const std::string& key, double value);

  NormalizationOptions normalization() const { return {input_range_floor, input_clip}; }
  // Every value as "profile.<key>" pairs, the sections' options at their columns.
  KeyValues describe(const MethodSections& sections) const;
};

// Loads a profile by name (from the profiles directory) or by path (anything ending in .toml).
// Errors name the file and the offending key; unknown keys, sections and section keys are
// rejected. `sections`: the methods' profile sections (method_sections() in core/method.hpp).
Profile load_profile(const std::string& name_or_path, const MethodSections& sections);
Profile parse_profile(const std::string& toml_text, const std::string& source_name, const MethodSections& sections);
std::vector<std::string> profile_names();
std::string profiles_directory();

}  // namespace dspbench
