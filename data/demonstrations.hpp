// task spec → episode state → labelled transitions → dataset.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/dataset.hpp"
#include "core/dataset_file.hpp"

namespace dspbench {

// Most episodes a demonstration set may hold (clean or perturbed): about 1 GiB of transitions at
// 50 steps for the widest task. The paper uses at most 100 + 100.
constexpr int kMaxEpisodes = 100000;

struct DemoOptions {
  std::string task;
  int clean_episodes = 0;
  int perturbed_episodes = 0;
  // "none", an action-level noise ("gaussian", "uniform", "poisson") or "type1".."type3".
  std::string noise = "none";
  double perturb_share = 0.2;  // share of the steps of a perturbed episode that get action noise
  // Where action-level noise acts (Profile::action_noise): "executed", the noisy action is what
  // the arm does and what D̃ records; "recorded", the arm does the expert's action and only D̃'s
  // record of it is noisy (the paper: "noise from the device used for recording the data").
  std::string action_noise = "executed";
  // Which perturbed episodes D̃ keeps under action-level noise (Profile::perturbed_kept): "all",
  // or "successful": attempt k uses the scene of D̃'s episode k, and the first Ñ attempts that
  // succeed at some step are kept (SurRoL's generator's rule; the clean set's too). Trajectory-
  // level D̃ is kept whole whatever this says: didnt_grasp and wrong_goal never succeed.
  std::string perturbed_kept = "all";
  uint64_t seed = 1;
  int threads = 1;
  // Clean episodes that fail are discarded (as SurRoL does); give up after this many tries per kept one.
  int max_attempts_per_episode = 20;
};

struct DemoSet {
  Dataset clean;       // D: successful clean-expert episodes
  Dataset perturbed;   // D̃: perturbed episodes, kept whatever their outcome
  // The statistics below are unknown (-1, NaN) for a subset of a dataset file that does not
  // record them per episode (demos_from_file); result rows leave them empty then.
  int clean_attempts = 0;
  int non_finite_episodes = 0;  // clean attempts and perturbed episodes whose physics turned non-finite (logged)
  double perturbed_success_rate = 0;  // share of D̃ episodes successful at their final step
  int perturbed_attempts = 0;  // perturbed episodes rolled out to keep D̃ (Ñ unless success-filtered; -1: unknown)
  std::string perturbed_selection = "all";  // "all", or "successful at some step" (DemoOptions::perturbed_kept)
  std::vector<int> clean_attempt_ends;           // per clean episode: attempts used up to and with it
  std::vector<uint8_t> perturbed_final_success;  // per perturbed episode
  // Per episode, so that the first N of a set have their own statistics (demo_prefix); empty for
  // a dataset file's subset: attempts whose physics turned non-finite up to and with the clean
  // episode's attempt; the perturbed attempts used up to and with each perturbed episode, and
  // how many of them turned non-finite.
  std::vector<int> clean_non_finite_ends;
  std::vector<int> perturbed_attempt_ends;
  std::vector<int> perturbed_non_finite_ends;
  // "generated", or which file and which of its episodes (demos_from_file): the result row
  // records it, since the cell's seed alone no longer reproduces the data.
  std::string source = "generated";
};

// Deterministic in `seed` whatever `threads` is.
DemoSet generate_demonstrations(const DemoOptions& options);

// The first `clean` episodes of `clean_from`'s D and the first `perturbed` of `perturbed_from`'s
// D̃, with the statistics generate_demonstrations gives when asked for exactly that many with the
// options both were generated with (D(N) and D̃(Ñ) are prefixes of the larger sets: attempt k
// always uses scene k). Nullopt when that generation would have stopped with an error instead
// (its attempt guard, max_attempts_per_episode × the count, is used up before the count is
// reached): the caller generates the set itself then, to the same error.
std::optional<DemoSet> demo_prefix(const DemoSet& clean_from, const DemoSet& perturbed_from, int clean, int perturbed,
                                   int max_attempts_per_episode);

// What `dspbench expert --save` writes: `demos` as generated with `options`, per-episode
// statistics included.
DatasetFile dataset_file_of(const DemoSet& demos, const DemoOptions& options);
// The first `clean` and `perturbed` episodes of a dataset file read from `path`; asking more
// than it holds is an Error naming the flag (--clean, --perturbed) and the file.
DemoSet demos_from_file(const DatasetFile& file, int clean, int perturbed, const std::string& path);

// Seed of the i-th environment episode of a named stream ("demo.clean", "demo.perturbed", "eval").
// Streams use disjoint derivations, so evaluation scenes never repeat demonstration scenes.
uint64_t episode_seed(uint64_t seed, const std::string& stream, uint64_t index);

struct ExpertStats {
  int episodes = 0;
  int successes = 0;     // successful at the final step (DEX's rule)
  double success_rate() const { return episodes ? double(successes) / episodes : 0.0; }
};
// Rolls out the (possibly perturbed) scripted expert, as `dspbench expert` does.
ExpertStats evaluate_expert(const std::string& task, int episodes, uint64_t seed, int perturbation, int threads);

}  // namespace dspbench
