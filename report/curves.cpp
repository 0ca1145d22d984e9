#include "report/curves.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"
#include "core/flat_rule.hpp"
#include "core/number_text.hpp"
#include "report/gnuplot_text.hpp"

namespace dspbench::report {

namespace {
using text::two_digits;  // means of success rates: never below zero, so never "-0.00"

std::string setting_of(const ResultRecord& r) {
  if (r.perturbed == 0) return std::to_string(r.clean) + " clean";
  return "(" + std::to_string(r.clean) + "," + std::to_string(r.perturbed) + ") " + r.noise;
}
}  // namespace

std::vector<std::pair<int, double>> CurveSeries::means() const {
  std::vector<std::pair<int, double>> out;
  for (const auto& [step, values] : by_step) {
    double sum = 0;
    for (double v : values) sum += v;
    out.emplace_back(step, values.empty() ? 0.0 : sum / double(values.size()));
  }
  return out;
}

bool CurveSeries::flat(double tolerance) const {
  const auto m = means();
  if (m.size() < kMinCheckpoints) return false;
  std::vector<double> values;
  for (const auto& [step, mean] : m) values.push_back(mean);
  return last_values_within(values, tolerance);
}

std::string CurveSeries::describe_tail() const {
  const auto m = means();
  std::string out = task + " " + setting + " " + method + ":";
  const size_t first = m.size() > 3 ? m.size() - 3 : 0;
  for (size_t i = first; i < m.size(); ++i) out += " " + two_digits(m[i].second);
  if (!m.empty()) out += " at steps " + std::to_string(m[first].first) + "-" + std::to_string(m.back().first);
  return out + " (" + std::to_string(runs) + (runs == 1 ? " seed)" : " seeds)");
}

std::vector<std::pair<int, double>> parse_curve(const std::string& body, const std::string& path) {
  std::istringstream in(body);
  std::string line;
  DSP_DEMAND(std::getline(in, line) && line.rfind("step,episodes,successes,success_rate", 0) == 0,
             "curve '" << path << "': line 2: expected the header 'step,episodes,successes,success_rate,...'");
  std::vector<std::pair<int, double>> out;
  for (int number = 3; std::getline(in, line); ++number) {
    int step = 0, episodes = 0, successes = 0;
    double rate = 0;
    char tail = 0;
    const int fields = std::sscanf(line.c_str(), "%d,%d,%d,%lf%c", &step, &episodes, &successes, &rate, &tail);
    DSP_DEMAND(fields == 5 && tail == ',' && step > 0 && rate >= 0 && rate <= 1 && (out.empty() || step > out.back().first),
               "curve '" << path << "': line " << number << ": expected increasing step, episodes, successes and a success "
                         "rate in [0, 1], got '" << line << "'");
    out.emplace_back(step, rate);
  }
  return out;
}

std::vector<CurveSeries> read_curves(const CellStore& cells, const std::vector<ResultRecord>& results) {
  std::map<std::string, CurveSeries> series;
  std::vector<std::string> order;
  for (const auto& r : results) {
    if (r.status != "ok" || r.config_hash.empty()) continue;
    const std::string path = cells.curve_path(r.config_hash);
    if (!file_exists(path)) continue;
    const auto points = parse_curve(file_format::read_sealed(path, "curve"), path);
    const std::string key = r.task + "|" + setting_of(r) + "|" + r.method + "|" + r.threshold + "|" + r.mode +
                            (r.filter_clean ? "|clean-too" : "");
    if (!series.count(key)) {
      order.push_back(key);
      CurveSeries& s = series[key];
      s.task = r.task;
      s.setting = setting_of(r);
      s.method = r.method + (r.filtered() && r.threshold != "mean" ? " " + r.threshold : "") +
                 (r.mode == "offline" ? " offline" : "") + (r.filter_clean ? " clean-too" : "");
    }
    CurveSeries& s = series[key];
    ++s.runs;
    for (const auto& [step, rate] : points) s.by_step[step].push_back(rate);
  }
  std::vector<CurveSeries> out;
  for (const auto& key : order) out.push_back(series[key]);
  return out;
}

CurveFigureText curve_figure_text(const std::vector<CurveSeries>& curves, const std::string& task,
                                  const std::string& data_file) {
  CurveFigureText out;
  std::ostringstream data;
  for (const auto& s : curves) {
    if (s.task != task) continue;
    data << "# " << s.setting << " " << s.method << ": step mean min max over " << s.runs << " seeds\n";
    for (const auto& [step, values] : s.by_step) {
      double sum = 0;
      for (double v : values) sum += v;
      data << step << " " << sum / double(values.size()) << " " << *std::min_element(values.begin(), values.end()) << " "
           << *std::max_element(values.begin(), values.end()) << "\n";
    }
    data << "\n\n";
    const std::string title = s.setting + " " + s.method + (s.flat(kFlatTolerance) ? "" : " (not flat)");
    out.plot += std::string(out.plot.empty() ? "plot " : ", ") + gnuplot_file(data_file) + " index " + std::to_string(out.series) +
                " using 1:2:3:4 with yerrorlines lw 2 title " + gnuplot_string(title);
    ++out.series;
  }
  out.data = data.str();
  return out;
}

std::map<std::string, double> best_checkpoints(const CellStore& cells, const std::vector<ResultRecord>& results) {
  std::map<std::string, double> out;
  for (const auto& r : results) {
    if (r.status != "ok" || r.config_hash.empty()) continue;
    const std::string path = cells.curve_path(r.config_hash);
    if (!file_exists(path)) continue;
    double best = r.success_rate;
    for (const auto& point : parse_curve(file_format::read_sealed(path, "curve"), path)) best = std::max(best, point.second);
    out[r.config_hash] = best;
  }
  return out;
}

}  // namespace dspbench::report
