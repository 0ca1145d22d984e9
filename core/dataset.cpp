#include "core/dataset.hpp"

#include <algorithm>
#include <sstream>

#include "core/error.hpp"

namespace dspbench {

int Dataset::perturbed_count() const {
  return static_cast<int>(std::count(perturbed.begin(), perturbed.end(), uint8_t{1}));
}

Dataset Dataset::select(const std::vector<uint8_t>& keep) const {
  DSP_DEMAND(keep.size() == static_cast<size_t>(size()), "select: mask has " << keep.size() << " entries for "
                                                                              << size() << " transitions");
  const int n = static_cast<int>(std::count(keep.begin(), keep.end(), uint8_t{1}));
  Dataset out;
  out.inputs.resize(n, input_dim());
  out.actions.resize(n, act_dim());
  out.episodes = episodes;
  int row = 0;
  for (int i = 0; i < size(); ++i) {
    if (!keep[i]) continue;
    out.inputs.row(row) = inputs.row(i);
    out.actions.row(row) = actions.row(i);
    out.perturbed.push_back(perturbed[i]);
    out.from_perturbed.push_back(from_perturbed[i]);
    out.episode.push_back(episode[i]);
    if (!expert_event.empty()) out.expert_event.push_back(expert_event[i]);
    ++row;
  }
  return out;
}

Dataset Dataset::concatenated(const Dataset& other) const {
  if (size() == 0) return other;
  if (other.size() == 0) return *this;
  DSP_DEMAND(other.input_dim() == input_dim() && other.act_dim() == act_dim(),
             "cannot concatenate datasets of different shapes");
  Dataset out;
  out.inputs.resize(size() + other.size(), input_dim());
  out.inputs << inputs, other.inputs;
  out.actions.resize(size() + other.size(), act_dim());
  out.actions << actions, other.actions;
  out.perturbed = perturbed;
  out.perturbed.insert(out.perturbed.end(), other.perturbed.begin(), other.perturbed.end());
  out.from_perturbed = from_perturbed;
  out.from_perturbed.insert(out.from_perturbed.end(), other.from_perturbed.begin(), other.from_perturbed.end());
  out.episode = episode;
  for (int e : other.episode) out.episode.push_back(e + episodes);
  out.episodes = episodes + other.episodes;
  if (!expert_event.empty() || !other.expert_event.empty()) {
    const auto events = [](const Dataset& d) {
      return d.expert_event.empty() ? std::vector<uint8_t>(d.size(), kEventUnknown) : d.expert_event;
    };
    out.expert_event = events(*this);
    const std::vector<uint8_t> more = events(other);
    out.expert_event.insert(out.expert_event.end(), more.begin(), more.end());
  }
  return out;
}

MinMaxNormalizer MinMaxNormalizer::fit(const MatRM& data, double range_floor, double clip) {
  DSP_DEMAND(data.rows() > 0, "cannot fit a normalizer on an empty dataset");
  DSP_DEMAND(range_floor >= 0 && clip >= 0, "normalizer: the range floor and the clip must not be negative");
  MinMaxNormalizer n;
  n.low = data.colwise().minCoeff().transpose();
  n.range = (data.colwise().maxCoeff().transpose() - n.low);
  const float floor = static_cast<float>(range_floor);
  for (int j = 0; j < n.range.size(); ++j) {
    if (floor > 0 && n.range[j] < floor) {
      n.low[j] += 0.5f * (n.range[j] - floor);  // centred: the column's midpoint maps to 0
      n.range[j] = floor;
    } else if (floor == 0 && n.range[j] < 1e-6f) {
      n.range[j] = 1.0f;
    }
  }
  n.clip = static_cast<float>(clip);
  return n;
}

void MinMaxNormalizer::normalize(MatRM& data) const {
  for (int i = 0; i < data.rows(); ++i)
    data.row(i) = (2.0f * (data.row(i) - low.transpose()).array() / range.transpose().array() - 1.0f).matrix();
  if (clip > 0) data = data.cwiseMax(-clip).cwiseMin(clip);
}

void MinMaxNormalizer::unnormalize(MatRM& data) const {
  for (int i = 0; i < data.rows(); ++i)
    data.row(i) = ((data.row(i).array() + 1.0f) * 0.5f * range.transpose().array() + low.transpose().array()).matrix();
}

std::string NormalizationOptions::describe() const {
  std::ostringstream out;
  out << "minmax[-1,1] fitted on the training set; inputs: ";
  if (input_range_floor > 0) out << "range floor " << input_range_floor << " (raw units, centred)";
  else out << "range<1e-6 -> 1";
  if (input_clip > 0) out << ", clipped to +-" << input_clip;
  else out << ", not clipped";
  out << "; actions: range<1e-6 -> 1, not clipped";
  return out.str();
}

NormalizedDataset NormalizedDataset::fit(const Dataset& data, const NormalizationOptions& options) {
  return fit(data, data, options);
}

NormalizedDataset NormalizedDataset::fit(const Dataset& fit_on, const Dataset& data, const NormalizationOptions& options) {
  NormalizedDataset n;
  n.input_norm = MinMaxNormalizer::fit(fit_on.inputs, options.input_range_floor, options.input_clip);
  n.action_norm = MinMaxNormalizer::fit(fit_on.actions);
  n.inputs = n.input_norm.normalized(data.inputs);
  n.actions = n.action_norm.normalized(data.actions);
  n.perturbed = data.perturbed;
  n.from_perturbed = data.from_perturbed;
  return n;
}

}  // namespace dspbench
