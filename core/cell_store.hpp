// A results directory's cell cache, in one place: every cell × seed is results/cells/<key>.csv
// (one result row), with <key>.filter.csv (a DSP cell's filter log) and <key>.curve.csv (success
// along training) beside it, and <key>.resume while the cell is being trained (a snapshot at its
// last checkpoint, core/snapshot.hpp, from which a killed cell continues; removed once the row
// is written). The sweep writes through this layout and the report reads through it, so neither
// spells out the other's paths.
#pragma once

#include <string>

namespace dspbench {

class CellStore {
 public:
  // The suffixes after <key>: the only place they are spelt.
  static constexpr const char* kRowSuffix = ".csv";
  static constexpr const char* kFilterLogSuffix = ".filter.csv";
  static constexpr const char* kCurveSuffix = ".curve.csv";
  static constexpr const char* kResumeSuffix = ".resume";

  explicit CellStore(const std::string& results_dir) : dir_(results_dir + "/cells") {}

  const std::string& dir() const { return dir_; }
  std::string row_path(const std::string& key) const { return dir_ + "/" + key + kRowSuffix; }
  std::string filter_log_path(const std::string& key) const { return dir_ + "/" + key + kFilterLogSuffix; }
  std::string curve_path(const std::string& key) const { return dir_ + "/" + key + kCurveSuffix; }
  std::string resume_path(const std::string& key) const { return dir_ + "/" + key + kResumeSuffix; }
  // A method's own file beside the row (MethodLog::suffix, e.g. ".diagnosis.csv").
  std::string log_path(const std::string& key, const std::string& suffix) const { return dir_ + "/" + key + suffix; }

 private:
  std::string dir_;
};

}  // namespace dspbench
