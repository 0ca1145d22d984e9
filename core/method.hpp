// dataset → method (trainer) → policy: the interface every learning method implements.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/dataset.hpp"
#include "core/profile.hpp"
#include "core/provenance.hpp"
#include "core/registry.hpp"
#include "core/snapshot.hpp"
#include "core/tensor.hpp"

namespace dspbench {

class Policy;

// What a method writes of itself into a snapshot (core/snapshot.hpp): its whole training state
// between two steps.
using StateWriter = std::function<void(SnapshotWriter&)>;

// Success along training: a method calls `at(step, policy)` after every `every`-th training
// step (counted over all its stages) with its current policy, and stops training when it
// returns false. Evaluating must not touch the training's state or random streams.
//
// Then, when training goes on and the step's work is done, it calls save(step, state): the cell
// (`snapshot`, optional) writes a snapshot of the run at that step, its own part first and then
// the method's, from which the run can continue (TrainOptions::resume).
struct Checkpoints {
  int every = 0;  // 0: none
  std::function<bool(int step, Policy& policy)> at;
  std::function<void(int step, const StateWriter& state)> snapshot;
  bool due(int step) const { return every > 0 && at && step % every == 0; }
  void save(int step, const StateWriter& state) const {
    if (due(step) && snapshot) snapshot(step, state);
  }
};

// A snapshot to continue from (written through Checkpoints::save), or none. The method restores
// its state with the same function of `io` that wrote it, before its first step, and then
// trains the steps after `step`. Restoring throws SnapshotError when the state does not fit.
struct Resume {
  int step = 0;                    // the last training step the snapshot holds
  SnapshotReader* state = nullptr;  // positioned at the method's part; null: start from step 0

  // Reads `io_state`'s values and returns the step to continue after (0 when there is nothing
  // to resume, and then nothing is read).
  template <class IoState>
  int restore(IoState&& io_state) const {
    if (!state) return 0;
    io_state(*state);
    state->expect_end();
    return step;
  }
};

// Choices a cell makes beyond the profile (the filter of DSP; ignored by the baselines).
struct TrainOptions {
  std::string threshold = "mean";   // a name from the threshold registry
  std::string mode = "online";      // "online" or "offline"
  // Whether samples of the clean set D can be dropped too. The paper filters "the state action
  // pair (o'_m, a'_m) in the noisy data set" D̃, with γ computed on the mixed batch (online) or on
  // D̃ scored once (offline), so the default is false: only D̃ is filtered. True is the other
  // reading (every sample of the mixed batch, or D ∪ D̃ offline, can be dropped).
  bool filter_clean = false;
  // What the task says about its actions and episodes (envs/env.hpp TaskSpec), for a method that
  // looks inside them: DSP's error without the jaw, its diagnosis by episode step.
  std::vector<int> jaw_dims;
  int horizon = 0;  // 0: unknown (the longest episode of the data is used)
  Checkpoints checkpoints;
  Resume resume;
  // Called once, when a method's first stage is done (DSP's stage 1, which every threshold and
  // mode of a cell shares), with the run's whole state then: the harness starts the cells that
  // share that stage from it (Resume) instead of training it again. Unset: nothing.
  std::function<void(int step, const StateWriter& state)> stage1_done;
};

// Filter quality over a window of stage-2 steps (or the single offline pass).
struct FilterMetrics {
  int step = 0;               // last stage-2 step of the window (0 for the offline pass)
  long seen = 0;
  long perturbed_seen = 0;
  long dropped = 0;
  long perturbed_dropped = 0;
  double recall = 0;          // perturbed dropped / perturbed seen
  double accuracy = 0;        // (perturbed dropped + clean kept) / seen
  double precision = 0;       // perturbed dropped / dropped
  double kept_fraction = 0;   // of the samples that could be dropped (D̃ only, unless filter_clean)
  double threshold = 0;       // mean threshold value over the window's batches
  long clean_set_scored = 0;  // samples of D that could be dropped (0 unless filter_clean)

  template <class Io, class Self>
  static void snapshot_fields(Io& io, Self& m) {
    io(m.step, m.seen, m.perturbed_seen, m.dropped, m.perturbed_dropped, m.recall, m.accuracy, m.precision,
       m.kept_fraction, m.threshold, m.clean_set_scored);
  }
};

// The whole of stage 2 (online: every batch; offline: the training set after the one pass).
// What the loss saw, not only the filter: a threshold that drops (almost) everything turns DSP
// into its stage-1 policy (or, with only D̃ filtered, into training on D alone), and a table
// must be able to say so.
struct Stage2Summary {
  long samples = 0;              // samples offered to stage 2 (online: batch rows over all steps)
  long kept = 0;                 // of those, in the loss
  long perturbed_set = 0;        // samples from D̃
  long perturbed_set_kept = 0;   // of those, in the loss
  double threshold_sum = 0;      // γ summed over the batches (offline: the one pass)
  long threshold_count = 0;

  template <class Io, class Self>
  static void snapshot_fields(Io& io, Self& s) {
    io(s.samples, s.kept, s.perturbed_set, s.perturbed_set_kept, s.threshold_sum, s.threshold_count);
  }
};

// A file a method writes beside its result row (`<row>.<suffix>`, sealed as `kind`), e.g. DSP's
// filter diagnosis; the cell writes it in the same unit as the row.
struct MethodLog {
  std::string suffix;  // e.g. ".diagnosis.csv"
  std::string kind;    // a file_format kind
  std::string body;    // CSV text
};

struct TrainOutcome {
  KeyValues options;                       // every choice the method made, for provenance
  std::vector<MethodLog> logs;             // written beside the row (not in snapshots: rebuilt at the end)
  std::vector<FilterMetrics> filter_log;   // online: one row per window; offline: the pass
  bool has_filter = false;
  FilterMetrics final_filter;              // last window (online) or the pass (offline)
  Stage2Summary stage2;                    // DSP only
  double final_loss = 0;
  int steps = 0;
  bool stopped_early = false;              // a checkpoint hook ended training (a flat curve)
  bool diverged = false;                   // NaN/Inf in loss or weights
  int diverged_at_step = -1;
  std::string divergence_cause;

  // What a snapshot keeps: the progress so far. The options are recorded again by the resumed
  // run, and a snapshot is only written while training goes on (not stopped, not diverged).
  template <class Io, class Self>
  static void snapshot_fields(Io& io, Self& o) {
    io(o.steps, o.final_loss, o.filter_log, o.final_filter, o.stage2);
  }
};

// A trained policy maps raw policy inputs (observation ⊕ goal, one per row) to raw actions.
class Policy {
 public:
  virtual ~Policy() = default;
  virtual void act(const MatRM& inputs, MatRM& actions, Rng& rng) = 0;
};

class Method {
 public:
  virtual ~Method() = default;
  // `clean` is D, `perturbed` is D̃ (possibly empty). Returns the policy; fills `outcome`.
  virtual std::unique_ptr<Policy> train(const Dataset& clean, const Dataset& perturbed, const Profile& profile,
                                        const TrainOptions& options, Rng& rng, TrainOutcome& outcome) = 0;
};

// What a cell asks of a method's training, for the cost model: whether stage 2 has samples to
// score, whether it scores them once (offline) or every batch (online), and how many rows a
// single pass scores.
struct TrainCost {
  bool scored = false;
  bool offline = false;
  long scored_rows = 0;
};

// A method's registry entry: everything the harness, the cost model and the tables need to know
// about it, so no file outside its own names it.
struct MethodEntry {
  std::string name;
  std::string description;
  std::unique_ptr<Method> (*factory)();
  int (*planned_steps)(const Profile&);  // training steps of the profile's schedule
  std::string label;                     // its column in tables
  std::string mix_label;                 // its column when D̃ is not empty, if different (dp: "Perturbed")
  // It filters D̃ in a stage 2: a cell's threshold and mode apply to it, it needs clean data for
  // stage 1, and its rows carry filter metrics and a filter log.
  bool filters = false;
  // CPU-seconds of its training at batch 256 and hidden 512, and of one policy call on 256 rows;
  // the sweep's cost model scales both.
  double (*train_seconds)(const Profile&, const TrainCost&) = nullptr;
  double call_seconds = 0;
  // The profile section it reads, [method.<name>] (several methods may share one: the filter's
  // bounds read dp's); null for a method without options.
  const MethodSection& (*section)() = nullptr;
  // The files it may write beside its row (TrainOutcome::logs): `train --out` checks each
  // `<out><suffix>` before any work.
  struct LogFile {
    std::string suffix, kind;
  };
  std::vector<LogFile> logs = {};
  // A first stage that methods share, exactly: the same data, model, random streams and steps,
  // whatever comes after (DSP's stage 1, whatever its threshold or mode, and dsp_oracle's). Cells
  // of methods naming the same stage 1 that differ only in what comes after train it once
  // (benchmark/shared_work.hpp). Null: none.
  struct SharedStage1 {
    std::string name;
    int (*steps)(const Profile&);
    double (*seconds)(const Profile&);  // its training, for the cost model (as train_seconds)
  };
  const SharedStage1* stage1 = nullptr;

  const std::string& label_for(int perturbed_episodes) const {
    return perturbed_episodes > 0 && !mix_label.empty() ? mix_label : label;
  }
};

// Every method the suite knows, in presentation order (mutable only for add() at start-up: a
// test's own method).
Registry<MethodEntry>& method_registry();
// Every registered method's profile section, once each, in registry order (the order of their
// results columns).
MethodSections method_sections();
// A profile read against those sections (core/profile.hpp).
inline Profile load_profile(const std::string& name_or_path) { return load_profile(name_or_path, method_sections()); }
inline Profile parse_profile(const std::string& toml_text, const std::string& source_name) {
  return parse_profile(toml_text, source_name, method_sections());
}
// Its values as results columns, with every registered method's options.
inline KeyValues describe_profile(const Profile& profile) { return profile.describe(method_sections()); }
// The entry of `name`; throws Error naming the unknown method and suggesting the nearest name.
const MethodEntry& find_method(const std::string& name);
std::unique_ptr<Method> make_method(const std::string& name);
// Whether `name` is a registered method that filters (false for a name not registered, e.g. a
// row of a results file written by another build).
inline bool method_filters(const std::string& name) {
  const MethodEntry* m = method_registry().lookup(name);
  return m && m->filters;
}

}  // namespace dspbench
