#include "report/page.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <set>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/build_info.hpp"
#include "core/data_dir.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"
#include "core/number_text.hpp"
#include "core/process.hpp"
#include "core/provenance.hpp"
#include "report/curves.hpp"
#include "report/figures.hpp"
#include "report/filter_diagnosis.hpp"

namespace dspbench::report {

namespace {
bool have_program(const std::string& program) { return !find_program(program).empty(); }
// A page names its inputs the same way on every machine (a committed page must not carry the
// developer's paths): a file of the data directory by its place there, with its content digest.
std::string portable_path(const std::string& path) {
  std::string shown = path;
  try {
    const std::string data = data_directory() + "/";
    if (path.compare(0, data.size(), data) == 0) shown = "<data directory>/" + path.substr(data.size());
  } catch (const Error&) {
  }
  return shown + " (fnv1a64 " + hex_digest(read_file(path)) + ")";
}

}  // namespace

ReportFiles write_report(const std::string& results_dir, const std::string& profile_name, const ReportLayout& layout,
                         const ReportOptions& options) {
  ReportFiles rep;
  const auto results = read_results(results_dir + "/results.csv", layout.names);
  DSP_DEMAND(!results.empty(), "results '" << results_dir << "/results.csv' has no rows");
  // Every input is read and checked before the first file is written.
  const CellStore cells(results_dir);
  const FilterLogs logs = read_filter_logs(cells, results);
  const std::vector<CurveSeries> curves = read_curves(cells, results);
  const std::map<std::string, double> best = best_checkpoints(cells, results);
  const FilterDiagnoses diagnoses = read_filter_diagnoses(cells, results, read_method_logs(results_dir + "/results.csv"));
  const std::vector<DiagnosisGroup> diagnosis_groups = aggregate_diagnoses(results, diagnoses, layout.jaw_dims);
  const std::string reported_path =
      !options.paper ? "" : options.reported_csv.empty() ? paper_numbers_path() : options.reported_csv;
  const auto reported = paper_numbers(options.paper, reported_path);
  if (!options.paper) rep.notes.push_back("no comparison with the paper (--no-paper): tables show no paper numbers");

  // The profile name is in the result rows (column profile, checked as a plain name) when the
  // harness wrote them.
  std::string profile = profile_name;
  if (profile.empty()) profile = results.front().profile;
  if (profile.empty()) profile = "unknown";
  const TableContext context = context_from_results(profile, results);
  const std::string out_dir = results_dir + "/report";
  const std::string table_dir = out_dir + "/tables", fig_dir = out_dir + "/figures";
  make_directories(table_dir);
  make_directories(fig_dir);
  // Scratch directories of a page that was killed while gnuplot ran (nothing else is removed).
  remove_stale_temporaries(fig_dir, [](const std::string&) { return false; });

  // ---- tables
  std::ostringstream tables_html;
  for (const auto& spec : layout.tables) {
    const auto cells = aggregate_table(spec, results, reported, options.seed, options.reps, best);
    int filled = 0;
    for (const auto& c : cells) filled += c.runs > 0;
    for (const auto& [path, text] : table_files(spec, cells, context, table_dir)) write_file_atomically(path, text);
    rep.files.push_back(table_dir + "/" + spec.name + ".csv");
    rep.files.push_back(table_dir + "/" + spec.name + ".tex");
    tables_html << "<section class=\"table\"><h3>" << html_escape(spec.name) << "</h3><p class=\"files\"><a href=\"tables/"
                << spec.name << ".csv\">CSV</a> · <a href=\"tables/" << spec.name << ".tex\">LaTeX</a> · " << filled << " of "
                << cells.size() << " cells have runs</p>\n"
                << "<div class=\"scroll\">" << table_html(spec, cells, context) << "</div></section>\n";
    ++rep.tables;
  }

  // ---- figures
  std::vector<DrawnFigure> figures;
  std::vector<std::string> figure_gaps;
  const bool gnuplot = have_program(options.gnuplot);
  if (!gnuplot) {
    rep.notes.push_back("gnuplot not found" + (options.gnuplot.empty() ? std::string() : " ('" + options.gnuplot + "')") +
                        ": figures skipped (apt-get install gnuplot-nox)");
  } else {
    const FigureInputs inputs{results, logs, curves, layout, fig_dir, options.gnuplot, options.seed, options.reps};
    DrawnFigures drawn = draw_figures(inputs, rep.files, rep.notes);
    figures = std::move(drawn.figures);
    figure_gaps = std::move(drawn.gaps);
  }
  rep.figures = static_cast<int>(figures.size());

  // ---- filter diagnosis: its tables (CSV) and the page's section with its figures
  for (const auto& [name, body] :
       {std::pair<std::string, std::string>{"filter_diagnosis", diagnosis_windows_csv(diagnosis_groups)},
        {"filter_diagnosis_drops", diagnosis_drops_csv(diagnosis_groups)}}) {
    file_format::write_sealed(table_dir + "/" + name + ".csv", "table", body);
    rep.files.push_back(table_dir + "/" + name + ".csv");
  }
  const DiagnosisSection diagnosis =
      diagnosis_section(diagnosis_groups, gnuplot ? options.gnuplot : "", fig_dir, "figures", rep.files, rep.notes);
  rep.figures += diagnosis.figures;

  // ---- claims
  const auto claims = check_claims(layout.claims, results, logs, options.seed, options.reps, reported);
  auto inconsistencies = paper_inconsistencies(reported);
  // Not the paper's, but what its text makes of our runs: a threshold that drops (almost) everything.
  for (const auto& line : filter_collapses(results)) inconsistencies.push_back("Our runs: " + line);
  std::ostringstream md;
  md << "# Claim check\n\n| claim | data | test and decision rule | verdict | evidence |\n| --- | --- | --- | --- | --- |\n";
  for (const auto& c : claims)
    md << "| " << c.claim << " | " << c.data << " | " << c.test << " | " << c.verdict << " | " << c.evidence << " |\n";
  md << "\n# The paper's internal inconsistencies\n\n";
  for (const auto& s : inconsistencies) md << "- " << s << "\n";
  file_format::write_sealed(out_dir + "/claims.md", "report", md.str());
  rep.files.push_back(out_dir + "/claims.md");

  // ---- page
  std::set<std::string> hashes;
  std::map<std::string, int> per_method, per_task;
  int failed = 0;
  for (const auto& r : results) {
    hashes.insert(r.config_hash);
    ++per_method[r.method];
    ++per_task[r.task];
    failed += r.status != "ok";
  }
  const auto now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char when[64];
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>dspbench report: " << html_escape(profile)
    << "</title>\n<style>body{font-family:'DejaVu Sans',sans-serif;margin:2em;max-width:1400px;color:#222}"
       "table{border-collapse:collapse;font-size:12px;margin:0.5em 0}th,td{border-top:1px solid #bbb;border-bottom:1px solid #bbb;"
       "padding:3px 6px;text-align:center;vertical-align:top}caption{caption-side:top;text-align:left;font-size:12px;color:#444;"
       "padding-bottom:4px;max-width:1200px}small.paper{color:#666}small.note{color:#a60}.scroll{overflow-x:auto}"
       "figure{display:inline-block;margin:0.5em;max-width:640px;vertical-align:top}figure img{max-width:620px}"
       "figcaption{font-size:12px;color:#444}.reproduced{color:#070;font-weight:bold}.not{color:#b00;font-weight:bold}"
       ".inconclusive{color:#a60;font-weight:bold}td.l{text-align:left}</style></head><body>\n";
  h << "<h1>dspbench report — profile <code>" << html_escape(profile) << "</code></h1>\n";
  h << "<p>Reproduction of <i>Diffusion Stabilizer Policy for Automated Surgical Robot Manipulations</i>. Every number on this page "
       "comes from the runs in <code>"
    << "results.csv</code> of the results directory that holds this page (<code>../results.csv</code>); the paper's numbers come "
       "from <code>reported.csv</code>.</p>\n";
  h << "<nav><a href=\"#provenance\">Provenance</a> · <a href=\"#tables\">Tables</a> · <a href=\"#figures\">Figures</a> · "
       "<a href=\"#diagnosis\">Filter diagnosis</a> · <a href=\"#claims\">Claims</a> · "
       "<a href=\"#inconsistencies\">Paper inconsistencies</a></nav>\n";
  h << "<h2 id=\"provenance\">Provenance</h2>\n<table class=\"provenance\"><tbody>\n";
  auto prow = [&](const std::string& k, const std::string& v) {
    h << "<tr><th>" << html_escape(k) << "</th><td class=\"l\">" << html_escape(v) << "</td></tr>\n";
  };
  prow("generated", std::string(when) + " by dspbench " + build_info::kVersion + " (commit " + build_info::kGitCommit + ", " +
                        build_info::kCompiler + ", " + build_info::kBuildType + ")");
  prow("results", "../results.csv: " + std::to_string(results.size()) + " rows, " + std::to_string(hashes.size()) +
                      " distinct configurations, " + std::to_string(failed) + " failed runs (scored 0)");
  std::string seeds, methods, tasks;
  for (auto s : context.seeds) seeds += (seeds.empty() ? "" : ", ") + std::to_string(s);
  for (const auto& [m, n] : per_method) methods += (methods.empty() ? "" : ", ") + m + " " + std::to_string(n);
  for (const auto& [t, n] : per_task) tasks += (tasks.empty() ? "" : ", ") + t + " " + std::to_string(n);
  prow("profile", profile);
  prow("seeds", seeds);
  prow("evaluation episodes per run", context.eval_episodes ? std::to_string(context.eval_episodes) : "unknown");
  prow("runs per method", methods);
  prow("runs per task", tasks);
  prow("statistics", "IQM (25% trimmed mean over runs × tasks), stratified bootstrap (runs resampled within each task), " +
                         std::to_string(options.reps) + " replicates, 95% percentile intervals, seed " + std::to_string(options.seed));
  prow("paper numbers", options.paper ? portable_path(reported_path) : "not compared (--no-paper)");
  h << "</tbody></table>\n";
  for (const auto& n : rep.notes) h << "<p class=\"note\">" << html_escape(n) << "</p>\n";
  h << "<h2 id=\"tables\">Tables</h2>\n";
  // Whether these tables rest on converged training: the curves' verdicts, or that there are none.
  std::vector<std::string> rising;
  for (const auto& c : curves)
    if (!c.flat(kFlatTolerance)) rising.push_back(c.describe_tail());
  if (curves.empty())
    h << "<p class=\"note\">No curves in these results (the profile's eval_every is 0): whether training had converged "
         "is not shown here. The reference set (reference/README.md) has curves at its profile.</p>\n";
  else if (rising.empty())
    h << "<p class=\"note\">Converged: all " << curves.size() << " curves are flat over their last three checkpoints (within "
      << text::fixed(kFlatTolerance, 1) << ", " << kMinCheckpoints << " checkpoints at least).</p>\n";
  else {
    h << "<p class=\"note\"><b>Not converged at profile " << html_escape(profile) << "</b>: " << rising.size() << " of "
      << curves.size() << " curves still change by more than " << text::fixed(kFlatTolerance, 1)
      << " over their last three checkpoints, or have fewer than " << kMinCheckpoints
      << " checkpoints to judge by; the tables' cells with these methods are not shown to be plateau values:</p><ul>\n";
    for (const auto& r : rising) h << "<li>" << html_escape(r) << "</li>\n";
    h << "</ul>\n";
  }
  h << "<p class=\"note\">Each cell's value is its runs' final policy: that is the verdict. Where every run behind a cell has "
       "a curve, <i>best x</i> beside it is the same IQM over the same runs of each run's best checkpoint (the highest success "
       "rate along its curve, the final one included): biased upward, a maximum over checkpoints evaluated on the same scenes, "
       "and never a verdict. Which rule the paper reports is unknown: it says it uses DEX's evaluation metrics, and DEX's "
       "checkpoint loader defaults to the best stored score, but the paper's own older table has a stage-1 number above DSP's, "
       "which a best checkpoint over DSP's whole training (stage 1 included) could not give; the paper does not state its "
       "rule.</p>\n";
  h << tables_html.str();
  h << "<h2 id=\"figures\">Figures</h2>\n";
  if (!gnuplot) h << "<p>gnuplot was not found when this page was made: no figures.</p>\n";
  for (const auto& f : figures)
    h << "<figure id=\"figure-" << f.name << "\"><img src=\"figures/" << f.name << ".png\" alt=\"" << html_escape(f.title)
      << "\"><figcaption><b>" << html_escape(f.title) << ".</b> " << html_escape(f.caption) << " <a href=\"figures/" << f.name
      << ".pdf\">PDF</a></figcaption></figure>\n";
  if (!figure_gaps.empty()) {
    h << "<p>Figures not drawn for lack of runs:</p><ul>\n";
    for (const auto& g : figure_gaps) h << "<li>" << html_escape(g) << "</li>\n";
    h << "</ul>\n";
  }
  h << diagnosis.html;
  h << "<h2 id=\"claims\">Claims</h2>\n<p>Each headline claim of the paper checked against these runs (profile <code>"
    << html_escape(profile) << "</code>, " << context.seeds.size()
    << " seed(s)); a verdict is only as strong as the profile behind it (the smoke profile's numbers say nothing about the "
       "paper). Also in <a href=\"claims.md\">claims.md</a>.</p>\n";
  h << "<table class=\"claims\"><thead><tr><th>claim</th><th>data</th><th>test and decision rule</th><th>verdict</th>"
       "<th>evidence (ours)</th></tr></thead><tbody>\n";
  for (const auto& c : claims) {
    const std::string cls = c.verdict == "reproduced" ? "reproduced" : c.verdict == "not reproduced" ? "not" : "inconclusive";
    h << "<tr><td class=\"l\">" << html_escape(c.claim) << "</td><td class=\"l\">" << html_escape(c.data)
      << "</td><td class=\"l\">" << html_escape(c.test) << "</td><td class=\"" << cls << "\">" << html_escape(c.verdict)
      << "</td><td class=\"l\">" << html_escape(c.evidence) << "</td></tr>\n";
  }
  h << "</tbody></table>\n<h2 id=\"inconsistencies\">The paper's internal inconsistencies</h2>\n<ul>\n";
  for (const auto& s : inconsistencies) h << "<li>" << html_escape(s) << "</li>\n";
  h << "</ul>\n<p id=\"render-check\">not checked</p>\n"
       "<script>window.addEventListener('load',function(){var im=Array.prototype.slice.call(document.images);"
       "var ok=im.filter(function(i){return i.complete&&i.naturalWidth>0;}).length;"
       "var t=document.querySelectorAll('table.results').length;"
       "var rows=Array.prototype.slice.call(document.querySelectorAll('table.results')).filter(function(x){return x.rows.length>1&&x.getBoundingClientRect().height>0;}).length;"
       "document.getElementById('render-check').textContent='rendered: images '+ok+'/'+im.length+', tables '+rows+'/'+t;});</script>\n";
  h << "</body></html>\n";
  rep.page = out_dir + "/report.html";
  file_format::write_sealed(rep.page, "report", h.str());
  rep.files.push_back(rep.page);
  return rep;
}

}  // namespace dspbench::report
