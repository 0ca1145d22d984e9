#include "report/results_table.hpp"

#include <libfccp/csv.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "report/stats.hpp"

namespace dspbench::report {

namespace {
std::string two_digits(double x) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(2);
  out << x;
  return out.str();
}
}  // namespace

std::vector<ResultRecord> read_results(const std::string& path) {
  DSP_DEMAND(file_exists(path), "cannot read results '" << path << "': no such file");
  std::vector<ResultRecord> out;
  try {
    io::CSVReader<10, io::trim_chars<' '>, io::double_quote_escape<',', '"'>> in(path);
    in.read_header(io::ignore_extra_column, "task", "method", "clean", "perturbed", "noise", "threshold", "mode",
                   "seed", "success_rate", "status");
    ResultRecord r;
    std::string seed;
    while (in.read_row(r.task, r.method, r.clean, r.perturbed, r.noise, r.threshold, r.mode, seed, r.success_rate,
                       r.status)) {
      r.seed = std::stoull(seed);
      DSP_DEMAND(std::isfinite(r.success_rate) && r.success_rate >= 0 && r.success_rate <= 1,
                 path << ":" << in.get_file_line() << ": success_rate " << r.success_rate << " is not in [0, 1]");
      if (r.status != "ok") r.success_rate = 0.0;  // failed runs count as 0, never dropped
      out.push_back(r);
    }
  } catch (const io::error::base& e) {
    DSP_DEMAND(false, "cannot read results '" << path << "': " << e.what());
  } catch (const std::invalid_argument&) {
    DSP_DEMAND(false, "cannot read results '" << path << "': a seed is not an integer");
  }
  return out;
}

std::string reported_key(const std::string& table, const std::string& row, const std::string& column) {
  return table + "|" + row + "|" + column;
}

std::map<std::string, PaperValue> read_reported(const std::string& path) {
  DSP_DEMAND(file_exists(path), "cannot read the paper's numbers '" << path << "': no such file");
  std::map<std::string, PaperValue> out;
  try {
    io::CSVReader<5, io::trim_chars<' '>, io::double_quote_escape<',', '"'>> in(path);
    in.read_header(io::ignore_no_column, "table", "row", "column", "value", "ci");
    std::string table, row, column, value, ci;
    while (in.read_row(table, row, column, value, ci)) out[reported_key(table, row, column)] = {value, ci};
  } catch (const io::error::base& e) {
    DSP_DEMAND(false, "cannot read the paper's numbers '" << path << "': " << e.what());
  }
  return out;
}

std::vector<AggregatedCell> aggregate_table(const TableSpec& spec, const std::vector<ResultRecord>& results,
                                            const std::map<std::string, PaperValue>& reported, uint64_t seed,
                                            int reps) {
  std::vector<AggregatedCell> out;
  Rng rng(seed);
  for (const auto& cell : spec.cells) {
    AggregatedCell a;
    a.cell = cell;
    std::vector<double> scores;
    for (const auto& r : results)
      if (r.task == cell.task && r.method == cell.method && r.clean == cell.clean && r.perturbed == cell.perturbed &&
          r.noise == cell.noise && (r.method != "dsp" || (r.threshold == "mean" && r.mode == "online")))
        scores.push_back(r.success_rate);
    a.runs = static_cast<int>(scores.size());
    if (!scores.empty()) {
      const ScoreMatrix matrix = ScoreMatrix::from_task_columns({scores}, {cell.task});
      Rng cell_rng = rng.child(cell.setting + "/" + cell.method_label);
      const IntervalEstimate ci = bootstrap_ci(matrix, [](const ScoreMatrix& m) { return iqm(m); }, cell_rng, reps);
      a.iqm = ci.point;
      a.ci_low = ci.low;
      a.ci_high = ci.high;
    }
    if (!cell.paper_key.empty()) {
      const auto it = reported.find(cell.paper_key);
      if (it != reported.end() && it->second.value != "--") {
        a.has_paper = true;
        a.paper = std::stod(it->second.value);
        a.paper_ci = it->second.ci;
      }
    }
    out.push_back(a);
  }
  return out;
}

std::string table_csv(const std::vector<AggregatedCell>& cells) {
  std::ostringstream out;
  out << "setting,method,task,iqm,ci_low,ci_high,n_runs,paper,paper_ci,difference,paper_note\n";
  for (const auto& a : cells) {
    out << '"' << a.cell.setting << "\"," << a.cell.method_label << "," << a.cell.task << ",";
    if (a.runs) out << a.iqm << "," << a.ci_low << "," << a.ci_high;
    else out << ",,";
    out << "," << a.runs << ",";
    if (a.has_paper) out << a.paper << "," << a.paper_ci << "," << (a.runs ? std::to_string(a.iqm - a.paper) : "");
    else out << ",,";
    out << ",\"" << a.cell.paper_note << "\"\n";
  }
  return out.str();
}

std::string table_latex(const TableSpec& spec, const std::vector<AggregatedCell>& cells, const std::string& profile) {
  // Columns: one per method label, in first-seen order; rows: settings, in first-seen order.
  std::vector<std::string> methods, settings;
  for (const auto& a : cells) {
    if (std::find(methods.begin(), methods.end(), a.cell.method_label) == methods.end()) methods.push_back(a.cell.method_label);
    if (std::find(settings.begin(), settings.end(), a.cell.setting) == settings.end()) settings.push_back(a.cell.setting);
  }
  std::ostringstream out;
  out << "% generated by dspbench; profile " << profile << "\n";
  out << "\\begin{table}[t]\n\\centering\n\\caption{" << spec.caption << "}\n";
  out << "\\begin{tabular}{l" << std::string(methods.size(), 'c') << "}\n\\toprule\n";
  out << "Setting";
  for (const auto& m : methods) out << " & " << m;
  out << " \\\\\n\\midrule\n";
  for (const auto& s : settings) {
    double best = -1;
    for (const auto& a : cells)
      if (a.cell.setting == s && a.runs) best = std::max(best, a.iqm);
    out << s;
    for (const auto& m : methods) {
      out << " & ";
      for (const auto& a : cells) {
        if (a.cell.setting != s || a.cell.method_label != m) continue;
        if (!a.runs) {
          out << "--";
        } else {
          const std::string value = two_digits(a.iqm);
          out << (a.iqm == best ? "\\textbf{" + value + "}" : value) << "\\,{\\scriptsize[" << two_digits(a.ci_low)
              << ", " << two_digits(a.ci_high) << "]}";
        }
        out << " {\\scriptsize(paper " << (a.has_paper ? two_digits(a.paper) : std::string("--")) << ")}";
      }
    }
    out << " \\\\\n";
  }
  out << "\\bottomrule\n\\end{tabular}\n\\end{table}\n";
  return out.str();
}

TableSpec needle_reach_table() {
  TableSpec t;
  t.name = "needle_reach";
  t.caption =
      "NeedleReach success rate: IQM over seeds with a stratified-bootstrap 95\\% percentile CI in brackets "
      "(rliable's definitions); the paper's value in parentheses. Perturbed is the diffusion policy on the "
      "unfiltered mix; DSP uses the online $\\hat\\mu$ filter.";
  const std::string clean100 = "N=100 clean";
  const std::string gauss = "(25,25) Gaussian";
  t.cells = {
      {clean100, "BC", "NeedleReach", "bc", "none", 100, 0, reported_key("baselines", "NeedleReach", "BC"), ""},
      {clean100, "Perturbed", "NeedleReach", "dp", "none", 100, 0, "", "the paper has no DP column on clean data"},
      {clean100, "DSP", "NeedleReach", "dsp", "none", 100, 0, reported_key("baselines", "NeedleReach", "DSP"), ""},
      {gauss, "BC", "NeedleReach", "bc", "gaussian", 25, 25, "", "the paper reports no BC on mixed data"},
      {gauss, "Perturbed", "NeedleReach", "dp", "gaussian", 25, 25,
       reported_key("noise_types", "NeedleReach", "Gaussian/Perturbed"),
       "filter_modes and mixes print 0.10 for the same setting"},
      {gauss, "DSP", "NeedleReach", "dsp", "gaussian", 25, 25, reported_key("noise_types", "NeedleReach", "Gaussian/DSP"),
       "mixes prints 0.99"},
  };
  return t;
}

}  // namespace dspbench::report
