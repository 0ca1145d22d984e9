// Success along training (profiles with eval_every): the curves of a results directory, one
// series per task × setting × method over its seeds, and whether each has stopped changing.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/cell_store.hpp"
#include "report/results_table.hpp"

namespace dspbench::report {

struct CurveSeries {
  std::string task, setting, method;           // setting: "100 clean" or "(25,25) gaussian"
  std::map<int, std::vector<double>> by_step;  // the seeds' success rates at each checkpoint
  int runs = 0;
  // (step, mean over seeds) in step order.
  std::vector<std::pair<int, double>> means() const;
  // The last three checkpoints' means lie within `tolerance` of each other (the rule of
  // Profile::curve_stop_flat, on the mean over seeds), on a curve of at least kMinCheckpoints:
  // three early checkpoints can look flat while the curve still has far to rise.
  bool flat(double tolerance) const;
  // "NeedlePick (25,25) gaussian dsp: 0.58 0.56 0.60 at steps 16000-20000"
  std::string describe_tail() const;
};

// The tolerance of the page's convergence verdicts: 0.1 is 5 of 50 evaluation episodes.
constexpr double kFlatTolerance = 0.1;
constexpr size_t kMinCheckpoints = 5;

// Reads cells.curve_path(config_hash) of every ok row that has one. A present but unreadable
// curve is an Error naming the file and line.
std::vector<CurveSeries> read_curves(const CellStore& cells, const std::vector<ResultRecord>& results);
// One curve file's body (after its header line); `path` names it in errors. Pairs of (step, success rate).
std::vector<std::pair<int, double>> parse_curve(const std::string& body, const std::string& path);

// A task's figure: gnuplot data (one block per setting × method: step, mean, min, max) and the
// plot command reading it from `data_file`.
struct CurveFigureText {
  std::string data, plot;
  int series = 0;
};
CurveFigureText curve_figure_text(const std::vector<CurveSeries>& curves, const std::string& task,
                                  const std::string& data_file);

// config_hash → the run's best checkpoint: the highest success rate on its curve, the row's final
// value included (the last checkpoint is the final policy), for every ok row with a curve. What
// "best checkpoint" reporting (DEX's loader default) would print: biased upward, a max over
// checkpoints evaluated on the same scenes. Errors as read_curves.
std::map<std::string, double> best_checkpoints(const CellStore& cells, const std::vector<ResultRecord>& results);

}  // namespace dspbench::report
