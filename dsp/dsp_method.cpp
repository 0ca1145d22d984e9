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
#include <sstream>
#include <string>

#include "core/error.hpp"
#include "core/fault.hpp"
#include "core/method.hpp"
#include "core/rng.hpp"
#include "diffusion/diffusion_policy.hpp"
#include "dsp/dsp_section.hpp"
#include "dsp/filter_diagnosis.hpp"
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
  using Group = MethodOption::Group;
  // The scoring choices the paper leaves open (issue 29), today's reading first (the default):
  //   error          δ over every action dimension; without the jaw dimensions (a jaw acts by
  //                  its sign, so a wrong jaw sample costs δ ≈ 1 where position noise costs 0.1);
  //                  or each dimension divided by its standard deviation on D
  //   error_samples  δ as the median over this many policy samples
  //   score_sampler  DDPM (stochastic, as evaluation samples) or DDIM with η = 0 from x_T = 0
  //                  (one deterministic action per state)
  //   normalizer     the min-max maps fitted on D ∪ D̃ before stage 1, or on D alone ("stage 1
  //                  using only clean data"; then stage 1 is the same for every noise and Ñ)
  static const MethodSection section{
      "dsp",
      {{"stage1_steps", "dsp_stage1_steps", true, 50000, 1, 100000000},
       {"stage2_steps", "dsp_stage2_steps", true, 50000, 1, 100000000},
       {"filter_log_every", "filter_log_every", true, 1000, 1, 100000000},
       {"error", "dsp_error", true, 0, 0, 0, Group::reading, {"all", "no_jaw", "spread"}},
       {"error_samples", "dsp_error_samples", true, 1, 1, 16, Group::reading},
       {"score_sampler", "dsp_score_sampler", true, 0, 0, 0, Group::reading, {"ddpm", "ddim"}},
       {"normalizer", "dsp_normalizer", true, 0, 0, 0, Group::reading, {"mix", "clean"}}},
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
  FilterDiagnosis diagnosis;  // the filter per sample, window by window (dsp/filter_diagnosis.hpp)

  template <class Io, class Self>
  static void snapshot_fields(Io& io, Self& p) {
    io(p.stage, p.window, p.keep, p.diagnosis);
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

// How stage 2 scores a sample: δ = Σ_j w_j (â_j − a_j)² in normalised units over `samples`
// policy samples (their median), each a DDPM sample or the deterministic DDIM one. The
// profile's [method.dsp] error, error_samples and score_sampler; the default (every w_j = 1, one
// DDPM sample) is the paper's literal δ = ‖â − a‖².
struct Scorer {
  std::string error = "all";  // "all", "no_jaw", "spread"
  std::vector<float> weights;  // per action dimension; empty: all 1 (the default path, unchanged)
  int samples = 1;
  bool deterministic = false;
  std::string describe;        // for the row's method_options

  static Scorer of(const Profile& profile, const TrainOptions& train, const NormalizedDataset& data, int n_clean) {
    Scorer sc;
    sc.error = profile.choice_option(dsp::dsp_section(), "error");
    sc.samples = profile.integer_option(dsp::dsp_section(), "error_samples");
    sc.deterministic = profile.choice_option(dsp::dsp_section(), "score_sampler") == "ddim";
    const int a = static_cast<int>(data.actions.cols());
    std::ostringstream what;
    if (sc.error == "no_jaw") {
      sc.weights.assign(a, 1.0f);
      std::string dims;
      for (int j : train.jaw_dims)
        if (j >= 0 && j < a) {
          sc.weights[j] = 0.0f;
          dims += (dims.empty() ? "" : " ") + std::to_string(j);
        }
      what << "squared L2 in normalised action units without the jaw dimension(s) "
           << (dims.empty() ? "(none: the task has no jaw)" : dims);
    } else if (sc.error == "spread") {
      // Each dimension divided by its variance on D, so each counts by its own spread.
      sc.weights.assign(a, 1.0f);
      const auto clean = data.actions.topRows(n_clean);
      for (int j = 0; j < a; ++j) {
        const double mean = clean.col(j).cast<double>().mean();
        const double var = (clean.col(j).cast<double>().array() - mean).square().mean();
        sc.weights[j] = static_cast<float>(var > 1e-12 ? 1.0 / var : 0.0);
      }
      what << "squared error in normalised action units, each dimension divided by its variance on D";
    } else {
      what << "squared L2 in normalised action units";
    }
    if (sc.samples > 1) what << "; the median over " << sc.samples << " policy samples";
    what << (sc.deterministic ? "; sampled by DDIM (eta = 0) from x_T = 0, deterministic"
                              : "; sampled by DDPM as in evaluation");
    sc.describe = what.str();
    return sc;
  }

  // δ of every row into `errors`; each dimension's squared error (unweighted, the mean over the
  // samples) into `squared`. Draws from `rng` only when sampling by DDPM.
  void score(DiffusionModel& model, const MatRM& inputs, const MatRM& actions, Rng& rng, MatRM& predicted,
             std::vector<double>& errors, MatRM& squared, std::vector<double>& per_sample) const {
    const Eigen::Index rows = inputs.rows();
    squared.setZero(rows, actions.cols());
    if (samples > 1) per_sample.assign(static_cast<size_t>(rows) * samples, 0.0);
    errors.resize(rows);
    for (int k = 0; k < samples; ++k) {
      if (deterministic) model.sample_deterministic(inputs, predicted, /*use_ema=*/true);
      else model.sample(inputs, predicted, rng, /*use_ema=*/true);
      if (!predicted.allFinite()) return;  // the caller sees it through `predicted`
      const MatRM diff = (predicted - actions).array().square().matrix();
      squared += diff / static_cast<float>(samples);
      std::vector<double>& out = samples > 1 ? per_sample : errors;
      const size_t offset = samples > 1 ? static_cast<size_t>(k) * rows : 0;
      if (weights.empty() && samples == 1) {
        action_errors(predicted, actions, errors);  // the paper's δ, computed as it always was
      } else {
        for (Eigen::Index i = 0; i < rows; ++i) {
          double d = 0;
          for (Eigen::Index j = 0; j < actions.cols(); ++j)
            d += static_cast<double>(weights.empty() ? 1.0f : weights[j]) * diff(i, j);
          out[offset + i] = d;
        }
      }
    }
    if (samples > 1) {
      std::vector<double> column(samples);
      for (Eigen::Index i = 0; i < rows; ++i) {
        for (int k = 0; k < samples; ++k) column[k] = per_sample[static_cast<size_t>(k) * rows + i];
        std::sort(column.begin(), column.end());
        errors[i] = samples % 2 ? column[samples / 2] : 0.5 * (column[samples / 2 - 1] + column[samples / 2]);
      }
    }
  }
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
  Scorer scorer;
  // Per row of the mix, for the diagnosis: its step within its episode and what the expert did.
  std::vector<int> row_step;
  std::vector<uint8_t> row_event;
  int horizon = 1;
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
  // Nothing of stage 1 depends on the threshold, the mode or the oracle filter: the harness may
  // start every cell that differs only in those from this state.
  if (st.filter.stage1_done && st.checkpoints && st.checkpoints->state)
    st.filter.stage1_done(st.stage1_end(), st.checkpoints->state);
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
                   std::vector<uint8_t>& keep, FilterDiagnosis& diagnosis) {
  const int first = st.filter.filter_clean ? 0 : st.n_clean;  // the scored rows are [first, rows)
  MatRM predicted, squared;
  std::vector<double> errors, scratch, per_sample;
  st.scorer.score(model, rows_of(st.data.inputs, first, st.rows()), rows_of(st.data.actions, first, st.rows()),
                  score_rng, predicted, errors, squared, per_sample);
  if (fault_step("dsp.actions") == 1) predicted(0, 0) = std::numeric_limits<float>::quiet_NaN();
  if (!predicted.allFinite()) {  // the frozen stage-1 policy samples NaN/Inf: nothing to filter with
    outcome.diverged = true;
    outcome.diverged_at_step = st.stage1_steps();
    outcome.divergence_cause = "non-finite sampled actions in the offline scoring pass";
    return false;
  }
  const std::vector<uint8_t> droppable(errors.size(), 1);
  std::vector<float> weights;
  const FilterDecision d = filter_samples(st.threshold, errors, droppable, weights, scratch);
  FilterWindow window;
  window.add_threshold(d.gamma);
  outcome.stage2.threshold_sum = d.gamma;
  outcome.stage2.threshold_count = 1;
  keep.assign(st.rows(), 1);
  diagnosis.add_threshold(d.gamma);
  for (int i = first; i < st.rows(); ++i) {
    keep[i] = weights[i - first] > 0 ? 1 : 0;
    window.add(!keep[i], st.data.perturbed[i], i < st.n_clean);
    diagnosis.add({errors[i - first], true, !keep[i], i < st.n_clean, st.data.perturbed[i] != 0, st.row_step[i],
                   st.row_event[i], squared.data() + static_cast<size_t>(i - first) * squared.cols()});
  }
  diagnosis.close(0);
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
  if (run.progress.keep.empty() &&
      !score_offline(model, st, run.score_rng, outcome, run.progress.keep, run.progress.diagnosis))
    return;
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
  MatRM predicted(batch, st.data.actions.cols()), squared;
  std::vector<double> errors, scratch, per_sample;
  std::vector<float> weights(batch);
  std::vector<uint8_t> droppable(batch);
  FilterWindow& window = run.progress.window;
  FilterDiagnosis& diagnosis = run.progress.diagnosis;
  Rng& train_rng = run.train_rng;
  const int fault_actions = fault_step("dsp.actions");  // test hook (core/fault.hpp); -1 in real runs
  for (int s = st.stage2_done() - st.stage1_end(); s < st.stage2_steps(); ++s) {
    const int step = st.stage1_steps() + s + 1;
    sampler.draw(train_rng);
    st.scorer.score(model, sampler.inputs(), sampler.actions(), run.score_rng, predicted, errors, squared, per_sample);
    if (s + 1 == fault_actions) predicted(0, 0) = std::numeric_limits<float>::quiet_NaN();
    if (!predicted.allFinite()) {  // the scoring policy diverged: its errors (and γ) mean nothing
      outcome.diverged = true;
      outcome.diverged_at_step = step;
      outcome.divergence_cause = "non-finite sampled actions in stage-2 scoring";
      return;
    }
    for (int b = 0; b < batch; ++b) droppable[b] = st.filter.filter_clean || sampler.from_perturbed(b);
    const FilterDecision d = filter_samples(st.threshold, errors, droppable, weights, scratch);
    window.add_threshold(d.gamma);
    diagnosis.add_threshold(d.gamma);
    outcome.stage2.threshold_sum += d.gamma;
    ++outcome.stage2.threshold_count;
    for (int b = 0; b < batch; ++b) {
      if (droppable[b]) window.add(weights[b] == 0, sampler.perturbed()[b], !sampler.from_perturbed(b));
      tally(outcome.stage2, weights[b] > 0, sampler.from_perturbed(b));
      const int row = sampler.source_row(b);
      diagnosis.add({errors[b], droppable[b] != 0, droppable[b] && weights[b] == 0, !sampler.from_perturbed(b),
                     sampler.perturbed()[b] != 0, st.row_step[row], st.row_event[row],
                     squared.data() + static_cast<size_t>(b) * squared.cols()});
    }
    const float loss = model.train_step(sampler.inputs(), sampler.actions(), weights.data(), train_rng);
    outcome.final_loss = loss;
    ++outcome.steps;
    if (record_divergence(model, loss, step, outcome)) return;
    const bool stop = st.checkpoints && !st.checkpoints->evaluate(step, outcome);
    if ((s + 1) % st.log_every() == 0 || s + 1 == st.stage2_steps() || stop) {
      outcome.final_filter = window.close(s + 1);
      outcome.filter_log.push_back(outcome.final_filter);
      diagnosis.close(s + 1);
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

// Each row's step within its episode (rows of an episode are consecutive, in order), its expert
// event (unknown when the data has none), and the horizon the steps lie in.
void describe_rows(const Dataset& mix, const TrainOptions& train, Stage2& st) {
  st.row_step.assign(mix.size(), 0);
  st.row_event = mix.expert_event.empty() ? std::vector<uint8_t>(mix.size(), kEventUnknown) : mix.expert_event;
  int longest = 0;
  for (int i = 0; i < mix.size(); ++i) {
    st.row_step[i] = i > 0 && mix.episode[i] == mix.episode[i - 1] ? st.row_step[i - 1] + 1 : 0;
    longest = std::max(longest, st.row_step[i] + 1);
  }
  st.horizon = std::max(train.horizon, longest);
}

// Which data the normalisers are fitted on ([method.dsp] normalizer): D ∪ D̃ (null: the mix
// itself) or D alone.
const Dataset* normalizer_fit_set(const Profile& profile, const Dataset& clean, TrainOutcome& outcome) {
  const bool on_clean = profile.choice_option(dsp::dsp_section(), "normalizer") == "clean";
  outcome.options.emplace_back("dsp.normalizer", on_clean ? "fitted on D (stage 1's data) and kept for stage 2"
                                                          : "fitted on D and D~ before stage 1");
  return on_clean ? &clean : nullptr;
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
    const Dataset mix = clean.concatenated(perturbed);
    const Dataset* fit_on = normalizer_fit_set(profile, clean, outcome);
    DiffusionTraining t(mix, profile, filter, rng, outcome, fit_on);
    DspRun run(t, filter, rng, outcome);
    Stage2 st{t.data, profile, filter, threshold, clean.size(), &t.checkpoints, run.resumed,
              Scorer::of(profile, filter, t.data, clean.size()), {}, {}, 1};
    describe_rows(mix, filter, st);
    run.progress.diagnosis.start(mix.act_dim(), st.horizon);
    outcome.options.emplace_back("dsp.threshold", filter.threshold);
    outcome.options.emplace_back("dsp.mode", filter.mode);
    outcome.options.emplace_back("dsp.filter_clean", filter.filter_clean ? "true" : "false");
    outcome.options.emplace_back("dsp.filtered_set", filter.filter_clean ? "D and D~" : "D~ only");
    outcome.options.emplace_back("dsp.gamma_over", filter.mode == "offline"
                                                       ? (filter.filter_clean ? "D and D~, scored once" : "D~, scored once")
                                                       : "the whole mixed batch");
    outcome.options.emplace_back("dsp.error", st.scorer.describe);
    outcome.has_filter = true;

    DiffusionModel& model = *t.model;
    if (!train_stage1(model, st, run, outcome)) return t.policy();
    if (perturbed.size() == 0 && !filter.filter_clean) stage2_nothing_to_filter(model, st, run, outcome);
    else if (filter.mode == "offline") stage2_offline(model, st, run, outcome);
    else stage2_online(model, st, run, outcome);
    if (!run.progress.diagnosis.empty())
      outcome.logs.push_back({kDiagnosisSuffix, "filter_diagnosis", run.progress.diagnosis.csv()});
    return t.policy();
  }

 private:
  bool oracle_filter_;

  std::unique_ptr<Policy> train_with_oracle_filter(const Dataset& clean, const Dataset& perturbed, const Profile& profile,
                                                   const TrainOptions& options, Rng& rng, TrainOutcome& outcome) {
    DSP_DEMAND(clean.size() > 0, "dsp_oracle: stage 1 needs clean demonstrations (--clean must be positive)");
    const Dataset* fit_on = normalizer_fit_set(profile, clean, outcome);
    DiffusionTraining t(clean.concatenated(perturbed), profile, options, rng, outcome, fit_on);
    DspRun run(t, options, rng, outcome);
    // Stage 2 scores nothing: the threshold is unused.
    const Stage2 st{t.data, profile, options, thresholds::find_threshold("mean"), clean.size(), &t.checkpoints,
                    run.resumed, Scorer{}, {}, {}, 1};
    outcome.options.emplace_back("dsp.filter", "oracle (the transitions labelled perturbed); not the paper's");
    if (train_stage1(*t.model, st, run, outcome)) stage2_oracle(*t.model, st, run, outcome);
    return t.policy();
  }
};

}  // namespace

std::unique_ptr<Method> make_dsp_method() { return std::make_unique<DiffusionStabilizer>(); }
std::unique_ptr<Method> make_dsp_oracle_method() { return std::make_unique<DiffusionStabilizer>(/*oracle_filter=*/true); }

}  // namespace dspbench
