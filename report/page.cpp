#include "report/page.hpp"

// Synchronous reads: our CSVs are small, and a reader thread per file costs more than it saves.
#define CSV_IO_NO_THREAD
#include "core/csv_reader.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <set>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/build_info.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"
#include "core/number_text.hpp"
#include "core/process.hpp"
#include "core/rng.hpp"
#include "report/curves.hpp"
#include "report/profiles.hpp"
#include "report/stats.hpp"

namespace dspbench::report {

namespace {
using BySeed = std::map<uint64_t, double>;

std::string fmt(double x, int digits = 2) { return text::fixed(x, digits); }
bool trajectory_noise(const std::string& n) { return n.rfind("type", 0) == 0; }

// Scores of the rows passing `pick`, grouped by stratum (any string) then seed.
template <class Pick, class Stratum>
std::map<std::string, BySeed> collect(const std::vector<ResultRecord>& results, Pick pick, Stratum stratum) {
  std::map<std::string, BySeed> out;
  for (const auto& r : results)
    if (pick(r)) out[stratum(r)][r.seed] = r.success_rate;
  return out;
}

const Statistic kIqm = [](const ScoreMatrix& m) { return iqm(m); };
}  // namespace

namespace {
// ---- Figures ------------------------------------------------------------------------------

struct Figure {
  std::string name, title, caption;
};

bool have_program(const std::string& program) { return !find_program(program).empty(); }

// Writes name.gp (and its data, already written) and runs gnuplot for PNG and PDF.
bool run_gnuplot(const std::string& gnuplot, const std::string& dir, const std::string& name, const std::string& body,
                 std::vector<std::string>& files, std::vector<std::string>& notes) {
  std::string script = "set encoding utf8\n";
  script += "set terminal pngcairo size 900,560 font 'DejaVu Sans,11'\nset output '" + name + ".png'\n" + body;
  script += "set terminal pdfcairo size 6in,3.7in font 'DejaVu Sans,9'\nset output '" + name + ".pdf'\nreplot\nunset output\n";
  file_format::write_sealed(dir + "/" + name + ".gp", "report", script);
  // No shell: the results directory's name may hold any character.
  if (run_program({gnuplot, name + ".gp"}, dir, name + ".log") != 0 || !file_exists(dir + "/" + name + ".png")) {
    notes.push_back("gnuplot failed on " + dir + "/" + name + ".gp (see " + name + ".log)");
    return false;
  }
  files.push_back(dir + "/" + name + ".png");
  files.push_back(dir + "/" + name + ".pdf");
  return true;
}

std::string gp_quote(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '\'') out += "''";
    else if (c == '_') out += "\\\\_";
    else out += c;
  }
  return out;
}
}  // namespace

ReportFiles write_report(const std::string& results_dir, const std::string& profile_name, const ReportLayout& layout,
                         const ReportOptions& options) {
  ReportFiles rep;
  const auto results = read_results(results_dir + "/results.csv");
  DSP_DEMAND(!results.empty(), "results '" << results_dir << "/results.csv' has no rows");
  // Every input is read and checked before the first file is written.
  const CellStore cells(results_dir);
  const FilterLogs logs = read_filter_logs(cells, results);
  const std::vector<CurveSeries> curves = read_curves(cells, results);
  const std::string reported_path =
      !options.paper ? "" : options.reported_csv.empty() ? paper_numbers_path() : options.reported_csv;
  const auto reported = paper_numbers(options.paper, reported_path);
  if (!options.paper) rep.notes.push_back("no comparison with the paper (--no-paper): tables show no paper numbers");

  std::string profile = profile_name;
  if (profile.empty()) {
    // the profile name is in the result rows (column profile) when the harness wrote them
    try {
      const std::string path = results_dir + "/results.csv";
      const std::string body = file_format::read_sealed(path, "results");
      io::CSVReader<1, io::trim_chars<' '>, io::double_quote_escape<',', '"'>> in(path.c_str(), body.data(),
                                                                                 body.data() + body.size());
      in.read_header(io::ignore_extra_column | io::ignore_missing_column, "profile");
      std::string name;
      if (in.has_column("profile") && in.read_row(name)) profile = name;
    } catch (const io::error::base&) {
    }
    if (profile.empty()) profile = "unknown";
  }
  const TableContext context = context_from_results(profile, results);
  const std::string out_dir = results_dir + "/report";
  const std::string table_dir = out_dir + "/tables", fig_dir = out_dir + "/figures";
  make_directories(table_dir);
  make_directories(fig_dir);

  // ---- tables
  std::ostringstream tables_html;
  for (const auto& spec : layout.tables) {
    const auto cells = aggregate_table(spec, results, reported, options.seed, options.reps);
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
  std::vector<Figure> figures;
  std::vector<std::string> figure_gaps;
  const bool gnuplot = have_program(options.gnuplot);
  if (!gnuplot) {
    rep.notes.push_back("gnuplot not found" + (options.gnuplot.empty() ? std::string() : " ('" + options.gnuplot + "')") +
                        ": figures skipped (apt-get install gnuplot-nox)");
  } else {
    const Rng root(options.seed);
    // (1) filter recall and accuracy along stage 2 at (25,25), online, the text's threshold;
    //     one block per noise, averaged over seeds at each logged step.
    for (const std::string task : {"NeedlePick", "GauzeRetrieve", "BiPegTransfer", "NeedleReach"}) {
      std::ostringstream dat;
      std::string plot;
      int blocks = 0, total_runs = 0;
      for (const auto& [noise, noise_label] : {std::pair{"gaussian", "Gaussian"}, {"type1", "Type 1"}}) {
        const std::string thr = trajectory_noise(noise) ? "strict" : "mean";
        std::map<double, std::pair<std::vector<double>, std::vector<double>>> by_step;
        int runs = 0;
        for (const auto& r : results) {
          if (r.task != task || r.method != "dsp" || r.mode != "online" || r.threshold != thr || r.noise != noise ||
              r.clean != 25 || r.perturbed != 25)
            continue;
          const auto it = logs.find(r.config_hash);
          if (it == logs.end()) continue;
          ++runs;
          for (const auto& p : it->second) {
            if (std::isfinite(p.recall)) by_step[p.step].first.push_back(p.recall);
            if (std::isfinite(p.accuracy)) by_step[p.step].second.push_back(p.accuracy);
          }
        }
        if (!runs) continue;
        total_runs += runs;
        auto avg = [](const std::vector<double>& v) {
          double sum = 0;
          for (double x : v) sum += x;
          return v.empty() ? NAN : sum / v.size();
        };
        dat << "# " << noise << " (threshold " << thr << "): step recall accuracy, means over " << runs << " runs\n";
        for (const auto& [step, v] : by_step) {
          const double a = avg(v.first), b = avg(v.second);
          dat << step << " " << (std::isfinite(a) ? fmt(a, 4) : "NaN") << " " << (std::isfinite(b) ? fmt(b, 4) : "NaN") << "\n";
        }
        dat << "\n\n";
        const std::string idx = std::to_string(blocks), lc = std::to_string(blocks + 1);
        plot += std::string(plot.empty() ? "plot " : ", ") + "'filter_" + task + ".dat' index " + idx +
                " using 1:2 with linespoints lw 2 lc " + lc + " dt 1 title 'recall, " + noise_label + " (" + std::to_string(runs) +
                " runs)', '' index " + idx + " using 1:3 with linespoints lw 2 lc " + lc + " dt 2 title 'accuracy, " + noise_label + "'";
        ++blocks;
      }
      if (!blocks) {
        figure_gaps.push_back("filter_" + task + ": no online DSP runs at (25,25) with a filter log on " + task);
        continue;
      }
      const std::string name = "filter_" + task;
      file_format::write_sealed(fig_dir + "/" + name + ".dat", "report", dat.str());
      const std::string body = "set title '" + gp_quote(task) + ": filter recall and accuracy along stage 2, (25,25), online'\n"
                               "set xlabel 'stage-2 step'\nset ylabel 'fraction'\nset yrange [0:1.05]\nset key bottom right\n"
                               "set grid\nset datafile missing 'NaN'\n" + plot + "\n";
      if (run_gnuplot(options.gnuplot, fig_dir, name, body, rep.files, rep.notes))
        figures.push_back({name, task + ": filter recall and accuracy",
                           "Mean over " + std::to_string(total_runs) + " online DSP runs at (25,25) (threshold μ̂ for Gaussian, "
                           "μ̂−σ̂ for Type 1) of the filter's recall (solid) and accuracy (dashed) at each logged stage-2 step, "
                           "from cells/*.filter.csv."});
    }
    // (1b) success along training per task: the seeds' mean, bars from the lowest to the highest seed.
    std::set<std::string> curve_tasks;
    for (const auto& c : curves) curve_tasks.insert(c.task);
    for (const auto& task : curve_tasks) {
      const std::string name = "curves_" + task;
      const CurveFigureText text = curve_figure_text(curves, task, name + ".dat");
      file_format::write_sealed(fig_dir + "/" + name + ".dat", "report", text.data);
      const std::string body = "set title '" + gp_quote(task) + ": success along training'\nset xlabel 'training step'\n"
                               "set ylabel 'success rate'\nset yrange [0:1.05]\nset key outside right\nset grid\n" + text.plot + "\n";
      if (run_gnuplot(options.gnuplot, fig_dir, name, body, rep.files, rep.notes))
        figures.push_back({name, task + ": success along training",
                           "Success rate of the policy at each checkpoint (the EMA weights for the diffusion methods, the same "
                           "evaluation scenes as the final row): mean over seeds, bars from the lowest to the highest seed, "
                           "from cells/*.curve.csv. '(not flat)': the last three checkpoints' means span more than " +
                               fmt(kFlatTolerance, 1) + "."});
    }
    // (2) six thresholds on NeedlePick and BiPegTransfer, Gaussian and trajectory noise, (25,25).
    // strict_var is the second reading of "strict" (μ̂ − σ̂²). The last columns are the mean stage-2
    // kept fractions (all samples; D̃'s), so a bar that is the stage-1 policy in disguise shows it.
    const std::vector<std::string> thresholds = {"mean", "strict", "strict_var", "loose", "otsu", "gmm", "kmeans"};
    for (const std::string task : {"NeedlePick", "BiPegTransfer", "NeedleReach"}) {
      std::ostringstream dat;
      dat << "# threshold gaussian_iqm lo hi type1_iqm lo hi gaussian_kept gaussian_dtilde_kept type1_kept type1_dtilde_kept\n";
      int found = 0;
      std::map<std::string, int> found_per_noise;
      for (size_t i = 0; i < thresholds.size(); ++i) {
        dat << i << " " << thresholds[i];
        std::string kept_columns;
        for (const std::string noise : {"gaussian", "type1"}) {
          std::vector<double> v;
          double kept = 0, dtilde_kept = 0;
          int n_kept = 0, n_dtilde = 0;
          for (const auto& r : results)
            if (r.task == task && r.method == "dsp" && r.noise == noise && r.threshold == thresholds[i] && r.mode == "online" &&
                r.clean == 25 && r.perturbed == 25 && !r.filter_clean) {
              v.push_back(r.success_rate);
              if (std::isfinite(r.stage2_kept_fraction)) kept += r.stage2_kept_fraction, ++n_kept;
              if (std::isfinite(r.stage2_perturbed_kept_fraction)) dtilde_kept += r.stage2_perturbed_kept_fraction, ++n_dtilde;
            }
          kept_columns += " " + (n_kept ? fmt(kept / n_kept, 4) : std::string("NaN")) + " " +
                          (n_dtilde ? fmt(dtilde_kept / n_dtilde, 4) : std::string("NaN"));
          if (v.empty()) {
            dat << " NaN NaN NaN";
            continue;
          }
          ++found;
          ++found_per_noise[noise];
          Rng rng = root.child("thresholds/" + task + "/" + noise + "/" + thresholds[i]);
          const auto e = bootstrap_ci(ScoreMatrix::from_task_columns({v}), kIqm, rng, options.reps);
          dat << " " << e.point << " " << e.low << " " << e.high;
        }
        dat << kept_columns << "\n";
      }
      if (!found) {
        figure_gaps.push_back("thresholds_" + task + ": no DSP runs at (25,25) with the thresholds on " + task);
        continue;
      }
      const std::string name = "thresholds_" + task;
      file_format::write_sealed(fig_dir + "/" + name + ".dat", "report", dat.str());
      const std::string body = "set title '" + task + ": thresholds (strict_var = mu - sigma^2), (25,25), online'\nset ylabel 'success rate (IQM, 95% CI)'\n"
                               "set yrange [0:1.05]\nset style data histogram\nset style histogram errorbars gap 2 lw 1\n"
                               "set style fill solid 0.6 border -1\nset key top right\nset grid ytics\n"
                               "set datafile missing 'NaN'\nplot " +
                               (found_per_noise["gaussian"] ? "'" + name + ".dat' using 3:4:5:xtic(2) title 'Gaussian'" : std::string()) +
                               (found_per_noise["gaussian"] && found_per_noise["type1"] ? ", " : "") +
                               (found_per_noise["type1"] ? "'" + name + ".dat' using 6:7:8" +
                                                               (found_per_noise["gaussian"] ? "" : ":xtic(2)") + " title 'trajectory (Type 1)'"
                                                         : std::string()) + "\n";
      if (run_gnuplot(options.gnuplot, fig_dir, name, body, rep.files, rep.notes))
        figures.push_back({name, task + ": thresholds",
                           "DSP success rate (IQM over seeds, stratified-bootstrap 95% CI) for the paper's six thresholds and "
                           "strict_var (μ̂ − σ̂², the second reading of strict) under Gaussian and Type 1 noise; missing bars have "
                           "no runs. The .dat file's last columns give each bar's mean stage-2 kept fraction (all samples, and "
                           "D̃'s samples)."});
    }
    // (3) success against the number of clean episodes (no perturbed data), pooled over tasks.
    {
      std::ostringstream dat;
      dat << "# clean bc_iqm lo hi dsp_iqm lo hi\n";
      int found = 0;
      for (int n : {10, 25, 50, 75, 100}) {
        dat << n;
        for (const std::string method : {"bc", "dsp"}) {
          auto groups = collect(
              results,
              [&](const ResultRecord& r) {
                return r.method == method && r.clean == n && r.perturbed == 0 && (method != "dsp" || (r.threshold == "mean" && r.mode == "online"));
              },
              [](const ResultRecord& r) { return r.task; });
          std::vector<std::string> strata;
          for (const auto& [k, v] : groups) strata.push_back(k);
          const ScoreMatrix m = matrix_over(groups, strata);
          if (m.empty()) {
            dat << " NaN NaN NaN";
            continue;
          }
          ++found;
          Rng rng = root.child("demo_counts/" + method + "/" + std::to_string(n));
          const auto e = bootstrap_ci(m, kIqm, rng, options.reps);
          dat << " " << e.point << " " << e.low << " " << e.high;
        }
        dat << "\n";
      }
      if (!found) {
        figure_gaps.push_back("demo_counts: no BC or DSP runs on clean data only");
      } else {
        file_format::write_sealed(fig_dir + "/demo_counts.dat", "report", dat.str());
        const std::string body = "set title 'Success against the number of clean episodes'\nset xlabel 'clean episodes'\n"
                                 "set ylabel 'success rate (IQM over runs x tasks, 95% CI)'\nset yrange [0:1.05]\nset xrange [0:110]\n"
                                 "set key bottom right\nset grid\nset datafile missing 'NaN'\n"
                                 "plot 'demo_counts.dat' using 1:2:3:4 with yerrorlines lw 2 title 'BC', '' using 1:5:6:7 with yerrorlines lw 2 title 'DSP'\n";
        if (run_gnuplot(options.gnuplot, fig_dir, "demo_counts", body, rep.files, rep.notes))
          figures.push_back({"demo_counts", "Success against clean episodes",
                             "BC and DSP trained on clean demonstrations only; IQM over runs × tasks with stratified-bootstrap 95% CIs."});
      }
    }
    // (4) performance profiles, one per paper table, every method over the same strata.
    {
      std::vector<double> taus;
      for (int i = 0; i <= 20; ++i) taus.push_back(i / 20.0);
      for (const auto& a : artefact_profiles(layout.paper_tables(), results, taus, options.seed)) {
        const std::string name = "profiles_" + a.artefact;
        if (!a.gap.empty()) {
          figure_gaps.push_back(name + ": " + a.gap);
          continue;
        }
        std::ostringstream dat;
        std::string plot;
        for (size_t b = 0; b < a.series.size(); ++b) {
          const auto& s = a.series[b];
          dat << "# " << s.label << " (" << s.runs << " runs x " << a.strata.size() << " strata)\n";
          for (const auto& p : s.points) dat << p.tau << " " << p.fraction.point << " " << p.fraction.low << " " << p.fraction.high << "\n";
          dat << "\n\n";
          const std::string idx = std::to_string(b), lc = std::to_string(b + 1);
          plot += std::string(plot.empty() ? "plot " : ", ") + "'" + name + ".dat' index " + idx +
                  " using 1:3:4 with filledcurves fs transparent solid 0.2 notitle lc " + lc + ", '' index " + idx +
                  " using 1:2 with lines lw 2 lc " + lc + " title '" + s.label + " (" + std::to_string(s.runs) + " runs)'";
        }
        file_format::write_sealed(fig_dir + "/" + name + ".dat", "report", dat.str());
        const std::string body = "set title '" + gp_quote(a.artefact) + ": performance profiles over " + std::to_string(a.strata.size()) +
                                 " shared strata'\nset xlabel 'success rate {/Symbol t}'\n"
                                 "set ylabel 'fraction of runs with score > {/Symbol t}'\nset yrange [0:1.05]\nset key top right\nset grid\n" +
                                 plot + "\n";
        if (run_gnuplot(options.gnuplot, fig_dir, name, body, rep.files, rep.notes))
          figures.push_back({name, a.artefact + ": performance profiles",
                             "rliable score distributions over the same " + std::to_string(a.strata.size()) +
                                 " task × setting strata of the " + a.artefact +
                                 " table for every method shown: fraction of runs with success rate > τ, with "
                                 "stratified-bootstrap 95% bands (runs resampled within each stratum, 2000 replicates)."});
      }
    }
  }
  rep.figures = static_cast<int>(figures.size());

  // ---- claims
  const auto claims = check_claims(results, logs, options.seed, options.reps, reported);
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
    << html_escape(results_dir) << "/results.csv</code>; the paper's numbers come from <code>reported.csv</code>.</p>\n";
  h << "<nav><a href=\"#provenance\">Provenance</a> · <a href=\"#tables\">Tables</a> · <a href=\"#figures\">Figures</a> · "
       "<a href=\"#claims\">Claims</a> · <a href=\"#inconsistencies\">Paper inconsistencies</a></nav>\n";
  h << "<h2 id=\"provenance\">Provenance</h2>\n<table class=\"provenance\"><tbody>\n";
  auto prow = [&](const std::string& k, const std::string& v) {
    h << "<tr><th>" << html_escape(k) << "</th><td class=\"l\">" << html_escape(v) << "</td></tr>\n";
  };
  prow("generated", std::string(when) + " by dspbench " + build_info::kVersion + " (commit " + build_info::kGitCommit + ", " +
                        build_info::kCompiler + ", " + build_info::kBuildType + ")");
  prow("results", results_dir + "/results.csv: " + std::to_string(results.size()) + " rows, " + std::to_string(hashes.size()) +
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
  prow("paper numbers", options.paper ? reported_path : "not compared (--no-paper)");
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
      << fmt(kFlatTolerance, 1) << ", " << kMinCheckpoints << " checkpoints at least).</p>\n";
  else {
    h << "<p class=\"note\"><b>Not converged at profile " << html_escape(profile) << "</b>: " << rising.size() << " of "
      << curves.size() << " curves still change by more than " << fmt(kFlatTolerance, 1)
      << " over their last three checkpoints, or have fewer than " << kMinCheckpoints
      << " checkpoints to judge by; the tables' cells with these methods are not shown to be plateau values:</p><ul>\n";
    for (const auto& r : rising) h << "<li>" << html_escape(r) << "</li>\n";
    h << "</ul>\n";
  }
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
