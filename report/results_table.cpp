#include "report/results_table.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/data_dir.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"
#include "core/number_text.hpp"
#include "core/rng.hpp"
#include "report/stats.hpp"

namespace dspbench::report {

namespace {
using text::two_digits;
std::string signed_two(double x) {
  const std::string s = two_digits(x);
  return (s[0] == '-' || s == "0.00") ? s : "+" + s;
}
// LaTeX caption text → plain text for HTML.
std::string strip_latex(std::string s) {
  const std::pair<const char*, const char*> repl[] = {
      {"\\%", "%"},          {"$\\hat\\mu$", "μ̂"},     {"$\\hat\\mu-\\hat\\sigma$", "μ̂−σ̂"}, {"$\\pm$", "±"},
      {"$\\Delta$", "Δ"},     {"\\textbf", ""},         {"\\texttt", ""},                  {"$\\times$", "×"},
      {"$-$", "−"},            {"``", "“"},                {"''", "”"},                        {"\\_", "_"},
      {"\\tilde N", "Ñ"},     {"\\,", " "}};
  for (const auto& [from, to] : repl)
    for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p)) {
      s.replace(p, std::string(from).size(), to);
      p += std::string(to).size();
    }
  std::string out;
  for (char c : s)
    if (c != '{' && c != '}' && c != '$') out += c;
  return out;
}
bool partial(const AggregatedCell& a) { return a.tasks_expected > 1 && a.n_tasks < a.tasks_expected; }
template <class T>
void push_unique(std::vector<T>& v, const T& x) {
  if (std::find(v.begin(), v.end(), x) == v.end()) v.push_back(x);
}
}  // namespace

bool cell_matches(const TableCell& cell, const ResultRecord& r, const std::string& task) {
  return r.task == task && r.method == cell.method && r.clean == cell.clean && r.perturbed == cell.perturbed &&
         r.noise == cell.noise_of(task) &&
         (!r.filtered() ||
          (r.threshold == cell.threshold && r.mode == cell.mode && r.filter_clean == cell.filter_clean));
}

std::vector<std::string> filter_collapses(const std::vector<ResultRecord>& results) {
  struct Sums {
    int runs = 0, kept_n = 0, perturbed_n = 0, gamma_n = 0;
    double kept = 0, perturbed = 0, gamma = 0;
  };
  std::map<std::string, Sums> by_setting;
  for (const auto& r : results) {
    if (!r.filtered() || !std::isfinite(r.stage2_kept_fraction)) continue;
    Sums& s = by_setting[r.task + ", " + r.noise + " (" + std::to_string(r.clean) + "," + std::to_string(r.perturbed) +
                         "), " + r.threshold + ", " + r.mode + (r.filter_clean ? ", D filtered too" : "")];
    ++s.runs;
    s.kept += r.stage2_kept_fraction, ++s.kept_n;
    if (std::isfinite(r.stage2_perturbed_kept_fraction)) s.perturbed += r.stage2_perturbed_kept_fraction, ++s.perturbed_n;
    if (std::isfinite(r.stage2_threshold)) s.gamma += r.stage2_threshold, ++s.gamma_n;
  }
  std::vector<std::string> out;
  for (const auto& [setting, s] : by_setting) {
    const double kept = s.kept / s.kept_n, perturbed = s.perturbed_n ? s.perturbed / s.perturbed_n : NAN;
    const std::string mark = stage2_mark(kept, perturbed);
    if (mark.empty()) continue;
    std::ostringstream line;
    line.setf(std::ios::fixed);
    line.precision(2);
    line << "DSP " << setting << ": " << mark << " — over " << s.runs << " run" << (s.runs > 1 ? "s" : "")
         << " stage 2 kept " << 100 * kept << " % of its samples";
    if (s.perturbed_n) line << " and " << 100 * perturbed << " % of D̃'s";
    line.precision(4);
    if (s.gamma_n) line << "; mean γ " << s.gamma / s.gamma_n;
    line << ".";
    out.push_back(line.str());
  }
  return out;
}

std::string stage2_mark(double kept, double perturbed_kept) {
  if (kept < kStage2NoDataBelow) return "stage 2 saw no data";
  if (perturbed_kept < kStage2NoDataBelow) return "the filter kept no perturbed data (DSP trained on D alone)";
  return "";
}

TableContext context_from_results(const std::string& profile, const std::vector<ResultRecord>& results) {
  TableContext c;
  c.profile = profile;
  std::set<uint64_t> seeds;
  for (const auto& r : results) {
    seeds.insert(r.seed);
    c.eval_episodes = std::max(c.eval_episodes, r.eval_episodes);
  }
  c.seeds.assign(seeds.begin(), seeds.end());
  return c;
}

std::string aggregation_identity(const TableCell& cell, const std::vector<std::string>& tasks) {
  std::string id = cell.method + "|" + cell.noise + "|" + std::to_string(cell.clean) + "|" + std::to_string(cell.perturbed);
  if (cell.method == "dsp") id += "|" + cell.threshold + "|" + cell.mode + (cell.filter_clean ? "|filter_clean" : "");
  for (const auto& t : tasks) id += "|" + t + (cell.noise_of(t) != cell.noise ? "/" + cell.noise_of(t) : "");
  return id;
}

std::vector<AggregatedCell> aggregate_table(const TableSpec& spec, const std::vector<ResultRecord>& results,
                                            const std::map<std::string, PaperValue>& reported, uint64_t seed,
                                            int reps, const std::map<std::string, double>& best_checkpoints) {
  std::vector<AggregatedCell> out;
  Rng rng(seed);
  for (const auto& cell : spec.cells) {
    AggregatedCell a;
    a.cell = cell;
    const std::vector<std::string> tasks = cell.tasks.empty() ? std::vector<std::string>{cell.task} : cell.tasks;
    a.tasks_expected = static_cast<int>(tasks.size());
    // seed → score per task; an aggregate uses the seeds every task with runs has in common.
    std::vector<std::string> names;
    std::vector<std::map<uint64_t, double>> per_task;
    std::vector<std::set<uint64_t>> failed_per_task;
    std::vector<std::map<uint64_t, double>> best_per_task;  // NaN: an ok run without a curve
    bool any_curve = false;
    double kept_sum = 0, perturbed_kept_sum = 0, gamma_sum = 0;
    int kept_n = 0, perturbed_kept_n = 0, gamma_n = 0;
    for (const auto& task : tasks) {
      std::map<uint64_t, double> by_seed, best_by_seed;
      std::set<uint64_t> failed;
      // In seed order, not the file's: results.csv is in key order, and the key holds the code
      // version, so the file's order would make the sums' last digits depend on the commit.
      std::vector<const ResultRecord*> matching;
      for (const auto& r : results)
        if (cell_matches(cell, r, task)) matching.push_back(&r);
      std::stable_sort(matching.begin(), matching.end(),
                       [](const ResultRecord* x, const ResultRecord* y) { return x->seed < y->seed; });
      for (const ResultRecord* row : matching) {
        const ResultRecord& r = *row;
        {
          if (std::isfinite(r.stage2_kept_fraction)) kept_sum += r.stage2_kept_fraction, ++kept_n;
          if (std::isfinite(r.stage2_perturbed_kept_fraction))
            perturbed_kept_sum += r.stage2_perturbed_kept_fraction, ++perturbed_kept_n;
          if (std::isfinite(r.stage2_threshold)) gamma_sum += r.stage2_threshold, ++gamma_n;
          by_seed[r.seed] = r.success_rate;  // 0 for a failed run (read_results)
          const auto best = best_checkpoints.find(r.config_hash);
          any_curve = any_curve || (r.status == "ok" && best != best_checkpoints.end());
          best_by_seed[r.seed] = r.status != "ok" ? 0.0 : best != best_checkpoints.end() ? best->second : NAN;
          if (r.status != "ok") failed.insert(r.seed);
          else failed.erase(r.seed);
        }
      }
      if (!by_seed.empty()) {
        names.push_back(task);
        per_task.push_back(std::move(by_seed));
        failed_per_task.push_back(std::move(failed));
        best_per_task.push_back(std::move(best_by_seed));
      }
    }
    if (kept_n) a.stage2_kept = kept_sum / kept_n;
    if (perturbed_kept_n) a.stage2_perturbed_kept = perturbed_kept_sum / perturbed_kept_n;
    if (gamma_n) a.stage2_threshold = gamma_sum / gamma_n;
    a.mark = stage2_mark(a.stage2_kept, a.stage2_perturbed_kept);
    std::vector<uint64_t> common;
    if (!per_task.empty())
      for (const auto& [s, v] : per_task.front()) {
        bool everywhere = true;
        for (const auto& t : per_task) everywhere = everywhere && t.count(s);
        if (everywhere) common.push_back(s);
      }
    if (!common.empty()) {
      std::vector<std::vector<double>> columns;
      for (const auto& t : per_task) {
        std::vector<double> column;
        for (uint64_t s : common) column.push_back(t.at(s));
        columns.push_back(std::move(column));
      }
      a.runs = static_cast<int>(common.size());
      for (const auto& f : failed_per_task)
        for (uint64_t seed : common) a.failed += static_cast<int>(f.count(seed));
      a.n_tasks = static_cast<int>(columns.size());
      const ScoreMatrix matrix = ScoreMatrix::from_task_columns(columns, names);
      // The stream follows what is aggregated, not the table: a cell printed in several files
      // (artefact CSV, paper table, report page) has the same interval in each.
      Rng cell_rng = rng.child(aggregation_identity(cell, names));
      const IntervalEstimate ci = bootstrap_ci(matrix, [](const ScoreMatrix& m) { return iqm(m); }, cell_rng, reps);
      a.iqm = ci.point;
      a.ci_low = ci.low;
      a.ci_high = ci.high;
      if (any_curve) {
        std::vector<std::vector<double>> best_columns;
        bool complete = true;
        for (const auto& t : best_per_task) {
          std::vector<double> column;
          for (uint64_t s : common) {
            column.push_back(t.at(s));
            complete = complete && !std::isnan(column.back());
          }
          best_columns.push_back(std::move(column));
        }
        if (complete) a.best_checkpoint = iqm(ScoreMatrix::from_task_columns(best_columns, names));
      }
    }
    if (!cell.paper_key.empty()) {
      const auto it = reported.find(cell.paper_key);
      if (it != reported.end() && it->second.value != "--" && !it->second.value.empty()) {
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
  out << "setting,method,task,iqm,ci_low,ci_high,n_runs,paper,paper_ci,difference,paper_note,n_tasks,tasks_expected,"
         "n_failed,stage2_kept_fraction,stage2_perturbed_kept_fraction,stage2_threshold,mark\n";
  auto number = [](double x) { return std::isfinite(x) ? std::to_string(x) : std::string(); };
  for (const auto& a : cells) {
    const std::string task = a.cell.tasks.empty() ? a.cell.task : "aggregate";
    const std::string& m = a.cell.method_label;
    out << '"' << a.cell.setting << "\"," << (m.find_first_of(",\"") == std::string::npos ? m : "\"" + m + "\"") << ","
        << task << ",";
    if (a.runs) out << a.iqm << "," << a.ci_low << "," << a.ci_high;
    else out << ",,";
    out << "," << a.runs << ",";
    if (a.has_paper) out << a.paper << "," << a.paper_ci << "," << (a.runs ? std::to_string(a.iqm - a.paper) : "");
    else out << ",,";
    out << ",\"" << a.cell.paper_note << "\"," << a.n_tasks << "," << a.tasks_expected << "," << a.failed << ","
        << number(a.stage2_kept) << "," << number(a.stage2_perturbed_kept) << "," << number(a.stage2_threshold) << ",\""
        << a.mark << "\"\n";
  }
  return out.str();
}

namespace {
struct Layout {
  std::vector<std::string> columns, rows;
  std::map<std::string, std::string> category;  // row → category
  bool has_category = false;
  std::map<std::string, double> best;           // row or column → best IQM
};
Layout layout_of(const TableSpec& spec, const std::vector<AggregatedCell>& cells) {
  Layout l;
  for (const auto& a : cells) {
    push_unique(l.columns, a.cell.method_label);
    push_unique(l.rows, a.cell.setting);
    if (!a.cell.category.empty()) {
      l.category[a.cell.setting] = a.cell.category;
      l.has_category = true;
    }
    if (!a.runs) continue;
    const std::string& key = spec.bold_per_column ? a.cell.method_label : a.cell.setting;
    if (!l.best.count(key) || a.iqm > l.best[key]) l.best[key] = a.iqm;
  }
  return l;
}
const AggregatedCell* find_cell(const std::vector<AggregatedCell>& cells, const std::string& row, const std::string& col) {
  for (const auto& a : cells)
    if (a.cell.setting == row && a.cell.method_label == col) return &a;
  return nullptr;
}
bool is_best(const TableSpec& spec, const Layout& l, const AggregatedCell& a) {
  const auto it = l.best.find(spec.bold_per_column ? a.cell.method_label : a.cell.setting);
  return a.runs && it != l.best.end() && two_digits(a.iqm) == two_digits(it->second);
}
std::string latex_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '_' || c == '%' || c == '&' || c == '#') out += '\\';
    out += c;
  }
  return out;
}
}  // namespace

namespace {
// LaTeX marks of stage2_mark, and the caption sentence that explains the ones a table uses.
std::string stage2_mark_symbol(const std::string& mark) { return mark == "stage 2 saw no data" ? "\\ddagger" : "\\dagger"; }

std::string stage2_marks_caption(const std::vector<AggregatedCell>& cells) {
  std::set<std::string> used;
  for (const auto& a : cells)
    if (!a.mark.empty() && a.runs) used.insert(a.mark);
  std::string out;
  for (const auto& mark : used)
    out += std::string(" $^{") + stage2_mark_symbol(mark) + "}$ " + latex_escape(mark) + ": its runs kept under " +
           std::to_string(static_cast<int>(kStage2NoDataBelow * 100)) + "\\% of their stage-2 " +
           (mark == "stage 2 saw no data" ? "samples" : "samples of $\\tilde D$") + ".";
  return out;
}
}  // namespace

std::string caption_protocol(const TableContext& c) {
  std::ostringstream out;
  out << "Profile \\texttt{" << latex_escape(c.profile) << "}; seeds ";
  if (c.seeds.empty()) out << "none";
  for (size_t i = 0; i < c.seeds.size(); ++i) out << (i ? ", " : "") << c.seeds[i];
  out << "; " << (c.eval_episodes ? std::to_string(c.eval_episodes) : std::string("unknown"))
      << " evaluation episodes per run. Ours: IQM over runs (and tasks, for aggregates) with a 95\\% stratified-bootstrap "
         "percentile interval in brackets (rliable; no $\\pm$ is computed); a task's interval rests on its "
      << c.seeds.size() << " seed" << (c.seeds.size() == 1 ? "" : "s")
      << (c.seeds.size() <= 3 && !c.seeds.empty()
              ? ", and with 3 or fewer seeds it is the range [min, max] of the runs (each end holds at least 1/27 of "
                "the replicates), which covers the true value about 75\\% of the time for symmetric noise, not 95\\%"
              : std::string())
      << ". The paper's value and its printed $\\pm$ (the paper does not say what it is) in parentheses, then "
         "$\\Delta$ = ours $-$ paper, left out for an aggregate over k of n tasks (marked k/n). -- = no runs. "
         "A failed (diverged) run counts as a score of 0; it is never dropped.";
  return out.str();
}

std::vector<std::pair<std::string, std::string>> table_files(const TableSpec& spec, const std::vector<AggregatedCell>& cells,
                                                             const TableContext& context, const std::string& dir) {
  std::vector<std::pair<std::string, std::string>> files;
  file_format::add_sealed_files(files, dir + "/" + spec.name + ".csv", "table", table_csv(cells));
  file_format::add_sealed_files(files, dir + "/" + spec.name + ".tex", "table", table_latex(spec, cells, context));
  return files;
}

std::string table_latex(const TableSpec& spec, const std::vector<AggregatedCell>& cells, const std::string& profile) {
  TableContext c;
  c.profile = profile;
  return table_latex(spec, cells, c);
}

std::string table_latex(const TableSpec& spec, const std::vector<AggregatedCell>& cells, const TableContext& context) {
  const Layout l = layout_of(spec, cells);
  std::ostringstream out;
  out << "% generated by dspbench; profile " << context.profile << "\n";
  int failed = 0;
  for (const auto& a : cells) failed += a.failed;
  out << "\\begin{table}[t]\n\\centering\n\\caption{" << spec.caption << " " << caption_protocol(context)
      << (failed ? " \\textbf{" + std::to_string(failed) + " failed run" + (failed > 1 ? "s" : "") +
                       " counted as 0 here.}"
                 : std::string())
      << stage2_marks_caption(cells) << "}\n";
  out << "\\begin{tabular}{" << (l.has_category ? "ll" : "l") << std::string(l.columns.size(), 'c') << "}\n\\toprule\n";
  out << (l.has_category ? "Category & Setting" : "Setting");
  for (const auto& m : l.columns) out << " & " << latex_escape(m);
  out << " \\\\\n\\midrule\n";
  std::string last_category;
  for (const auto& s : l.rows) {
    if (l.has_category) {
      const std::string cat = l.category.count(s) ? l.category.at(s) : "";
      if (cat != last_category && !last_category.empty()) out << "\\midrule\n";
      out << (cat != last_category ? cat : "") << " & ";
      last_category = cat;
    }
    out << latex_escape(s);
    for (const auto& m : l.columns) {
      out << " & ";
      const AggregatedCell* a = find_cell(cells, s, m);
      if (!a) continue;
      if (!a->runs) {
        out << "--";
      } else {
        const std::string value = two_digits(a->iqm);
        out << (is_best(spec, l, *a) ? "\\textbf{" + value + "}" : value) << "\\,{\\scriptsize[" << two_digits(a->ci_low)
            << ", " << two_digits(a->ci_high) << "]}";
        if (a->tasks_expected > 1 && a->n_tasks < a->tasks_expected)
          out << "{\\scriptsize$^{" << a->n_tasks << "/" << a->tasks_expected << "}$}";
        if (!a->mark.empty()) out << "$^{" << stage2_mark_symbol(a->mark) << "}$";
      }
      out << " {\\scriptsize(paper " << (a->has_paper ? two_digits(a->paper) : std::string("--"));
      if (a->has_paper && !a->paper_ci.empty() && a->paper_ci != "--") out << "$\\pm$" << latex_escape(a->paper_ci);
      out << ")}";
      // An aggregate over k < n tasks is not the paper's aggregate: no difference is printed.
      if (a->has_paper && a->runs && !partial(*a)) out << "{\\scriptsize$\\,\\Delta$" << signed_two(a->iqm - a->paper) << "}";
    }
    out << " \\\\\n";
  }
  out << "\\bottomrule\n\\end{tabular}\n\\end{table}\n";
  return out.str();
}

std::string table_html(const TableSpec& spec, const std::vector<AggregatedCell>& cells, const TableContext& context) {
  const Layout l = layout_of(spec, cells);
  std::ostringstream out;
  out << "<table class=\"results\" id=\"table-" << html_escape(spec.name) << "\">\n<caption>" << html_escape(strip_latex(spec.caption))
      << " " << html_escape(strip_latex(caption_protocol(context))) << "</caption>\n<thead><tr>";
  if (l.has_category) out << "<th>Category</th>";
  out << "<th>Setting</th>";
  for (const auto& m : l.columns) out << "<th>" << html_escape(m) << "</th>";
  out << "</tr></thead>\n<tbody>\n";
  for (const auto& s : l.rows) {
    out << "<tr>";
    if (l.has_category) out << "<td>" << html_escape(l.category.count(s) ? l.category.at(s) : "") << "</td>";
    out << "<th>" << html_escape(s) << "</th>";
    for (const auto& m : l.columns) {
      const AggregatedCell* a = find_cell(cells, s, m);
      out << "<td>";
      if (a) {
        if (!a->runs) {
          out << "--";
        } else {
          const std::string v = two_digits(a->iqm);
          out << (is_best(spec, l, *a) ? "<b>" + v + "</b>" : v) << " <small>[" << two_digits(a->ci_low) << ", "
              << two_digits(a->ci_high) << "]";
          if (a->tasks_expected > 1) out << " " << a->n_tasks << "/" << a->tasks_expected << " tasks";
          out << "</small>";
          if (std::isfinite(a->best_checkpoint))
            out << "<br><small class=\"best\" title=\"IQM of each run's best checkpoint, not the verdict\">best " << two_digits(a->best_checkpoint) << "</small>";
          if (!a->mark.empty())
            out << "<br><small class=\"stage2-mark\">" << html_escape(a->mark) << " (stage 2 kept "
                << two_digits(100 * a->stage2_kept) << " % of its samples, " << two_digits(100 * a->stage2_perturbed_kept)
                << " % of D̃'s; mean γ " << std::to_string(a->stage2_threshold) << ")</small>";
        }
        out << "<br><small class=\"paper\">paper " << (a->has_paper ? two_digits(a->paper) : std::string("--"));
        if (a->has_paper && !a->paper_ci.empty() && a->paper_ci != "--") out << " ±" << html_escape(a->paper_ci);
        if (a->has_paper && a->runs && !partial(*a)) out << "; Δ " << signed_two(a->iqm - a->paper);
        if (a->has_paper && a->runs && partial(*a)) out << "; no Δ (" << a->n_tasks << " of " << a->tasks_expected << " tasks)";
        out << "</small>";
        if (!a->cell.paper_note.empty()) out << "<br><small class=\"note\">" << html_escape(a->cell.paper_note) << "</small>";
      }
      out << "</td>";
    }
    out << "</tr>\n";
  }
  out << "</tbody>\n</table>\n";
  return out.str();
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

}  // namespace dspbench::report
