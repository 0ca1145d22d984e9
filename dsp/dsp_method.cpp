// "dsp": the Diffusion Stabilizer Policy. Stage 1 trains on the clean set D; stage 2 trains on
// D ∪ D̃ and leaves out of the loss every sample whose action error δ = ‖â − a‖² exceeds the
// threshold γ: per batch with the current policy (online) or once with the frozen stage-1
// policy (offline).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "core/error.hpp"
#include "core/fault.hpp"
#include "core/method.hpp"
#include "core/rng.hpp"
#include "dsp/diffusion_policy.hpp"
#include "dsp/thresholds/filter_metrics.hpp"
#include "dsp/thresholds/thresholds.hpp"

namespace dspbench {

namespace {

using dsp::DiffusionModel;
using namespace dsp;

// Squared action error of every row, in normalised action units.
void action_errors(const MatRM& predicted, const MatRM& actions, std::vector<double>& errors) {
  errors.resize(predicted.rows());
  for (int i = 0; i < predicted.rows(); ++i) errors[i] = (predicted.row(i) - actions.row(i)).squaredNorm();
}

// Log-space thresholds need δ > 0; a prediction that hits an action exactly gets the
// smallest positive double instead, so it still counts as the best-kept sample.
void floor_errors(std::vector<double>& errors) {
  for (double& e : errors)
    if (!(e > 0)) e = std::isfinite(e) ? 1e-300 : e;
}


// Filter counts over a window of stage-2 steps, closed into a FilterMetrics row. An undefined
// ratio (no perturbed sample seen, nothing dropped) is NaN and is written as an empty field.
class FilterWindow {
 public:
  void add(bool dropped, bool perturbed) { counts_.add(dropped, perturbed); }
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
    counts_ = thresholds::FilterCounts{};
    threshold_sum_ = 0;
    threshold_count_ = 0;
    return out;
  }

 private:
  thresholds::FilterCounts counts_;
  double threshold_sum_ = 0;
  long threshold_count_ = 0;
};

class DiffusionStabilizer : public Method {
 public:
  std::unique_ptr<Policy> train(const Dataset& clean, const Dataset& perturbed, const Profile& profile,
                                const TrainOptions& filter, Rng& rng, TrainOutcome& outcome) override {
    DSP_DEMAND(clean.size() > 0, "dsp: stage 1 needs clean demonstrations (--clean must be positive)");
    DSP_DEMAND(filter.mode == "online" || filter.mode == "offline",
               "unknown mode '" << filter.mode << "' (known: online, offline)");
    const auto& threshold = thresholds::find_threshold(filter.threshold);
    const Dataset mix = clean.concatenated(perturbed);
    const NormalizedDataset data = NormalizedDataset::fit(mix);
    const int n_clean = clean.size();
    const MatRM clean_inputs = data.inputs.topRows(n_clean);
    const MatRM clean_actions = data.actions.topRows(n_clean);
    const std::vector<uint8_t> clean_labels(data.perturbed.begin(), data.perturbed.begin() + n_clean);
    const std::vector<uint8_t> clean_source(n_clean, 0);

    const DiffusionOptions options = diffusion_options_for(profile, mix.input_dim(), mix.act_dim());
    Rng init_rng = rng.child("init");
    auto model = std::make_unique<DiffusionModel>(options, profile.batch_size, init_rng);
    record_diffusion_options(outcome, options);
    outcome.options.emplace_back("dsp.threshold", filter.threshold);
    outcome.options.emplace_back("dsp.mode", filter.mode);
    outcome.options.emplace_back("dsp.filter_clean", filter.filter_clean ? "true" : "false");
    outcome.options.emplace_back("dsp.error", "squared L2 in normalised action units");
    outcome.has_filter = true;

    // Stage 1: clean data only.
    BatchSampler clean_sampler(clean_inputs, clean_actions, clean_labels, clean_source, profile.batch_size);
    Rng train_rng = rng.child("train");
    if (!train_unfiltered(*model, clean_sampler, profile.dsp_stage1_steps, 0, train_rng, outcome))
      return std::make_unique<DiffusionPolicy>(std::move(model), data.input_norm, data.action_norm);

    Rng score_rng = rng.child("score");
    std::vector<double> errors;
    if (filter.mode == "offline") {
      // One pass of the frozen stage-1 policy over the scored set; stage 2 trains on what it kept.
      MatRM predicted;
      model->sample(data.inputs, predicted, score_rng, /*use_ema=*/true);
      if (fault_step("dsp.actions") == 1) predicted(0, 0) = std::numeric_limits<float>::quiet_NaN();
      if (!predicted.allFinite()) {  // the frozen stage-1 policy samples NaN/Inf: nothing to filter with
        outcome.diverged = true;
        outcome.diverged_at_step = profile.dsp_stage1_steps;
        outcome.divergence_cause = "non-finite sampled actions in the offline scoring pass";
        return std::make_unique<DiffusionPolicy>(std::move(model), data.input_norm, data.action_norm);
      }
      action_errors(predicted, data.actions, errors);
      std::vector<uint8_t> scored(mix.size(), 1);
      if (!filter.filter_clean)
        for (int i = 0; i < n_clean; ++i) scored[i] = 0;
      std::vector<double> scored_errors;
      for (int i = 0; i < mix.size(); ++i)
        if (scored[i]) scored_errors.push_back(errors[i]);
      std::vector<uint8_t> keep(mix.size(), 1);
      FilterWindow window;
      if (!scored_errors.empty()) {
        if (threshold.log_space) floor_errors(scored_errors);
        const double gamma = thresholds::compute_threshold(threshold.name, scored_errors);
        window.add_threshold(gamma);
        for (int i = 0; i < mix.size(); ++i) {
          if (!scored[i]) continue;
          keep[i] = thresholds::keeps(errors[i], gamma) ? 1 : 0;
          window.add(!keep[i], data.perturbed[i]);
        }
      }
      outcome.final_filter = window.close(0);
      outcome.filter_log.push_back(outcome.final_filter);
      MatRM kept_inputs(std::count(keep.begin(), keep.end(), uint8_t{1}), data.inputs.cols());
      MatRM kept_actions(kept_inputs.rows(), data.actions.cols());
      std::vector<uint8_t> kept_labels, kept_source;
      for (int i = 0, r = 0; i < mix.size(); ++i) {
        if (!keep[i]) continue;
        kept_inputs.row(r) = data.inputs.row(i);
        kept_actions.row(r) = data.actions.row(i);
        kept_labels.push_back(data.perturbed[i]);
        kept_source.push_back(data.from_perturbed[i]);
        ++r;
      }
      if (kept_inputs.rows() == 0) {
        // γ lies below every error (μ̂ − σ̂ does when the errors are heavy-tailed): stage 2 has nothing
        // to learn from, so the stage-1 policy is the result, as online mode skips an all-dropped batch.
        std::fprintf(stderr, "dspbench: dsp offline: threshold %s = %g keeps no transition; stage 2 is skipped and the "
                     "stage-1 policy is evaluated\n", filter.threshold.c_str(), outcome.final_filter.threshold);
        outcome.options.emplace_back("dsp.stage2", "skipped: the filter kept nothing");
        return std::make_unique<DiffusionPolicy>(std::move(model), data.input_norm, data.action_norm);
      }
      BatchSampler kept_sampler(kept_inputs, kept_actions, kept_labels, kept_source, profile.batch_size);
      train_unfiltered(*model, kept_sampler, profile.dsp_stage2_steps, profile.dsp_stage1_steps, train_rng, outcome);
      return std::make_unique<DiffusionPolicy>(std::move(model), data.input_norm, data.action_norm);
    }

    // Online: the current policy scores every mixed batch; samples above γ leave the loss.
    BatchSampler mix_sampler(data.inputs, data.actions, data.perturbed, data.from_perturbed, profile.batch_size);
    MatRM predicted(profile.batch_size, mix.act_dim());
    std::vector<float> weights(profile.batch_size);
    std::vector<double> scored_errors;
    FilterWindow window;
    const int fault_actions = fault_step("dsp.actions");  // test hook (core/fault.hpp); -1 in real runs
    for (int s = 0; s < profile.dsp_stage2_steps; ++s) {
      mix_sampler.draw(train_rng);
      model->sample(mix_sampler.inputs(), predicted, score_rng, /*use_ema=*/true);
      if (s + 1 == fault_actions) predicted(0, 0) = std::numeric_limits<float>::quiet_NaN();
      if (!predicted.allFinite()) {  // the scoring policy diverged: its errors (and γ) mean nothing
        outcome.diverged = true;
        outcome.diverged_at_step = profile.dsp_stage1_steps + s + 1;
        outcome.divergence_cause = "non-finite sampled actions in stage-2 scoring";
        break;
      }
      action_errors(predicted, mix_sampler.actions(), errors);
      // γ comes from the whole mixed batch (as the paper filters it); with filter_clean off,
      // samples from D are never dropped.
      const auto& labels = mix_sampler.perturbed();
      scored_errors.assign(errors.begin(), errors.end());
      if (threshold.log_space) floor_errors(scored_errors);
      const double gamma = thresholds::compute_threshold(threshold.name, scored_errors);
      window.add_threshold(gamma);
      for (int b = 0; b < profile.batch_size; ++b) {
        const bool drop = !thresholds::keeps(errors[b], gamma) && (filter.filter_clean || mix_sampler.from_perturbed(b));
        weights[b] = drop ? 0.0f : 1.0f;
        window.add(drop, labels[b]);
      }
      const float loss = model->train_step(mix_sampler.inputs(), mix_sampler.actions(), weights.data(), train_rng);
      outcome.final_loss = loss;
      ++outcome.steps;
      if (record_divergence(*model, loss, profile.dsp_stage1_steps + s + 1, outcome)) break;
      if ((s + 1) % profile.filter_log_every == 0 || s + 1 == profile.dsp_stage2_steps) {
        outcome.final_filter = window.close(s + 1);
        outcome.filter_log.push_back(outcome.final_filter);
      }
    }
    return std::make_unique<DiffusionPolicy>(std::move(model), data.input_norm, data.action_norm);
  }
};

}  // namespace

std::unique_ptr<Method> make_dsp_method() { return std::make_unique<DiffusionStabilizer>(); }

}  // namespace dspbench
