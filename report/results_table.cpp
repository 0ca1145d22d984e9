#include "report/results_table.hpp"

// Synchronous reads: our CSVs are small, and a reader thread per file costs more than it saves.
#define CSV_IO_NO_THREAD
#include "core/csv_reader.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/data_dir.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"
#include "core/rng.hpp"
#include "report/stats.hpp"

namespace dspbench::report {

namespace {
std::string two_digits(double x) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(2);
  out << x;
  std::string s = out.str();
  if (s == "-0.00") s = "0.00";
  return s;
}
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

std::vector<ResultRecord> read_results(const std::string& path) {
  DSP_DEMAND(file_exists(path), "cannot read results '" << path << "': no such file");
  const file_format::Contents file = file_format::read_checked(path, "results");
  return parse_results(file.body, path, file.header_lines);
}

std::vector<ResultRecord> parse_results(const std::string& body, const std::string& path, int header_lines) {
  std::vector<ResultRecord> out;
  try {
    io::CSVReader<16, io::trim_chars<' '>, io::double_quote_escape<',', '"'>> in(path.c_str(), body.data(),
                                                                               body.data() + body.size());
    in.read_header(io::ignore_extra_column | io::ignore_missing_column, "task", "method", "clean", "perturbed", "noise",
                   "threshold", "mode", "seed", "success_rate", "status", "eval_episodes", "config_hash", "filter_clean",
                   "stage2_kept_fraction", "stage2_perturbed_kept_fraction", "stage2_threshold_mean");
    for (const char* required :
         {"task", "method", "clean", "perturbed", "noise", "threshold", "mode", "seed", "success_rate", "status"})
      DSP_DEMAND(in.has_column(required), "cannot read results '" << path << "': no column '" << required << "'");
    ResultRecord r;
    std::string seed, episodes, filter_clean, kept, perturbed_kept, gamma;
    auto number_or_nan = [](const std::string& s) { return s.empty() ? NAN : std::stod(s); };
    while (in.read_row(r.task, r.method, r.clean, r.perturbed, r.noise, r.threshold, r.mode, seed, r.success_rate,
                       r.status, episodes, r.config_hash, filter_clean, kept, perturbed_kept, gamma)) {
      r.seed = std::stoull(seed);
      r.eval_episodes = episodes.empty() ? 0 : std::stoi(episodes);
      DSP_DEMAND(filter_clean.empty() || filter_clean == "true" || filter_clean == "false",
                 path << ":" << in.get_file_line() + header_lines << ": filter_clean must be true or false, got '"
                      << filter_clean << "'");
      r.filter_clean = filter_clean == "true";
      r.stage2_kept_fraction = number_or_nan(kept);
      r.stage2_perturbed_kept_fraction = number_or_nan(perturbed_kept);
      r.stage2_threshold = number_or_nan(gamma);
      DSP_DEMAND(std::isfinite(r.success_rate) && r.success_rate >= 0 && r.success_rate <= 1,
                 path << ":" << in.get_file_line() + header_lines << ": success_rate " << r.success_rate
                      << " is not in [0, 1]");
      if (r.status != "ok") r.success_rate = 0.0;  // failed runs count as 0, never dropped
      out.push_back(r);
      episodes.clear();
      r.config_hash.clear();
      filter_clean.clear(), kept.clear(), perturbed_kept.clear(), gamma.clear();
    }
  } catch (const io::error::base& e) {
    DSP_FAIL("cannot read results '" << path << "': " << e.what());
  } catch (const std::logic_error&) {  // std::stoull/stoi: not a number, or out of range
    DSP_FAIL("cannot read results '" << path << "': a seed or eval_episodes is not an integer");
  }
  return out;
}

std::string reported_key(const std::string& table, const std::string& row, const std::string& column) {
  return table + "|" + row + "|" + column;
}

std::map<std::string, PaperValue> read_reported(const std::string& path) {
  DSP_DEMAND(file_exists(path), "cannot read the paper's numbers '" << path << "': no such file");
  return parse_reported(file_format::read_input(path), path);
}

std::map<std::string, PaperValue> parse_reported(const std::string& body, const std::string& path) {
  std::map<std::string, PaperValue> out;
  try {
    io::CSVReader<5, io::trim_chars<' '>, io::double_quote_escape<',', '"'>> in(path.c_str(), body.data(),
                                                                              body.data() + body.size());
    in.read_header(io::ignore_no_column, "table", "row", "column", "value", "ci");
    std::string table, row, column, value, ci;
    while (in.read_row(table, row, column, value, ci)) out[reported_key(table, row, column)] = {value, ci};
  } catch (const io::error::base& e) {
    DSP_FAIL("cannot read the paper's numbers '" << path << "': " << e.what());
  }
  return out;
}

std::string paper_numbers_path() { return data_path("paper/reported.csv"); }

std::map<std::string, PaperValue> paper_numbers(bool compare, const std::string& path) {
  if (!compare) return {};
  const std::string p = path.empty() ? paper_numbers_path() : path;
  DSP_DEMAND(file_exists(p), "cannot read the paper's numbers '"
                                 << p << "': no such file (it ships in paper/ of the repository and is installed "
                                 << "with the suite; pass --no-paper to write tables without the paper's numbers)");
  return read_reported(p);
}

bool cell_matches(const TableCell& cell, const ResultRecord& r, const std::string& task) {
  return r.task == task && r.method == cell.method && r.clean == cell.clean && r.perturbed == cell.perturbed &&
         r.noise == cell.noise_of(task) &&
         (r.method != "dsp" ||
          (r.threshold == cell.threshold && r.mode == cell.mode && r.filter_clean == cell.filter_clean));
}

std::vector<std::string> filter_collapses(const std::vector<ResultRecord>& results) {
  struct Sums {
    int runs = 0, kept_n = 0, perturbed_n = 0, gamma_n = 0;
    double kept = 0, perturbed = 0, gamma = 0;
  };
  std::map<std::string, Sums> by_setting;
  for (const auto& r : results) {
    if (r.method != "dsp" || !std::isfinite(r.stage2_kept_fraction)) continue;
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
                                            int reps) {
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
    double kept_sum = 0, perturbed_kept_sum = 0, gamma_sum = 0;
    int kept_n = 0, perturbed_kept_n = 0, gamma_n = 0;
    for (const auto& task : tasks) {
      std::map<uint64_t, double> by_seed;
      std::set<uint64_t> failed;
      for (const auto& r : results)
        if (cell_matches(cell, r, task)) {
          if (std::isfinite(r.stage2_kept_fraction)) kept_sum += r.stage2_kept_fraction, ++kept_n;
          if (std::isfinite(r.stage2_perturbed_kept_fraction))
            perturbed_kept_sum += r.stage2_perturbed_kept_fraction, ++perturbed_kept_n;
          if (std::isfinite(r.stage2_threshold)) gamma_sum += r.stage2_threshold, ++gamma_n;
          by_seed[r.seed] = r.success_rate;  // 0 for a failed run (read_results)
          if (r.status != "ok") failed.insert(r.seed);
          else failed.erase(r.seed);
        }
      if (!by_seed.empty()) {
        names.push_back(task);
        per_task.push_back(std::move(by_seed));
        failed_per_task.push_back(std::move(failed));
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

const std::vector<std::pair<std::string, std::vector<std::string>>>& task_categories() {
  static const std::vector<std::pair<std::string, std::vector<std::string>>> groups = {
      {"ECM", {"ECMReach", "MisOrient", "StaticTrack"}},
      {"PSM", {"NeedleReach", "GauzeRetrieve", "NeedlePick", "PegTransfer"}},
      {"Bi-PSM", {"NeedleRegrasp", "BiPegTransfer"}},
  };
  return groups;
}

namespace {
// The six PSM + Bi-PSM tasks of tables 2-5, with their categories.
std::vector<std::pair<std::string, std::string>> manipulation_tasks() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [cat, tasks] : task_categories())
    if (cat != "ECM")
      for (const auto& t : tasks) out.emplace_back(cat, t);
  return out;
}
std::vector<std::string> manipulation_task_names() {
  std::vector<std::string> out;
  for (const auto& [cat, t] : manipulation_tasks()) out.push_back(t);
  return out;
}
bool trajectory_noise(const std::string& noise) { return noise.rfind("type", 0) == 0; }
// The text's thresholds: μ̂ for action-level, μ̂−σ̂ (strict) for trajectory-level noise.
std::string threshold_for(const std::string& noise) { return trajectory_noise(noise) ? "strict" : "mean"; }

TableCell make_cell(const std::string& row, const std::string& column, const std::string& category,
                    const std::string& task, const std::vector<std::string>& aggregate, const std::string& method,
                    const std::string& noise, int clean, int perturbed, const std::string& paper_key,
                    const std::string& mode = "online") {
  TableCell c;
  c.setting = row;
  c.method_label = column;
  c.category = category;
  c.task = task;
  c.tasks = aggregate;
  c.method = method;
  c.noise = noise;
  c.clean = clean;
  c.perturbed = perturbed;
  c.paper_key = paper_key;
  c.threshold = threshold_for(noise);
  c.mode = mode;
  return c;
}

constexpr const char* kActionNoise = "gaussian";  // the paper's action-level column in tables 3 and 5
constexpr const char* kTrajectoryNoise = "type1";  // the paper does not say which type; see trajectory_noise_by_task

// The trajectory-level columns of filter_modes and mixes at (25,25) print, for five tasks, the
// value and ± of noise_types' Type 1, and for PegTransfer those of Type 2 (0.83 ± .10 and
// 0.61 ± .09; Type 1 is 0.69 ± .06 and 0.85 ± .02), so PegTransfer is compared with Type 2 runs.
// grids/paper.toml declares the same (trajectory_type); a test checks that the two agree.
TableCell with_trajectory_types(TableCell c) {
  if (c.noise == kTrajectoryNoise) c.task_noise = trajectory_noise_by_task();
  return c;
}

TableSpec baselines_table() {
  TableSpec t;
  t.name = "baselines";
  t.caption =
      "Success rate with 100 clean demonstrations (the paper's Table ``comparing with baselines''), for the methods "
      "the suite runs (BC, DSP with the online $\\hat\\mu$ filter; with clean data only the filter sees no perturbed "
      "samples). Aggregates pool runs $\\times$ tasks; a superscript k/n marks an aggregate over the k of n tasks that "
      "have runs.";
  std::vector<std::string> all;
  for (const auto& [cat, tasks] : task_categories()) {
    for (const auto& task : tasks) {
      all.push_back(task);
      for (const auto& [label, method] : {std::pair{"BC", "bc"}, {"DSP", "dsp"}})
        t.cells.push_back(make_cell(task, label, cat, task, {}, method, "none", 100, 0,
                                    reported_key("baselines", task, label)));
    }
    const std::string agg = cat == "Bi-PSM" ? "Aggregate-BiPSM" : "Aggregate-" + cat;
    for (const auto& [label, method] : {std::pair{"BC", "bc"}, {"DSP", "dsp"}})
      t.cells.push_back(make_cell(agg, label, cat, "", tasks, method, "none", 100, 0, reported_key("baselines", agg, label)));
  }
  for (const auto& [label, method] : {std::pair{"BC", "bc"}, {"DSP", "dsp"}})
    t.cells.push_back(make_cell("Overall", label, "All", "", all, method, "none", 100, 0,
                                reported_key("baselines", "Overall", label)));
  return t;
}

TableSpec noise_types_table() {
  TableSpec t;
  t.name = "noise_types";
  t.caption =
      "Success rate under each perturbation with $(N,\\tilde N)=(25,25)$ (the paper's Table ``noise\\_imperfect''). "
      "Perturbed = diffusion policy on the unfiltered mix; DSP online, threshold $\\hat\\mu$ for action-level "
      "(Gaussian, Poisson, Uniform) and $\\hat\\mu-\\hat\\sigma$ for trajectory-level (Type 1-3) noise. The Aggregate "
      "row is ours (the paper prints none).";
  const std::vector<std::pair<std::string, std::string>> noises = {{"Gaussian", "gaussian"}, {"Poisson", "poisson"},
                                                                   {"Uniform", "uniform"},   {"Type1", "type1"},
                                                                   {"Type2", "type2"},       {"Type3", "type3"}};
  auto rows = manipulation_tasks();
  for (const auto& [cat, task] : rows)
    for (const auto& [label, noise] : noises)
      for (const auto& [m, method] : {std::pair{"Perturbed", "dp"}, {"DSP", "dsp"}}) {
        const std::string col = label + "/" + m;
        TableCell c = make_cell(task, col, cat, task, {}, method, noise, 25, 25, reported_key("noise_types", task, col));
        if (task == "NeedleReach" && col == "Gaussian/Perturbed")
          c.paper_note = "filter_modes and mixes print 0.10 for the same setting";
        t.cells.push_back(c);
      }
  for (const auto& [label, noise] : noises)
    for (const auto& [m, method] : {std::pair{"Perturbed", "dp"}, {"DSP", "dsp"}})
      t.cells.push_back(make_cell("Aggregate", label + "/" + m, "All", "", manipulation_task_names(), method, noise, 25,
                                  25, ""));
  return t;
}

TableSpec filter_modes_table() {
  TableSpec t;
  t.name = "filter_modes";
  t.caption =
      "Offline against online filtering with $(N,\\tilde N)=(25,25)$ (the paper's Table ``offline\\_and\\_online''). "
      "Action-level = Gaussian noise with threshold $\\hat\\mu$; trajectory-level = Type 1 (Type 2 for PegTransfer, "
      "whose printed values are noise\\_types' Type 2) with $\\hat\\mu-\\hat\\sigma$ (the paper does not name the type).";
  std::vector<TableCell> cells;
  auto add = [&](const std::string& row, const std::string& cat, const std::string& task,
                 const std::vector<std::string>& agg) {
    for (const auto& [level, noise] : {std::pair{"Action", kActionNoise}, {"Trajectory", kTrajectoryNoise}}) {
      const std::string l = level;
      t.cells.push_back(with_trajectory_types(make_cell(row, l + "/Perturbed", cat, task, agg, "dp", noise, 25, 25,
                                                        reported_key("filter_modes", row, l + "/Perturbed"))));
      t.cells.push_back(with_trajectory_types(make_cell(row, l + "/Offline", cat, task, agg, "dsp", noise, 25, 25,
                                                        reported_key("filter_modes", row, l + "/Offline"), "offline")));
      t.cells.push_back(with_trajectory_types(make_cell(row, l + "/Online", cat, task, agg, "dsp", noise, 25, 25,
                                                        reported_key("filter_modes", row, l + "/Online"), "online")));
    }
  };
  for (const auto& [cat, task] : manipulation_tasks()) add(task, cat, task, {});
  add("Aggregate", "All", "", manipulation_task_names());
  for (auto& c : t.cells) {
    if (c.setting == "NeedleReach" && c.method_label == "Action/Perturbed")
      c.paper_note = "noise_types prints 0.96 for what reads as the same setting";
    if (c.setting == "GauzeRetrieve" && c.method_label.rfind("Action/", 0) == 0)
      c.paper_note = "the paper prints 0.73 for Perturbed, offline and online alike";
  }
  return t;
}

TableSpec demo_counts_table() {
  TableSpec t;
  t.name = "demo_counts";
  t.bold_per_column = true;
  t.caption =
      "Success rate against the number of clean demonstrations (the paper's Table ``different\\_num\\_of\\_demos''), "
      "aggregated over the PSM and Bi-PSM tasks; no perturbed data. The best value per column is in bold.";
  for (const auto& [label, method] : {std::pair{"BC", "bc"}, {"DSP", "dsp"}})
    for (int n : {10, 25, 50, 75, 100}) {
      const std::string col = std::to_string(n) + "epi";
      t.cells.push_back(make_cell(label, col, "", "", manipulation_task_names(), method, "none", n, 0,
                                  reported_key("demo_counts", label, col)));
    }
  return t;
}

TableSpec mixes_table() {
  TableSpec t;
  t.name = "mixes";
  t.caption =
      "Success rate for three mixes $(N,\\tilde N)$ of clean and perturbed episodes (the paper's Table "
      "``noisy\\_ratio\\_comparison''). Action-level = Gaussian, threshold $\\hat\\mu$; trajectory-level = Type 1 "
      "(Type 2 for PegTransfer, as the paper's (25,25) values show), $\\hat\\mu-\\hat\\sigma$; DSP online.";
  const std::vector<std::pair<int, int>> mixes = {{15, 15}, {25, 25}, {15, 35}};
  auto add = [&](const std::string& row, const std::string& cat, const std::string& task,
                 const std::vector<std::string>& agg) {
    for (const auto& [level, noise] : {std::pair{"Action", kActionNoise}, {"Trajectory", kTrajectoryNoise}})
      for (const auto& [n, m] : mixes)
        for (const auto& [label, method] : {std::pair{"Perturbed", "dp"}, {"DSP", "dsp"}}) {
          const std::string col = std::string(level) + "/(" + std::to_string(n) + "," + std::to_string(m) + ")/" + label;
          TableCell c =
              with_trajectory_types(make_cell(row, col, cat, task, agg, method, noise, n, m, reported_key("mixes", row, col)));
          if (row == "NeedleReach" && col == "Action/(25,25)/Perturbed")
            c.paper_note = "noise_types prints 0.96 for what reads as the same setting";
          t.cells.push_back(c);
        }
  };
  for (const auto& [cat, task] : manipulation_tasks()) add(task, cat, task, {});
  add("Aggregate", "All", "", manipulation_task_names());
  return t;
}
}  // namespace

const std::map<std::string, std::string>& trajectory_noise_by_task() {
  static const std::map<std::string, std::string> types = {{"PegTransfer", "type2"}};
  return types;
}

std::vector<TableSpec> paper_tables() {
  return {baselines_table(), noise_types_table(), filter_modes_table(), demo_counts_table(), mixes_table()};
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
