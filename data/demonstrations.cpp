#include "data/demonstrations.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "core/error.hpp"
#include "core/fault.hpp"
#include "core/parallel.hpp"
#include "core/provenance.hpp"
#include "core/rng.hpp"
#include "data/action_noise.hpp"
#include "envs/env.hpp"

namespace dspbench {

namespace {

struct Episode {
  MatRM inputs, actions;
  std::vector<uint8_t> perturbed;
  std::vector<uint8_t> event;  // ExpertEvent bits per step
  bool success_any = false;
  bool success_final = false;
  int non_finite_step = 0;  // 1-based step at which the physics turned non-finite, 0 if never
};

VecD clipped(const VecD& a) { return a.cwiseMax(-1.0).cwiseMin(1.0); }

// One rollout of the expert. Action noise (if any) is added on `noisy_steps` only; the noisy,
// clipped action is recorded, and executed too unless `recorded_only` (then the arm follows the
// expert and later observations are the clean episode's). An episode whose
// physics turns non-finite ends with the transition that led there. `fault_at` is the test hook
// of core/fault.hpp (-1: none).
Episode roll_out(Env& env, uint64_t env_seed, int perturbation, const ActionNoise* noise, double share,
                 bool recorded_only, int fault_at = -1) {
  const TaskSpec& spec = env.spec();
  Rng rng(derive_seed(env_seed, "episode"));
  StepResult state = env.reset(env_seed);
  Rng expert_rng = rng.child("expert");
  auto expert = env.make_expert(perturbation, expert_rng);

  std::vector<uint8_t> noisy_step(spec.horizon, 0);
  if (noise) {
    const int count = static_cast<int>(std::lround(share * spec.horizon));
    std::vector<int> order(spec.horizon);
    std::iota(order.begin(), order.end(), 0);
    Rng pick = rng.child("noisy-steps");
    for (int i = 0; i < count; ++i) std::swap(order[i], order[i + pick.below(spec.horizon - i)]);
    for (int i = 0; i < count; ++i) noisy_step[order[i]] = 1;
  }
  Rng noise_rng = rng.child("noise");

  Episode ep;
  ep.inputs.resize(spec.horizon, spec.policy_input_dim());
  ep.actions.resize(spec.horizon, spec.act_dim);
  ep.perturbed.assign(spec.horizon, 0);
  ep.event.assign(spec.horizon, 0);
  const std::vector<int> jaws = spec.jaw_dims();
  VecD previous_action;
  int previous_waypoint = -1;
  for (int t = 0; t < spec.horizon; ++t) {
    for (int j = 0; j < spec.obs_dim; ++j) ep.inputs(t, j) = static_cast<float>(state.observation[j]);
    for (int j = 0; j < spec.goal_dim; ++j) ep.inputs(t, spec.obs_dim + j) = static_cast<float>(state.desired_goal[j]);
    const int waypoint = expert->waypoint();
    const VecD clean_action = clipped(expert->act());
    // What the expert did here, before any noise: the events the filter diagnosis sorts by.
    if (t > 0) {
      for (int j : jaws)
        if ((clean_action[j] < 0) != (previous_action[j] < 0)) ep.event[t] |= kJawChange;
      if (waypoint != previous_waypoint) ep.event[t] |= kWaypointSwitch;
    }
    previous_action = clean_action;
    previous_waypoint = waypoint;
    VecD action = clean_action;
    bool deviates = expert->deviating();
    if (noise && noisy_step[t]) {
      noise->perturb(action, noise_rng);
      action = clipped(action);
      deviates = deviates || (action.array() != clean_action.array()).any();
    }
    ep.perturbed[t] = deviates ? 1 : 0;
    for (int j = 0; j < spec.act_dim; ++j) ep.actions(t, j) = static_cast<float>(action[j]);
    state = env.step(recorded_only ? clean_action : action);
    if (t + 1 == fault_at) state.finite = false;
    if (!state.finite) {
      ep.non_finite_step = t + 1;
      ep.inputs.conservativeResize(t + 1, Eigen::NoChange);
      ep.actions.conservativeResize(t + 1, Eigen::NoChange);
      ep.perturbed.resize(t + 1);
      ep.event.resize(t + 1);
      break;
    }
    ep.success_any = ep.success_any || state.success;
    ep.success_final = state.success;
  }
  if (!state.finite) ep.success_final = ep.success_any = false;
  return ep;
}

Dataset to_dataset(const std::vector<Episode>& episodes, bool from_perturbed, int input_dim, int act_dim) {
  Dataset d;
  int rows = 0;
  for (const auto& e : episodes) rows += static_cast<int>(e.inputs.rows());
  d.inputs.resize(rows, input_dim);
  d.actions.resize(rows, act_dim);
  int row = 0;
  for (size_t k = 0; k < episodes.size(); ++k) {
    const auto& e = episodes[k];
    d.inputs.middleRows(row, e.inputs.rows()) = e.inputs;
    d.actions.middleRows(row, e.actions.rows()) = e.actions;
    for (int t = 0; t < e.inputs.rows(); ++t) {
      d.perturbed.push_back(e.perturbed[t]);
      d.from_perturbed.push_back(from_perturbed ? 1 : 0);
      d.episode.push_back(static_cast<int32_t>(k));
      d.expert_event.push_back(e.event[t]);
    }
    row += static_cast<int>(e.inputs.rows());
  }
  d.episodes = static_cast<int>(episodes.size());
  return d;
}

}  // namespace

uint64_t episode_seed(uint64_t seed, const std::string& stream, uint64_t index) {
  return Rng(derive_seed(seed, stream)).child(index).next_u64();
}

DemoSet generate_demonstrations(const DemoOptions& o) {
  DSP_DEMAND(o.clean_episodes >= 0, "the number of clean episodes must not be negative, got " << o.clean_episodes);
  DSP_DEMAND(o.perturbed_episodes >= 0, "the number of perturbed episodes must not be negative, got "
                                            << o.perturbed_episodes);
  DSP_DEMAND(o.clean_episodes <= kMaxEpisodes && o.perturbed_episodes <= kMaxEpisodes,
             "at most " << kMaxEpisodes << " clean and " << kMaxEpisodes << " perturbed episodes, got "
                        << o.clean_episodes << " and " << o.perturbed_episodes);
  DSP_DEMAND(o.max_attempts_per_episode > 0, "max_attempts_per_episode must be positive, got " << o.max_attempts_per_episode);
  const TaskSpec spec = task_spec(o.task);
  const bool trajectory = trajectory_type(o.noise) != 0;
  if (o.perturbed_episodes > 0) {
    DSP_DEMAND(o.noise != "none", "perturbed episodes need a noise type (--noise)");
    DSP_DEMAND(o.action_noise == "executed" || o.action_noise == "recorded",
               "action noise must be 'executed' or 'recorded', got '" << o.action_noise << "'");
    DSP_DEMAND(trajectory || is_action_noise(o.noise), unknown_name_message("noise", o.noise, noise_names()));
    if (trajectory) {
      const int type = trajectory_type(o.noise);
      const bool known = std::any_of(spec.perturbations.begin(), spec.perturbations.end(),
                                     [&](const PerturbationType& p) { return p.number == type; });
      DSP_DEMAND(known, "task " << spec.name << " has no trajectory-level perturbation type " << type);
    }
  }
  DemoSet out;

  // Clean set: attempt k always uses the same scene; run attempts in parallel chunks and keep
  // the first successes in attempt order, so the set does not depend on the thread count.
  std::vector<Episode> kept;
  // In 64 bits, then clamped: clean × 20 overflows int from 107374183 clean episodes on.
  const int max_attempts = static_cast<int>(std::clamp<int64_t>(
      int64_t{o.clean_episodes} * o.max_attempts_per_episode, 1, std::numeric_limits<int>::max()));
  int attempts = 0;
  while (static_cast<int>(kept.size()) < o.clean_episodes) {
    DSP_DEMAND(attempts < max_attempts, "the " << spec.name << " expert succeeded in only " << kept.size() << " of "
                                               << attempts << " episodes; cannot collect " << o.clean_episodes);
    const int chunk = std::min(max_attempts - attempts,
                               std::max(o.threads, o.clean_episodes - static_cast<int>(kept.size())));
    std::vector<Episode> batch(chunk);
    parallel_for(chunk, o.threads, [&](int i) {
      auto env = make_env(o.task);
      batch[i] = roll_out(*env, episode_seed(o.seed, "demo.clean", attempts + i), 0, nullptr, 0.0, false);
    });
    for (auto& e : batch) {
      ++attempts;
      if (e.non_finite_step) {
        ++out.non_finite_episodes;
        std::fprintf(stderr, "dspbench: %s clean demonstration attempt %d: the physics state turned non-finite at step "
                     "%d; the attempt is dropped\n", spec.name.c_str(), attempts, e.non_finite_step);
      }
      if (e.success_any) {
        kept.push_back(std::move(e));
        out.clean_attempt_ends.push_back(attempts);
        out.clean_non_finite_ends.push_back(out.non_finite_episodes);
      }
      if (static_cast<int>(kept.size()) == o.clean_episodes) break;
    }
  }
  out.clean_attempts = attempts;
  out.clean = to_dataset(kept, false, spec.policy_input_dim(), spec.act_dim);

  std::vector<Episode> noisy;
  if (o.perturbed_episodes > 0) {
    DSP_DEMAND(o.perturbed_kept == "all" || o.perturbed_kept == "successful",
               "perturbed_kept must be 'all' or 'successful', got '" << o.perturbed_kept << "'");
    const int fault_physics = fault_step("demo.physics");  // test hook (core/fault.hpp); -1 in real runs
    const ActionNoise noise = trajectory ? ActionNoise{} : make_action_noise(o.noise);
    const int type = trajectory_type(o.noise);
    auto roll = [&](int k) {
      auto env = make_env(o.task);
      return roll_out(*env, episode_seed(o.seed, "demo.perturbed", k), type, trajectory ? nullptr : &noise,
                      o.perturb_share, o.action_noise == "recorded", k == 0 ? fault_physics : -1);
    };
    int perturbed_non_finite = 0;
    auto report_non_finite = [&](const Episode& e, int k, const char* fate) {
      if (!e.non_finite_step) return;
      ++out.non_finite_episodes;
      ++perturbed_non_finite;
      std::fprintf(stderr, "dspbench: %s perturbed demonstration %d: the physics state turned non-finite at step %d; "
                   "the episode is %s\n", spec.name.c_str(), k, e.non_finite_step, fate);
    };
    if (o.perturbed_kept == "successful" && !trajectory) {
      // As the clean set: attempts in parallel chunks, the first successes kept in attempt order.
      out.perturbed_selection = "successful at some step";
      const int max_attempts = static_cast<int>(std::clamp<int64_t>(
          int64_t{o.perturbed_episodes} * o.max_attempts_per_episode, 1, std::numeric_limits<int>::max()));
      int attempts = 0;
      while (static_cast<int>(noisy.size()) < o.perturbed_episodes) {
        DSP_DEMAND(attempts < max_attempts, "perturbed_kept = successful: only " << noisy.size() << " of " << attempts
                                                << " perturbed " << spec.name << " episodes (" << o.noise
                                                << ") succeeded; cannot collect " << o.perturbed_episodes);
        const int chunk = std::min(max_attempts - attempts,
                                   std::max(o.threads, o.perturbed_episodes - static_cast<int>(noisy.size())));
        std::vector<Episode> batch(chunk);
        parallel_for(chunk, o.threads, [&](int i) { batch[i] = roll(attempts + i); });
        for (auto& e : batch) {
          report_non_finite(e, attempts, "dropped");
          ++attempts;
          if (e.success_any) {
            noisy.push_back(std::move(e));
            out.perturbed_attempt_ends.push_back(attempts);
            out.perturbed_non_finite_ends.push_back(perturbed_non_finite);
          }
          if (static_cast<int>(noisy.size()) == o.perturbed_episodes) break;
        }
      }
      out.perturbed_attempts = attempts;
    } else {
      if (o.perturbed_kept == "successful") out.perturbed_selection = "all (trajectory-level: kept whole)";
      noisy.resize(o.perturbed_episodes);
      parallel_for(o.perturbed_episodes, o.threads, [&](int i) { noisy[i] = roll(i); });
      for (int i = 0; i < o.perturbed_episodes; ++i) {
        report_non_finite(noisy[i], i, "kept up to that step");
        out.perturbed_attempt_ends.push_back(i + 1);
        out.perturbed_non_finite_ends.push_back(perturbed_non_finite);
      }
      out.perturbed_attempts = o.perturbed_episodes;
    }
    int successes = 0;
    for (const auto& e : noisy) {
      successes += e.success_final ? 1 : 0;
      out.perturbed_final_success.push_back(e.success_final ? 1 : 0);
    }
    out.perturbed_success_rate = double(successes) / o.perturbed_episodes;
  }
  out.perturbed = to_dataset(noisy, true, spec.policy_input_dim(), spec.act_dim);
  return out;
}

DatasetFile dataset_file_of(const DemoSet& demos, const DemoOptions& options) {
  DatasetFile file;
  file.task = options.task;
  file.noise = options.noise;
  file.seed = options.seed;
  file.perturb_share = options.perturb_share;
  file.clean_attempts = demos.clean_attempts;
  file.perturbed_success_rate = demos.perturbed_success_rate;
  file.non_finite_episodes = demos.non_finite_episodes;
  file.clean_attempt_ends = demos.clean_attempt_ends;
  file.perturbed_final_success = demos.perturbed_final_success;
  file.clean = demos.clean;
  file.perturbed = demos.perturbed;
  return file;
}

namespace {
// A subset's statistics from the per-episode records of its set (an empty record: unknown).
// Attempts used up to and with the last of the first `count` episodes (-1: unknown).
int prefix_end(const std::vector<int>& ends, int count) {
  if (count == 0) return 0;
  return ends.empty() ? -1 : ends[count - 1];
}
// The share of the first `count` perturbed episodes successful at their final step (NaN: unknown).
double prefix_success_rate(const std::vector<uint8_t>& final_success, int count) {
  if (count == 0) return 0.0;
  if (final_success.empty()) return std::nan("");
  int successes = 0;
  for (int i = 0; i < count; ++i) successes += final_success[i];
  return double(successes) / count;
}
template <class T>
std::vector<T> prefix(const std::vector<T>& v, int count) {
  return v.empty() ? v : std::vector<T>(v.begin(), v.begin() + count);
}
}  // namespace

std::optional<DemoSet> demo_prefix(const DemoSet& clean_from, const DemoSet& perturbed_from, int clean, int perturbed,
                                   int max_attempts_per_episode) {
  const DemoSet& c = clean_from;
  const DemoSet& p = perturbed_from;
  DSP_ASSERT(clean >= 0 && clean <= c.clean.episodes && perturbed >= 0 && perturbed <= p.perturbed.episodes,
             "demo_prefix: " << clean << " and " << perturbed << " episodes of sets of " << c.clean.episodes << " and "
                             << p.perturbed.episodes);
  DSP_ASSERT(int(c.clean_attempt_ends.size()) == c.clean.episodes && int(c.clean_non_finite_ends.size()) == c.clean.episodes &&
                 int(p.perturbed_attempt_ends.size()) == p.perturbed.episodes &&
                 int(p.perturbed_non_finite_ends.size()) == p.perturbed.episodes &&
                 int(p.perturbed_final_success.size()) == p.perturbed.episodes,
             "demo_prefix: the sets lack their per-episode records (not generated?)");
  // generate_demonstrations' guard: at most this many attempts for `count` kept episodes.
  auto guard = [&](int count) {
    return std::clamp<int64_t>(int64_t{count} * max_attempts_per_episode, 1, std::numeric_limits<int>::max());
  };
  // Keeping every perturbed episode, attempt k is episode k, so only a selection can exceed it.
  if (prefix_end(c.clean_attempt_ends, clean) > guard(clean) || prefix_end(p.perturbed_attempt_ends, perturbed) > guard(perturbed))
    return std::nullopt;
  DemoSet out;
  out.clean = first_episodes(c.clean, clean, "--clean", "the generated set");
  out.perturbed = first_episodes(p.perturbed, perturbed, "--perturbed", "the generated set");
  out.clean_attempts = prefix_end(c.clean_attempt_ends, clean);
  out.non_finite_episodes = prefix_end(c.clean_non_finite_ends, clean) + prefix_end(p.perturbed_non_finite_ends, perturbed);
  out.perturbed_success_rate = prefix_success_rate(p.perturbed_final_success, perturbed);
  out.perturbed_attempts = prefix_end(p.perturbed_attempt_ends, perturbed);
  if (perturbed > 0) out.perturbed_selection = p.perturbed_selection;  // else the default, as generated
  out.clean_attempt_ends = prefix(c.clean_attempt_ends, clean);
  out.clean_non_finite_ends = prefix(c.clean_non_finite_ends, clean);
  out.perturbed_final_success = prefix(p.perturbed_final_success, perturbed);
  out.perturbed_attempt_ends = prefix(p.perturbed_attempt_ends, perturbed);
  out.perturbed_non_finite_ends = prefix(p.perturbed_non_finite_ends, perturbed);
  out.source = c.source;
  return out;
}

DemoSet demos_from_file(const DatasetFile& file, int clean, int perturbed, const std::string& path) {
  DemoSet out;
  out.clean = first_episodes(file.clean, clean, "--clean", path);
  out.perturbed = first_episodes(file.perturbed, perturbed, "--perturbed", path);
  const bool whole = clean == file.clean.episodes && perturbed == file.perturbed.episodes;
  out.clean_attempts = clean == file.clean.episodes ? file.clean_attempts : prefix_end(file.clean_attempt_ends, clean);
  out.clean_attempt_ends = prefix(file.clean_attempt_ends, clean);
  out.perturbed_success_rate = perturbed == file.perturbed.episodes
                                   ? file.perturbed_success_rate
                                   : prefix_success_rate(file.perturbed_final_success, perturbed);
  out.perturbed_final_success = prefix(file.perturbed_final_success, perturbed);
  out.perturbed_attempts = -1;  // a file does not record how its D̃ was selected
  out.perturbed_selection = "as the dataset file holds it";
  // Non-finite attempts are counted per file, not per episode.
  out.non_finite_episodes = whole ? file.non_finite_episodes : -1;
  out.source = "dataset " + path + " fnv1a64=" + file.digest + " seed=" + std::to_string(file.seed) +
               " clean=" + std::to_string(clean) + "/" + std::to_string(file.clean.episodes) +
               " perturbed=" + std::to_string(perturbed) + "/" + std::to_string(file.perturbed.episodes);
  return out;
}

ExpertStats evaluate_expert(const std::string& task, int episodes, uint64_t seed, int perturbation, int threads) {
  DSP_DEMAND(episodes > 0, "--episodes must be positive, got " << episodes);
  std::vector<uint8_t> success(episodes, 0);
  parallel_for(episodes, threads, [&](int i) {
    auto env = make_env(task);
    success[i] = roll_out(*env, episode_seed(seed, "expert", i), perturbation, nullptr, 0.0, false).success_final;
  });
  ExpertStats stats;
  stats.episodes = episodes;
  stats.successes = static_cast<int>(std::count(success.begin(), success.end(), uint8_t{1}));
  return stats;
}

}  // namespace dspbench
