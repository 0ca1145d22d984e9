#include "dsp/stage2_filter.hpp"

#include <cmath>

#include "core/error.hpp"

namespace dspbench::dsp {

void action_errors(const MatRM& predicted, const MatRM& actions, std::vector<double>& errors) {
  errors.resize(predicted.rows());
  for (int i = 0; i < predicted.rows(); ++i) errors[i] = (predicted.row(i) - actions.row(i)).squaredNorm();
}

FilterDecision filter_samples(const thresholds::ThresholdEntry& threshold, const std::vector<double>& errors,
                              const std::vector<uint8_t>& droppable, std::vector<float>& weights,
                              std::vector<double>& scratch) {
  DSP_DEMAND(droppable.size() == errors.size(), "filter_samples: " << errors.size() << " errors but "
                                                                   << droppable.size() << " droppable flags");
  FilterDecision d;
  if (threshold.log_space) {
    scratch.assign(errors.begin(), errors.end());
    for (double& e : scratch)
      if (!(e > 0)) e = std::isfinite(e) ? 1e-300 : e;
    d.gamma = thresholds::compute_threshold(threshold.name, scratch);
  } else {
    d.gamma = thresholds::compute_threshold(threshold.name, errors);
  }
  weights.resize(errors.size());
  for (size_t i = 0; i < errors.size(); ++i) {
    const bool drop = droppable[i] && !thresholds::keeps(errors[i], d.gamma);
    weights[i] = drop ? 0.0f : 1.0f;
    d.droppable += droppable[i] ? 1 : 0;
    d.dropped += drop ? 1 : 0;
  }
  return d;
}

}  // namespace dspbench::dsp
