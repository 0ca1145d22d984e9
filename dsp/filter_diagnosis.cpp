#include "dsp/filter_diagnosis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "core/dataset.hpp"
#include "core/error.hpp"
#include "core/number_text.hpp"

namespace dspbench::dsp {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* const kSetNames[3] = {"D", "Dtilde_clean", "Dtilde_perturbed"};
const char* const kEventNames[4] = {"jaw_change", "waypoint_switch", "neither", "unknown"};
// log10 δ histogram: bins of 0.25 from −5 to 1, plus one below and one at or above.
constexpr double kHistLow = -5.0, kHistHigh = 1.0, kHistWidth = 0.25;
constexpr int kHistBins = static_cast<int>((kHistHigh - kHistLow) / kHistWidth);

int event_class(uint8_t event) {
  if (event & kEventUnknown) return 3;
  if (event & kJawChange) return 0;
  if (event & kWaypointSwitch) return 1;
  return 2;
}

// Six significant digits: a diagnosis is read, not re-computed from.
std::string number(double x) {
  if (std::isnan(x)) return "";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", x);
  return buffer;
}

// Ascending order of `score` (stable, so ties keep input order).
std::vector<size_t> ascending(const std::vector<float>& score) {
  std::vector<size_t> order(score.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return score[a] < score[b]; });
  return order;
}

double quantile(const std::vector<float>& sorted, double q) {
  if (sorted.empty()) return kNaN;
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

// What dropping every sample with δ > cut reaches, for the best cut by F1 and by accuracy.
struct Cut {
  double threshold = kNaN, recall = kNaN, precision = kNaN, accuracy = kNaN, f1 = -1;
};
void best_cuts(const std::vector<float>& score, const std::vector<uint8_t>& positive, Cut& by_f1, Cut& by_accuracy) {
  const std::vector<size_t> order = ascending(score);
  const double n = static_cast<double>(score.size());
  const double p = static_cast<double>(std::count(positive.begin(), positive.end(), uint8_t{1}));
  if (n == 0 || p == 0) return;
  // Walk from the top: after the samples above `cut` are dropped, tp of them are positive.
  double tp = 0, dropped = 0;
  by_accuracy.accuracy = (n - p) / n;  // nothing dropped
  by_accuracy.threshold = score[order.back()];
  by_accuracy.recall = 0;
  for (size_t k = order.size(); k-- > 0;) {
    tp += positive[order[k]];
    dropped += 1;
    if (k > 0 && score[order[k - 1]] == score[order[k]]) continue;  // a cut lies between distinct values
    const double cut = k > 0 ? score[order[k - 1]] : -std::numeric_limits<double>::infinity();
    const double recall = tp / p, precision = tp / dropped;
    const double accuracy = (tp + (n - p - (dropped - tp))) / n;
    const double f1 = 2 * recall * precision / (recall + precision);
    if (f1 > by_f1.f1) by_f1 = {cut, recall, precision, accuracy, f1};
    if (accuracy > by_accuracy.accuracy) by_accuracy = {cut, recall, precision, accuracy, f1};
  }
}

}  // namespace

double auroc(const std::vector<float>& score, const std::vector<uint8_t>& positive) {
  DSP_ASSERT(score.size() == positive.size(), "auroc: " << score.size() << " scores, " << positive.size() << " labels");
  const std::vector<size_t> order = ascending(score);
  double positives = 0, rank_sum = 0;
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j < order.size() && score[order[j]] == score[order[i]]) ++j;
    const double mid_rank = 0.5 * static_cast<double>(i + 1 + j);  // mean of ranks i+1 .. j
    for (size_t k = i; k < j; ++k)
      if (positive[order[k]]) {
        positives += 1;
        rank_sum += mid_rank;
      }
    i = j;
  }
  const double negatives = static_cast<double>(score.size()) - positives;
  if (positives == 0 || negatives == 0) return kNaN;
  return (rank_sum - positives * (positives + 1) / 2) / (positives * negatives);
}

double average_precision(const std::vector<float>& score, const std::vector<uint8_t>& positive) {
  DSP_ASSERT(score.size() == positive.size(), "average_precision: sizes differ");
  const std::vector<size_t> order = ascending(score);
  const double total = static_cast<double>(std::count(positive.begin(), positive.end(), uint8_t{1}));
  if (total == 0 || total == static_cast<double>(score.size())) return kNaN;
  double tp = 0, seen = 0, sum = 0;
  for (size_t k = order.size(); k > 0;) {
    // One tie group, from the top.
    size_t j = k;
    double group_tp = 0;
    while (j > 0 && score[order[j - 1]] == score[order[k - 1]]) group_tp += positive[order[--j]];
    seen += static_cast<double>(k - j);
    tp += group_tp;
    sum += group_tp * (tp / seen);
    k = j;
  }
  return sum / total;
}

void FilterDiagnosis::start(int act_dim, int horizon) {
  DSP_ASSERT(act_dim > 0 && horizon > 0, "FilterDiagnosis::start(" << act_dim << ", " << horizon << ")");
  if (act_dim_ > 0) return;
  act_dim_ = act_dim;
  horizon_ = horizon;
  reset_window();
}

void FilterDiagnosis::reset_window() {
  for (int s = 0; s < 3; ++s) {
    delta_[s].clear();
    dropped_[s].clear();
  }
  gamma_sum_ = 0;
  gamma_count_ = 0;
  scored_by_step_.assign(horizon_, 0);
  dropped_by_step_.assign(horizon_, 0);
  scored_by_event_.assign(4, 0);
  dropped_by_event_.assign(4, 0);
  scored_by_dim_.assign(act_dim_, 0.0);
  dropped_by_dim_.assign(act_dim_, 0.0);
}

void FilterDiagnosis::add(const ScoredSample& s) {
  const Set set = s.from_clean_set ? kD : (s.perturbed ? kPerturbedDt : kCleanDt);
  delta_[set].push_back(static_cast<float>(s.delta));
  dropped_[set].push_back(s.dropped ? 1 : 0);
  if (s.from_clean_set) d_droppable_ = s.droppable;
  if (!s.droppable || s.perturbed) return;
  // A clean sample the filter could drop: where it is, what the expert did, which dimensions err.
  const int step = std::clamp(s.step, 0, horizon_ - 1);
  const int event = event_class(s.event);
  scored_by_step_[step] += 1;
  scored_by_event_[event] += 1;
  for (int j = 0; j < act_dim_; ++j) scored_by_dim_[j] += s.squared_errors[j];
  if (!s.dropped) return;
  dropped_by_step_[step] += 1;
  dropped_by_event_[event] += 1;
  for (int j = 0; j < act_dim_; ++j) dropped_by_dim_[j] += s.squared_errors[j];
}

void FilterDiagnosis::add_threshold(double gamma) {
  gamma_sum_ += gamma;
  ++gamma_count_;
}

void FilterDiagnosis::close(int step) {
  const std::string at = std::to_string(step) + ",";
  auto row = [&](const std::string& section, const std::string& key, const std::string& value) {
    rows_ += at + section + "," + key + "," + value + "\n";
  };
  // The droppable samples, scored with δ and labelled perturbed or not.
  std::vector<float> score;
  std::vector<uint8_t> positive, dropped;
  for (int set = 0; set < 3; ++set) {
    if (set == kD && !d_droppable_) continue;
    score.insert(score.end(), delta_[set].begin(), delta_[set].end());
    positive.insert(positive.end(), delta_[set].size(), set == kPerturbedDt ? 1 : 0);
    dropped.insert(dropped.end(), dropped_[set].begin(), dropped_[set].end());
  }
  double tp = 0, fp = 0;
  for (size_t i = 0; i < score.size(); ++i) {
    tp += dropped[i] && positive[i];
    fp += dropped[i] && !positive[i];
  }
  const double n = static_cast<double>(score.size());
  const double p = static_cast<double>(delta_[kPerturbedDt].size());
  Cut by_f1, by_accuracy;
  best_cuts(score, positive, by_f1, by_accuracy);
  row("summary", "n_droppable", number(n));
  row("summary", "n_perturbed", number(p));
  row("summary", "auroc", number(auroc(score, positive)));
  row("summary", "average_precision", number(average_precision(score, positive)));
  row("summary", "gamma_mean", number(gamma_count_ ? gamma_sum_ / static_cast<double>(gamma_count_) : kNaN));
  row("summary", "gamma_recall", number(p > 0 ? tp / p : kNaN));
  row("summary", "gamma_precision", number(tp + fp > 0 ? tp / (tp + fp) : kNaN));
  row("summary", "gamma_accuracy", number(n > 0 ? (tp + (n - p - fp)) / n : kNaN));
  for (const auto& [name, cut] : {std::pair<const char*, const Cut&>{"best_f1", by_f1}, {"best_accuracy", by_accuracy}}) {
    const std::string prefix = name;
    row("summary", prefix + "_threshold", number(cut.threshold));
    row("summary", prefix + "_recall", number(cut.recall));
    row("summary", prefix + "_precision", number(cut.precision));
    row("summary", prefix + "_accuracy", number(cut.accuracy));
  }
  for (int set = 0; set < 3; ++set) {
    std::vector<float> sorted = delta_[set];
    std::sort(sorted.begin(), sorted.end());
    const std::string section = std::string("delta.") + kSetNames[set];
    double sum = 0;
    for (float d : sorted) sum += d;
    row(section, "n", number(static_cast<double>(sorted.size())));
    row(section, "mean", number(sorted.empty() ? kNaN : sum / static_cast<double>(sorted.size())));
    for (const auto& [key, q] : {std::pair<const char*, double>{"q05", 0.05}, {"q25", 0.25}, {"q50", 0.5},
                                 {"q75", 0.75}, {"q95", 0.95}, {"q99", 0.99}})
      row(section, key, number(quantile(sorted, q)));
    std::vector<long> bins(kHistBins + 2, 0);
    for (float d : sorted) {
      const double l = d > 0 ? std::log10(static_cast<double>(d)) : -std::numeric_limits<double>::infinity();
      const int b = l < kHistLow ? 0 : (l >= kHistHigh ? kHistBins + 1 : 1 + static_cast<int>((l - kHistLow) / kHistWidth));
      bins[std::min(b, kHistBins + 1)] += 1;
    }
    const std::string hist = std::string("hist.") + kSetNames[set];
    row(hist, "-inf", std::to_string(bins[0]));
    for (int b = 0; b < kHistBins; ++b) row(hist, text::shortest(kHistLow + b * kHistWidth), std::to_string(bins[b + 1]));
    row(hist, text::shortest(kHistHigh), std::to_string(bins[kHistBins + 1]));
  }
  const auto by = [&](const char* which, const std::vector<long>& by_step, const std::vector<long>& by_event,
                      const std::vector<double>& by_dim) {
    const std::string base = std::string("clean_") + which;
    for (int t = 0; t < horizon_; ++t) row(base + ".by_step", std::to_string(t), std::to_string(by_step[t]));
    for (int e = 0; e < 4; ++e) row(base + ".by_event", kEventNames[e], std::to_string(by_event[e]));
    double total = 0;
    for (double v : by_dim) total += v;
    for (int j = 0; j < act_dim_; ++j) row(base + ".by_dim", std::to_string(j), number(total > 0 ? by_dim[j] / total : kNaN));
  };
  by("scored", scored_by_step_, scored_by_event_, scored_by_dim_);
  by("dropped", dropped_by_step_, dropped_by_event_, dropped_by_dim_);
  reset_window();
}

}  // namespace dspbench::dsp
