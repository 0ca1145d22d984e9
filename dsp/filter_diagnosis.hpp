// What DSP's stage-2 filter does per sample, window by window: the diagnosis that people who
// design data filters read (issue 29). For every scored sample it keeps δ, which set it came
// from and whether it was dropped; for the clean samples that could be dropped it also keeps the
// episode step, what the expert did there (core/dataset.hpp, ExpertEvent) and each action
// dimension's squared error. A window is closed into rows of a long CSV (`step,section,key,value`):
//
//   summary                  n_droppable, n_perturbed, auroc and average_precision of δ as a
//                            detector of the perturbed label (over the droppable samples), the
//                            window's mean γ and what γ reached (gamma_recall, gamma_precision,
//                            gamma_accuracy), and what the best single threshold on δ would reach
//                            (best_f1_*, best_accuracy_*: threshold, recall, precision, accuracy)
//   delta.<set>              n, mean, q05, q25, q50, q75, q95, q99 of δ, for the sets D,
//                            Dtilde_clean and Dtilde_perturbed
//   hist.<set>               counts of log10 δ in bins of 0.25 from −5 to 1 (key: the bin's lower
//                            edge; "-inf" below −5, "1" at 1 and above)
//   clean_scored.<by>,       the droppable clean samples scored, and those dropped, by_step (key:
//   clean_dropped.<by>       the step within the episode), by_event (jaw_change, waypoint_switch
//                            (without a jaw change), neither, unknown) and by_dim (key: the action
//                            dimension; value: its share of the summed squared error, in
//                            normalised units over every dimension, whatever δ weighs)
//
// Online, a window is DSP's filter-log window; offline, the one scoring pass (step 0).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace dspbench::dsp {

// The diagnosis file beside a DSP row (`<row>.diagnosis.csv`, kind "filter_diagnosis").
inline constexpr const char* kDiagnosisSuffix = ".diagnosis.csv";

// One scored sample as the diagnosis sees it.
struct ScoredSample {
  double delta = 0;
  bool droppable = false;
  bool dropped = false;
  bool from_clean_set = false;  // from D (else from D̃)
  bool perturbed = false;       // the ground-truth label
  int step = 0;                 // within its episode
  uint8_t event = 0;            // ExpertEvent bits
  const float* squared_errors = nullptr;  // act_dim values, normalised units, unweighted
};

class FilterDiagnosis {
 public:
  static constexpr const char* kHeader = "step,section,key,value\n";

  // Sized for `act_dim` action dimensions and episodes of `horizon` steps; a diagnosis restored
  // from a snapshot is already sized, and start() leaves it as it is.
  void start(int act_dim, int horizon);

  void add(const ScoredSample& s);
  void add_threshold(double gamma);
  // Appends the window's rows (at training step `step` of stage 2) and starts the next window.
  void close(int step);
  // Every closed window's rows, with the header.
  std::string csv() const { return kHeader + rows_; }
  bool empty() const { return rows_.empty(); }

  template <class Io, class Self>
  static void snapshot_fields(Io& io, Self& d) {
    io(d.act_dim_, d.horizon_, d.rows_, d.d_droppable_, d.delta_[0], d.delta_[1], d.delta_[2], d.dropped_[0],
       d.dropped_[1], d.dropped_[2], d.gamma_sum_, d.gamma_count_, d.scored_by_step_, d.dropped_by_step_,
       d.scored_by_event_, d.dropped_by_event_, d.scored_by_dim_, d.dropped_by_dim_);
  }

 private:
  enum Set { kD = 0, kCleanDt = 1, kPerturbedDt = 2 };
  int act_dim_ = 0, horizon_ = 0;
  std::string rows_;  // closed windows
  bool d_droppable_ = false;  // D's samples can be dropped too (TrainOptions::filter_clean)
  // The window so far: δ per set, and whether each sample was dropped.
  std::vector<float> delta_[3];
  std::vector<uint8_t> dropped_[3];
  double gamma_sum_ = 0;
  long gamma_count_ = 0;
  std::vector<long> scored_by_step_, dropped_by_step_, scored_by_event_, dropped_by_event_;
  std::vector<double> scored_by_dim_, dropped_by_dim_;

  void reset_window();
};

// Area under the ROC curve of `score` as a detector of `positive` (ties count one half), and
// average precision (the mean over positives of the precision at their rank by descending score;
// tied scores share the precision at the end of their tie). NaN when either class is empty.
double auroc(const std::vector<float>& score, const std::vector<uint8_t>& positive);
double average_precision(const std::vector<float>& score, const std::vector<uint8_t>& positive);

}  // namespace dspbench::dsp
