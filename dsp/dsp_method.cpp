// "dsp": the Diffusion Stabilizer Policy, as the paper's Algorithm reads. Stage 1 trains on the
// clean set D; stage 2 trains on D ∪ D̃ and leaves out of the loss the samples of D̃ whose action
// error δ = ‖â − a‖² exceeds the threshold γ: per mixed batch with the current policy (online,
// γ over the whole batch) or once with the frozen stage-1 policy (offline, γ over D̃). With
// TrainOptions::filter_clean the samples of D can be dropped too (the other reading).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <string>

#include "core/error.hpp"
#include "core/fault.hpp"
#include "core/method.hpp"
#include "core/rng.hpp"
#include "diffusion/diffusion_policy.hpp"
#include "dsp/dsp_section.hpp"
#include "dsp/stage2_filter.hpp"
#include "dsp/thresholds/filter_metrics.hpp"
#include "dsp/thresholds/thresholds.hpp"

namespace dspbench {

namespace {
// Stage-2 steps / filter_log_every rows are kept in memory.
std::string at_most_a_million_filter_rows(const std::map<std::string, double>& v) {
  constexpr long kMaxFilterRows = 1000000;
  const long rows = static_cast<long>(v.at("stage2_steps")) / static_cast<long>(v.at("filter_log_every"));
  if (rows <= kMaxFilterRows) return "";
  return "'stage2_steps' / 'filter_log_every' = " + std::to_string(rows) + " filter-log rows; at most " +
         std::to_string(kMaxFilterRows);
}
}  // namespace

// The paper's 100k steps, split evenly (the paper does not say how; ours).
const MethodSection& dsp::dsp_section() {
  static const MethodSection section{"dsp",
                                     {{"stage1_steps", "dsp_stage1_steps", true, 50000, 1, 100000000},
                                      {"stage2_steps", "dsp_stage2_steps", true, 50000, 1, 100000000},
                                      {"filter_log_every", "filter_log_every", true, 1000, 1, 100000000}},
                                     &at_most_a_million_filter_rows};
  return section;
}

namespace {

using diffusion::DiffusionModel;
using namespace diffusion;
using namespace dsp;

// Filter counts over a window of stage-2 steps, closed into a FilterMetrics row. Only droppable
// samples are counted: recall and accuracy describe the filter on the set it filters. An
// undefined ratio (no perturbed sample seen, nothing dropped) is NaN, written as an empty field.
class FilterWindow {
 public:
  void add(bool dropped, bool perturbed, bool from_clean_set) {
    counts_.add(dropped, perturbed);
    clean_set_ += from_clean_set ? 1 : 0;
  }
  void add_threshold(double value) {
    threshold_sum_ += value;
    ++threshold_count_;
  }
  FilterMetrics close(int step) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    FilterMetrics out;
    out.step = step;
    out.seen = static_cast<long>(counts_.total());
    out.perturbed_seen = static_cast<long>(counts_.perturbed());
    out.dropped = static_cast<long>(counts_.dropped());
    out.perturbed_dropped = static_cast<long>(counts_.perturbed_dropped);
    out.recall = counts_.recall().value_or(nan);
    out.accuracy = counts_.accuracy().value_or(nan);
    out.precision = counts_.precision().value_or(nan);
    out.kept_fraction = counts_.kept_fraction().value_or(nan);
    out.threshold = threshold_count_ ? threshold_sum_ / threshold_count_ : nan;
    out.clean_set_scored = clean_set_;
    *this = FilterWindow{};
    return out;
  }

  template <class Io, class Self>
  static void snapshot_fields(Io& io, Self& w) {
    io(w.counts_.perturbed_dropped, w.counts_.perturbed_kept, w.counts_.clean_dropped, w.counts_.clean_kept,
       w.clean_set_, w.threshold_sum_, w.threshold_count_);
  }

 private:
  thresholds::FilterCounts counts_;
  long clean_set_ = 0;
  double threshold_sum_ = 0;
  long threshold_count_ = 0;
};

// What a DSP run carries from one step to the next besides the model, its random streams and
// the outcome: the stage it is in and the state of the stage-2 filter. A snapshot holds it all.
struct DspProgress {
  int stage = 1;
  FilterWindow window;        // online: the stage-2 steps not yet closed into a filter-log row
  std::vector<uint8_t> keep;  // offline: the scoring pass's keep mask over the mix (empty before it)

  template <class Io, class Self>
  static void snapshot_fields(Io& io, Self& p) {
    io(p.stage, p.window, p.keep);
  }
};

// A DSP run's random streams and progress, hooked into the snapshots of its checkpoints, and
// restored from the snapshot it resumes (TrainOptions::resume), if any. Stays where it is built:
// the hook refers to it.
struct DspRun {
  Rng train_rng;
  Rng score_rng;  // made before stage 1, which does not use it: deriving a child leaves `rng` as it is
  DspProgress progress;
  int resumed = 0;  // the step the run resumed after (0: none)

  DspRun(DiffusionTraining& t, const TrainOptions& train, const Rng& rng, TrainOutcome& outcome)
      : train_rng(rng.child("train")), score_rng(rng.child("score")) {
    auto state = [this, &t, &outcome](auto& io) { io(*t.model, outcome, train_rng, score_rng, progress); };
    t.checkpoints.state = state;
    resumed = train.resume.restore(state);
  }
  DspRun(const DspRun&) = delete;
  DspRun& operator=(const DspRun&) = delete;
};

// What stage 2 works on: the normalised mix (D first, then D̃) and the filter's choices.
struct Stage2 {
  const NormalizedDataset& data;
  const Profile& profile;
  const TrainOptions& filter;
  const thresholds::ThresholdEntry& threshold;
  int n_clean;
  CheckpointPolicy* checkpoints;  // success along training (TrainOptions::checkpoints)
  int resumed;                    // the step a snapshot resumed the run after (0: none)
  int rows() const { return static_cast<int>(data.inputs.rows()); }
  bool droppable(int row) const { return filter.filter_clean || row >= n_clean; }
  int stage1_steps() const { return profile.integer_option(dsp::dsp_section(), "stage1_steps"); }
  int stage2_steps() const { return profile.integer_option(dsp::dsp_section(), "stage2_steps"); }
  int log_every() const { return profile.integer_option(dsp::dsp_section(), "filter_log_every"); }
  int stage1_end() const { return stage1_steps(); }
  int stage2_end() const { return stage1_steps() + stage2_steps(); }
  // The last step stage 2 has done (its first step is stage1_end() + 1).
  int stage2_done() const { return std::max(resumed, stage1_end()); }
};

// Rows [begin, end) of a matrix, copied (the offline pass scores D̃ alone).
MatRM rows_of(const MatRM& m, int begin, int end) { return m.middleRows(begin, end - begin); }

// Tallies the whole stage 2 for the result row, batch by batch or row by row.
void tally(Stage2Summary& s, bool kept, bool from_perturbed_set) {
  ++s.samples;
  s.kept += kept ? 1 : 0;
  if (from_perturbed_set) {
    ++s.perturbed_set;
    s.perturbed_set_kept += kept ? 1 : 0;
  }
}

// Stage 1: the clean set only, unless the run resumed past it. False when training ends in it
// (diverged, or a flat curve).
bool train_stage1(DiffusionModel& model, const Stage2& st, DspRun& run, TrainOutcome& outcome) {
  if (run.progress.stage == 2) return true;
  const MatRM clean_inputs = st.data.inputs.topRows(st.n_clean);
  const MatRM clean_actions = st.data.actions.topRows(st.n_clean);
  const std::vector<uint8_t> clean_labels(st.data.perturbed.begin(), st.data.perturbed.begin() + st.n_clean);
  const std::vector<uint8_t> clean_source(st.n_clean, 0);
  BatchSampler sampler(clean_inputs, clean_actions, clean_labels, clean_source, st.profile.batch_size);
  if (!train_unfiltered(model, sampler, st.resumed, st.stage1_end(), run.train_rng, outcome, st.checkpoints))
    return false;
  run.progress.stage = 2;
  return true;
}

// Nothing can be dropped (no D̃ and only D̃ is filtered): stage 2 continues on D as it is, with
// no scoring pass, and the row says so.
void stage2_nothing_to_filter(DiffusionModel& model, const Stage2& st, DspRun& run, TrainOutcome& outcome) {
  outcome.options.emplace_back("dsp.stage2", "unfiltered: no perturbed set to filter");
  BatchSampler sampler(st.data.inputs, st.data.actions, st.data.perturbed, st.data.from_perturbed, st.profile.batch_size);
  train_unfiltered(model, sampler, st.stage2_done(), st.stage2_end(), run.train_rng, outcome, st.checkpoints);
  outcome.stage2.samples = outcome.stage2.kept =
      (outcome.steps - st.stage1_end()) * static_cast<long>(st.profile.batch_size);
}

// Offline: the frozen stage-1 policy scores the droppable rows once (D̃, or D ∪ D̃); γ comes
// from those scores; stage 2 trains unfiltered on what is kept.
// The pass: fills `keep` (over the mix), the filter-log row and the stage-2 tallies. False when
// stage 2 has nothing to train (the scores are non-finite, or the filter keeps nothing).
bool score_offline(DiffusionModel& model, const Stage2& st, Rng& score_rng, TrainOutcome& outcome,
                   std::vector<uint8_t>& keep) {
  const int first = st.filter.filter_clean ? 0 : st.n_clean;  // the scored rows are [first, rows)
  MatRM predicted;
  model.sample(rows_of(st.data.inputs, first, st.rows()), predicted, score_rng, /*use_ema=*/true);
  if (fault_step("dsp.actions") == 1) predicted(0, 0) = std::numeric_limits<float>::quiet_NaN();
  if (!predicted.allFinite()) {  // the frozen stage-1 policy samples NaN/Inf: nothing to filter with
    outcome.diverged = true;
    outcome.diverged_at_step = st.stage1_steps();
    outcome.divergence_cause = "non-finite sampled actions in the offline scoring pass";
    return false;
  }
  std::vector<double> errors, scratch;
  action_errors(predicted, rows_of(st.data.actions, first, st.rows()), errors);
  const std::vector<uint8_t> droppable(errors.size(), 1);
  std::vector<float> weights;
  const FilterDecision d = filter_samples(st.threshold, errors, droppable, weights, scratch);
  FilterWindow window;
  window.add_threshold(d.gamma);
  outcome.stage2.threshold_sum = d.gamma;
  outcome.stage2.threshold_count = 1;
  keep.assign(st.rows(), 1);
  for (int i = first; i < st.rows(); ++i) {
    keep[i] = weights[i - first] > 0 ? 1 : 0;
    window.add(!keep[i], st.data.perturbed[i], i < st.n_clean);
  }
  for (int i = 0; i < st.rows(); ++i) tally(outcome.stage2, keep[i], i >= st.n_clean);
  outcome.final_filter = window.close(0);
  outcome.filter_log.push_back(outcome.final_filter);

  const int kept_rows = static_cast<int>(std::count(keep.begin(), keep.end(), uint8_t{1}));
  if (kept_rows == 0) {
    // γ lies below every error (μ̂ − σ̂ does when the errors are heavy-tailed) and D is dropped too:
    // stage 2 has nothing to learn from, so the stage-1 policy is the result.
    std::fprintf(stderr, "dspbench: dsp offline: threshold %s = %g keeps no transition; stage 2 is skipped and the "
                 "stage-1 policy is evaluated\n", st.filter.threshold.c_str(), d.gamma);
    outcome.options.emplace_back("dsp.stage2", "skipped: the filter kept nothing");
    return false;
  }
  return true;
}

void stage2_offline(DiffusionModel& model, const Stage2& st, DspRun& run, TrainOutcome& outcome) {
  // A run resumed inside stage 2 has had its pass: the snapshot holds its keep mask, log row and tallies.
  if (run.progress.keep.empty() && !score_offline(model, st, run.score_rng, outcome, run.progress.keep)) return;
  const std::vector<uint8_t>& keep = run.progress.keep;
  const int kept_rows = static_cast<int>(std::count(keep.begin(), keep.end(), uint8_t{1}));
  MatRM kept_inputs(kept_rows, st.data.inputs.cols()), kept_actions(kept_rows, st.data.actions.cols());
  std::vector<uint8_t> kept_labels, kept_source;
  for (int i = 0, r = 0; i < st.rows(); ++i) {
    if (!keep[i]) continue;
    kept_inputs.row(r) = st.data.inputs.row(i);
    kept_actions.row(r) = st.data.actions.row(i);
    kept_labels.push_back(st.data.perturbed[i]);
    kept_source.push_back(st.data.from_perturbed[i]);
    ++r;
  }
  BatchSampler sampler(kept_inputs, kept_actions, kept_labels, kept_source, st.profile.batch_size);
  train_unfiltered(model, sampler, st.stage2_done(), st.stage2_end(), run.train_rng, outcome, st.checkpoints);
}

// Online: the current policy scores every mixed batch; γ comes from the whole batch; droppable
// samples above γ leave that step's loss.
void stage2_online(DiffusionModel& model, const Stage2& st, DspRun& run, TrainOutcome& outcome) {
  const int batch = st.profile.batch_size;
  BatchSampler sampler(st.data.inputs, st.data.actions, st.data.perturbed, st.data.from_perturbed, batch);
  MatRM predicted(batch, st.data.actions.cols());
  std::vector<double> errors, scratch;
  std::vector<float> weights(batch);
  std::vector<uint8_t> droppable(batch);
  FilterWindow& window = run.progress.window;
  Rng& train_rng = run.train_rng;
  const int fault_actions = fault_step("dsp.actions");  // test hook (core/fault.hpp); -1 in real runs
  for (int s = st.stage2_done() - st.stage1_end(); s < st.stage2_steps(); ++s) {
    const int step = st.stage1_steps() + s + 1;
    sampler.draw(train_rng);
    model.sample(sampler.inputs(), predicted, run.score_rng, /*use_ema=*/true);
    if (s + 1 == fault_actions) predicted(0, 0) = std::numeric_limits<float>::quiet_NaN();
    if (!predicted.allFinite()) {  // the scoring policy diverged: its errors (and γ) mean nothing
      outcome.diverged = true;
      outcome.diverged_at_step = step;
      outcome.divergence_cause = "non-finite sampled actions in stage-2 scoring";
      return;
    }
    action_errors(predicted, sampler.actions(), errors);
    for (int b = 0; b < batch; ++b) droppable[b] = st.filter.filter_clean || sampler.from_perturbed(b);
    const FilterDecision d = filter_samples(st.threshold, errors, droppable, weights, scratch);
    window.add_threshold(d.gamma);
    outcome.stage2.threshold_sum += d.gamma;
    ++outcome.stage2.threshold_count;
    for (int b = 0; b < batch; ++b) {
      if (droppable[b]) window.add(weights[b] == 0, sampler.perturbed()[b], !sampler.from_perturbed(b));
      tally(outcome.stage2, weights[b] > 0, sampler.from_perturbed(b));
    }
    const float loss = model.train_step(sampler.inputs(), sampler.actions(), weights.data(), train_rng);
    outcome.final_loss = loss;
    ++outcome.steps;
    if (record_divergence(model, loss, step, outcome)) return;
    const bool stop = st.checkpoints && !st.checkpoints->evaluate(step, outcome);
    if ((s + 1) % st.log_every() == 0 || s + 1 == st.stage2_steps() || stop) {
      outcome.final_filter = window.close(s + 1);
      outcome.filter_log.push_back(outcome.final_filter);
    }
    if (stop) return;
    if (st.checkpoints) st.checkpoints->save(step);  // after the window is closed: the step is complete
  }
}

// Not the paper's: DSP's schedule with a perfect filter ("dsp_oracle"). Stage 2 draws the same
// mixed batches as online DSP, and the samples of D̃ labelled perturbed leave the loss; nothing is
// scored. Against "dsp" it says what the threshold filter loses, against "oracle" (the same
// filter, one stage on the kept set) what the schedule does.
void stage2_oracle(DiffusionModel& model, const Stage2& st, DspRun& run, TrainOutcome& outcome) {
  outcome.options.emplace_back("dsp.stage2", "oracle: the samples of D~ labelled perturbed leave the loss");
  const int batch = st.profile.batch_size;
  BatchSampler sampler(st.data.inputs, st.data.actions, st.data.perturbed, st.data.from_perturbed, batch);
  std::vector<float> weights(batch);
  Rng& train_rng = run.train_rng;
  for (int s = st.stage2_done() - st.stage1_end(); s < st.stage2_steps(); ++s) {
    const int step = st.stage1_steps() + s + 1;
    sampler.draw(train_rng);
    for (int b = 0; b < batch; ++b) {
      const bool drop = sampler.from_perturbed(b) && sampler.perturbed()[b];
      weights[b] = drop ? 0.0f : 1.0f;
      tally(outcome.stage2, !drop, sampler.from_perturbed(b));
    }
    const float loss = model.train_step(sampler.inputs(), sampler.actions(), weights.data(), train_rng);
    outcome.final_loss = loss;
    ++outcome.steps;
    if (record_divergence(model, loss, step, outcome)) return;
    if (st.checkpoints && !st.checkpoints->keep_training(step, outcome)) return;
  }
}

class DiffusionStabilizer : public Method {
 public:
  explicit DiffusionStabilizer(bool oracle_filter = false) : oracle_filter_(oracle_filter) {}

  std::unique_ptr<Policy> train(const Dataset& clean, const Dataset& perturbed, const Profile& profile,
                                const TrainOptions& filter, Rng& rng, TrainOutcome& outcome) override {
    if (oracle_filter_) return train_with_oracle_filter(clean, perturbed, profile, filter, rng, outcome);
    DSP_DEMAND(clean.size() > 0, "dsp: stage 1 needs clean demonstrations (--clean must be positive)");
    DSP_DEMAND(filter.mode == "online" || filter.mode == "offline",
               "unknown mode '" << filter.mode << "' (known: online, offline)");
    const thresholds::ThresholdEntry& threshold = thresholds::find_threshold(filter.threshold);
    DiffusionTraining t(clean.concatenated(perturbed), profile, filter, rng, outcome);
    DspRun run(t, filter, rng, outcome);
    const Stage2 st{t.data, profile, filter, threshold, clean.size(), &t.checkpoints, run.resumed};
    outcome.options.emplace_back("dsp.threshold", filter.threshold);
    outcome.options.emplace_back("dsp.mode", filter.mode);
    outcome.options.emplace_back("dsp.filter_clean", filter.filter_clean ? "true" : "false");
    outcome.options.emplace_back("dsp.filtered_set", filter.filter_clean ? "D and D~" : "D~ only");
    outcome.options.emplace_back("dsp.gamma_over", filter.mode == "offline"
                                                       ? (filter.filter_clean ? "D and D~, scored once" : "D~, scored once")
                                                       : "the whole mixed batch");
    outcome.options.emplace_back("dsp.error", "squared L2 in normalised action units");
    outcome.has_filter = true;

    DiffusionModel& model = *t.model;
    if (!train_stage1(model, st, run, outcome)) return t.policy();
    if (perturbed.size() == 0 && !filter.filter_clean) stage2_nothing_to_filter(model, st, run, outcome);
    else if (filter.mode == "offline") stage2_offline(model, st, run, outcome);
    else stage2_online(model, st, run, outcome);
    return t.policy();
  }

 private:
  bool oracle_filter_;

  std::unique_ptr<Policy> train_with_oracle_filter(const Dataset& clean, const Dataset& perturbed, const Profile& profile,
                                                   const TrainOptions& options, Rng& rng, TrainOutcome& outcome) {
    DSP_DEMAND(clean.size() > 0, "dsp_oracle: stage 1 needs clean demonstrations (--clean must be positive)");
    DiffusionTraining t(clean.concatenated(perturbed), profile, options, rng, outcome);
    DspRun run(t, options, rng, outcome);
    // Stage 2 scores nothing: the threshold is unused.
    const Stage2 st{t.data, profile, options, thresholds::find_threshold("mean"), clean.size(), &t.checkpoints,
                    run.resumed};
    outcome.options.emplace_back("dsp.filter", "oracle (the transitions labelled perturbed); not the paper's");
    if (train_stage1(*t.model, st, run, outcome)) stage2_oracle(*t.model, st, run, outcome);
    return t.policy();
  }
};

}  // namespace

std::unique_ptr<Method> make_dsp_method() { return std::make_unique<DiffusionStabilizer>(); }
std::unique_ptr<Method> make_dsp_oracle_method() { return std::make_unique<DiffusionStabilizer>(/*oracle_filter=*/true); }

}  // namespace dspbench
