// The filter logs of a results directory's DSP cells (CellStore::filter_log_path), for the
// recall and accuracy figures.
#include "report/page.hpp"

// Synchronous reads: our CSVs are small, and a reader thread per file costs more than it saves.
#define CSV_IO_NO_THREAD
#include "core/csv_reader.hpp"

#include <cmath>
#include <string>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"

namespace dspbench::report {

FilterLogs read_filter_logs(const CellStore& cells, const std::vector<ResultRecord>& results) {
  FilterLogs out;
  for (const auto& r : results) {
    if (!r.filtered() || r.config_hash.empty()) continue;
    const std::string path = cells.filter_log_path(r.config_hash);
    if (!file_exists(path)) {
      // A finished DSP run that could drop samples always logs its filter: a lost log would
      // silently drop it from the figures. (A clean-only cell has nothing to filter and no log.)
      DSP_DEMAND(r.status != "ok" || (r.perturbed == 0 && !r.filter_clean),
                 "filter log '" << path << "' of finished result " << r.config_hash
                                << " is missing; rerun dspbench sweep to recompute the cell");
      continue;
    }
    out[r.config_hash] = parse_filter_log(file_format::read_sealed(path, "filter_log"), path);
  }
  return out;
}

std::vector<FilterPoint> parse_filter_log(const std::string& body, const std::string& path) {
  std::vector<FilterPoint> log;
  try {
    io::CSVReader<3, io::trim_chars<' '>> in(path.c_str(), body.data(), body.data() + body.size());
    in.read_header(io::ignore_extra_column, "step", "recall", "accuracy");
    std::string step, recall, accuracy;
    while (in.read_row(step, recall, accuracy)) {
      FilterPoint p;
      p.step = std::stod(step);
      p.recall = recall.empty() ? NAN : std::stod(recall);
      p.accuracy = accuracy.empty() ? NAN : std::stod(accuracy);
      log.push_back(p);
    }
  } catch (const io::error::base& e) {
    DSP_FAIL("cannot read filter log '" << path << "': " << e.what());
  } catch (const std::logic_error&) {  // std::stod: not a number, or out of range
    DSP_FAIL("cannot read filter log '" << path << "': a value is not a number");
  }
  return log;
}

}  // namespace dspbench::report
