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
#include "core/rng.hpp"
#include "report/stats.hpp"

namespace dspbench::report {

namespace {
using BySeed = std::map<uint64_t, double>;

std::string fmt(double x, int digits = 2) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, x);
  return b;
}
std::string fmt_ci(const IntervalEstimate& e, int digits = 2) {
  return fmt(e.point, digits) + " [" + fmt(e.low, digits) + ", " + fmt(e.high, digits) + "]";
}
std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}
bool action_noise(const std::string& n) { return n == "gaussian" || n == "uniform" || n == "poisson"; }
bool trajectory_noise(const std::string& n) { return n.rfind("type", 0) == 0; }

// Scores of the rows passing `pick`, grouped by stratum (any string) then seed.
template <class Pick, class Stratum>
std::map<std::string, BySeed> collect(const std::vector<ResultRecord>& results, Pick pick, Stratum stratum) {
  std::map<std::string, BySeed> out;
  for (const auto& r : results)
    if (pick(r)) out[stratum(r)][r.seed] = r.success_rate;
  return out;
}

// A rectangular matrix over `strata` using the seeds every stratum has; empty when none.
ScoreMatrix matrix_of(const std::map<std::string, BySeed>& groups, const std::vector<std::string>& strata) {
  if (strata.empty()) return {};
  std::vector<uint64_t> common;
  for (const auto& [s, v] : groups.at(strata.front())) {
    bool all = true;
    for (const auto& k : strata) all = all && groups.at(k).count(s);
    if (all) common.push_back(s);
  }
  if (common.empty()) return {};
  std::vector<std::vector<double>> cols;
  for (const auto& k : strata) {
    std::vector<double> c;
    for (uint64_t s : common) c.push_back(groups.at(k).at(s));
    cols.push_back(c);
  }
  return ScoreMatrix::from_task_columns(cols, strata);
}

std::vector<std::string> shared_strata(const std::map<std::string, BySeed>& a, const std::map<std::string, BySeed>& b) {
  std::vector<std::string> out;
  for (const auto& [k, v] : a)
    if (b.count(k)) out.push_back(k);
  return out;
}

const Statistic kIqm = [](const ScoreMatrix& m) { return iqm(m); };
const Statistic kMean = [](const ScoreMatrix& m) { return mean(m); };

// DSP (threshold per the text, online) against Perturbed at (25,25), on every task × noise
// stratum present for both; `noise_filter` picks action- or trajectory-level noise.
template <class NoiseFilter>
std::pair<ScoreMatrix, ScoreMatrix> dsp_vs_perturbed(const std::vector<ResultRecord>& results, NoiseFilter noise_filter) {
  auto stratum = [](const ResultRecord& r) { return r.task + "/" + r.noise; };
  auto dsp = collect(
      results,
      [&](const ResultRecord& r) {
        return r.method == "dsp" && r.clean == 25 && r.perturbed == 25 && noise_filter(r.noise) && r.mode == "online" &&
               r.threshold == (trajectory_noise(r.noise) ? "strict" : "mean");
      },
      stratum);
  auto dp = collect(
      results, [&](const ResultRecord& r) { return r.method == "dp" && r.clean == 25 && r.perturbed == 25 && noise_filter(r.noise); },
      stratum);
  const auto strata = shared_strata(dsp, dp);
  return {matrix_of(dsp, strata), matrix_of(dp, strata)};
}
}  // namespace

FilterLogs read_filter_logs(const std::string& cells_dir, const std::vector<ResultRecord>& results) {
  FilterLogs out;
  for (const auto& r : results) {
    if (r.method != "dsp" || r.config_hash.empty()) continue;
    const std::string path = cells_dir + "/" + r.config_hash + ".filter.csv";
    if (!file_exists(path)) continue;
    std::vector<FilterPoint> log;
    const std::string body = file_format::read_sealed(path, "filter_log");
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
      DSP_DEMAND(false, "cannot read filter log '" << path << "': " << e.what());
    } catch (const std::logic_error&) {  // std::stod: not a number, or out of range
      DSP_DEMAND(false, "cannot read filter log '" << path << "': a value is not a number");
    }
    out[r.config_hash] = std::move(log);
  }
  return out;
}

std::vector<ClaimCheck> check_claims(const std::vector<ResultRecord>& results, const FilterLogs& logs, uint64_t seed,
                                     int reps) {
  std::vector<ClaimCheck> out;
  const Rng root(seed);
  auto missing = [](const std::string& what) { return "no runs: needs " + what; };

  {  // 1. DSP beats Perturbed under action-level noise in aggregate.
    ClaimCheck c{"DSP beats Perturbed (diffusion policy on the unfiltered mix) under action-level noise, in aggregate",
                 "inconclusive", ""};
    auto [x, y] = dsp_vs_perturbed(results, action_noise);
    if (x.empty() || y.empty()) {
      c.evidence = missing("dp and dsp (mean, online) at (25,25) with gaussian/uniform/poisson noise on a common task");
    } else {
      Rng r1 = root.child("claim1/diff"), r2 = root.child("claim1/poi");
      const auto diff = bootstrap_difference_ci(x, y, kIqm, r1, reps);
      const auto poi = probability_of_improvement_ci(x, y, r2, 2000);
      c.verdict = diff.low > 0 ? "reproduced" : (diff.high < 0 ? "not reproduced" : "inconclusive");
      c.evidence = "IQM DSP " + fmt(iqm(x)) + " vs Perturbed " + fmt(iqm(y)) + " over " + std::to_string(x.tasks()) +
                   " task×noise strata, " + std::to_string(x.runs()) + " runs each; IQM difference " + fmt_ci(diff) +
                   "; P(DSP > Perturbed) " + fmt_ci(poi) + ". Reproduced when the difference CI lies above 0.";
    }
    out.push_back(c);
  }
  // 2, 3. The +31% (action) and +28% (trajectory) average gains.
  for (const auto& [label, gain, is_action] : {std::tuple{"action-level", 0.31, true}, {"trajectory-level", 0.28, false}}) {
    ClaimCheck c{std::string("+") + fmt(gain * 100, 0) + "% average success-rate gain of DSP over Perturbed under " + label +
                     " perturbations (read as absolute points; the text does not say)",
                 "inconclusive", ""};
    auto [x, y] = is_action ? dsp_vs_perturbed(results, action_noise) : dsp_vs_perturbed(results, trajectory_noise);
    if (x.empty() || y.empty()) {
      c.evidence = missing(std::string("dp and dsp at (25,25) with ") + (is_action ? "action-level" : "trajectory-level (type1-3)") +
                           " noise on a common task");
    } else {
      Rng r = root.child(std::string("claim-gain/") + label);
      const auto diff = bootstrap_difference_ci(x, y, kMean, r, reps);
      // Reproduced when the CI of our mean gain lies within ±0.10 of the claim and covers it.
      if (diff.low <= gain && gain <= diff.high && diff.low >= gain - 0.10 && diff.high <= gain + 0.10) c.verdict = "reproduced";
      else if (gain < diff.low || gain > diff.high) c.verdict = "not reproduced";
      c.evidence = "mean gain " + fmt_ci(diff) + " over " + std::to_string(x.tasks()) + " task×noise strata (" +
                   std::to_string(x.runs()) + " runs each). Reproduced when the CI covers " + fmt(gain) +
                   " and is no wider than ±0.10 around it; not reproduced when it excludes it.";
    }
    out.push_back(c);
  }
  {  // 4. Online beats offline for action-level noise.
    ClaimCheck c{"Online filtering beats offline filtering under action-level noise", "inconclusive", ""};
    auto stratum = [](const ResultRecord& r) { return r.task + "/" + r.noise; };
    auto pick = [](const std::string& mode) {
      return [mode](const ResultRecord& r) {
        return r.method == "dsp" && r.mode == mode && r.threshold == "mean" && r.clean == 25 && r.perturbed == 25 &&
               action_noise(r.noise);
      };
    };
    auto on = collect(results, pick("online"), stratum), off = collect(results, pick("offline"), stratum);
    const auto strata = shared_strata(on, off);
    const ScoreMatrix x = matrix_of(on, strata), y = matrix_of(off, strata);
    if (x.empty() || y.empty()) {
      c.evidence = missing("dsp online and offline (mean) at (25,25) with action-level noise on a common task");
    } else {
      Rng r1 = root.child("claim4/diff"), r2 = root.child("claim4/poi");
      const auto diff = bootstrap_difference_ci(x, y, kIqm, r1, reps);
      const auto poi = probability_of_improvement_ci(x, y, r2, 2000);
      c.verdict = diff.low > 0 ? "reproduced" : (diff.high < 0 ? "not reproduced" : "inconclusive");
      c.evidence = "IQM online " + fmt(iqm(x)) + " vs offline " + fmt(iqm(y)) + "; difference " + fmt_ci(diff) +
                   "; P(online > offline) " + fmt_ci(poi) + ".";
    }
    out.push_back(c);
  }
  {  // 5. DSP saturates by 75-100 clean episodes.
    ClaimCheck c{"DSP saturates by 75-100 clean episodes", "inconclusive", ""};
    auto pick = [](int n) {
      return [n](const ResultRecord& r) { return r.method == "dsp" && r.clean == n && r.perturbed == 0 && r.mode == "online" && r.threshold == "mean"; };
    };
    auto task = [](const ResultRecord& r) { return r.task; };
    auto g10 = collect(results, pick(10), task), g75 = collect(results, pick(75), task), g100 = collect(results, pick(100), task);
    const auto strata = shared_strata(g75, g100);
    const ScoreMatrix m75 = matrix_of(g75, strata), m100 = matrix_of(g100, strata);
    if (m75.empty() || m100.empty()) {
      c.evidence = missing("dsp with 75 and 100 clean episodes on a common task");
    } else {
      Rng r1 = root.child("claim5/100-75");
      const auto late = bootstrap_difference_ci(m100, m75, kIqm, r1, reps);
      c.evidence = "IQM(100) − IQM(75) = " + fmt_ci(late);
      const auto s10 = shared_strata(g10, g75);
      std::string early_text;
      bool grew = false;
      if (!s10.empty()) {
        Rng r2 = root.child("claim5/75-10");
        const auto early = bootstrap_difference_ci(matrix_of(g75, s10), matrix_of(g10, s10), kIqm, r2, reps);
        grew = early.low > 0;
        c.evidence += "; IQM(75) − IQM(10) = " + fmt_ci(early);
      } else {
        c.evidence += "; no 10-episode runs to show growth before saturation";
      }
      if (late.low > 0) c.verdict = "not reproduced";  // still rising past 75
      else if (late.low <= 0 && late.high >= 0 && late.width() <= 0.2 && grew) c.verdict = "reproduced";
      c.evidence += ". Reproduced when 100 vs 75 is indistinguishable (CI covers 0, width ≤ 0.2) after growth from 10.";
    }
    out.push_back(c);
  }
  {  // 6. Recall and accuracy rise along stage 2.
    ClaimCheck c{"The filter's recall and accuracy rise along stage 2", "inconclusive", ""};
    // Per run: mean over the last third of the log minus mean over the first third.
    std::map<std::string, BySeed> recall_rise, accuracy_rise;
    for (const auto& r : results) {
      const auto it = logs.find(r.config_hash);
      if (r.method != "dsp" || r.mode != "online" || it == logs.end() || it->second.size() < 3) continue;
      const auto& log = it->second;
      const size_t third = log.size() / 3;
      auto avg = [&](size_t from, size_t to, bool recall) {
        double s = 0;
        int n = 0;
        for (size_t i = from; i < to; ++i) {
          const double v = recall ? log[i].recall : log[i].accuracy;
          if (std::isfinite(v)) s += v, ++n;
        }
        return n ? s / n : NAN;
      };
      const std::string stratum = r.task + "/" + r.noise + "/" + std::to_string(r.clean) + "," + std::to_string(r.perturbed) + "/" + r.threshold;
      const double dr = avg(log.size() - third, log.size(), true) - avg(0, third, true);
      const double da = avg(log.size() - third, log.size(), false) - avg(0, third, false);
      if (std::isfinite(dr)) recall_rise[stratum][r.seed] = dr;
      if (std::isfinite(da)) accuracy_rise[stratum][r.seed] = da;
    }
    std::vector<std::string> rs, as;
    for (const auto& [k, v] : recall_rise) rs.push_back(k);
    for (const auto& [k, v] : accuracy_rise) as.push_back(k);
    const ScoreMatrix mr = matrix_of(recall_rise, rs), ma = matrix_of(accuracy_rise, as);
    if (mr.empty() || ma.empty()) {
      c.evidence = missing("online dsp runs with filter logs (DIR/cells/<config_hash>.filter.csv) of at least 3 points");
    } else {
      Rng r1 = root.child("claim6/recall"), r2 = root.child("claim6/accuracy");
      const auto er = bootstrap_ci(mr, kMean, r1, reps), ea = bootstrap_ci(ma, kMean, r2, reps);
      if (er.low > 0 && ea.low > 0) c.verdict = "reproduced";
      else if (er.high < 0 || ea.high < 0) c.verdict = "not reproduced";
      c.evidence = "mean rise (last third − first third of the log) of recall " + fmt_ci(er, 3) + ", of accuracy " +
                   fmt_ci(ea, 3) + ", over " + std::to_string(mr.tasks()) + " cells × " + std::to_string(mr.runs()) +
                   " runs. Reproduced when both CIs lie above 0.";
    }
    out.push_back(c);
  }
  return out;
}

std::vector<std::string> paper_inconsistencies(const std::map<std::string, PaperValue>& reported) {
  std::vector<std::string> out;
  auto get = [&](const std::string& t, const std::string& r, const std::string& c) -> std::string {
    const auto it = reported.find(reported_key(t, r, c));
    return it == reported.end() ? "" : it->second.value + (it->second.ci.empty() ? "" : " (±" + it->second.ci + ")");
  };
  {
    const std::string a = get("noise_types", "NeedleReach", "Gaussian/Perturbed"),
                      b = get("filter_modes", "NeedleReach", "Action/Perturbed"),
                      c = get("mixes", "NeedleReach", "Action/(25,25)/Perturbed");
    if (!a.empty() && !b.empty() && !c.empty() && (a.substr(0, 4) != b.substr(0, 4) || a.substr(0, 4) != c.substr(0, 4)))
      out.push_back("NeedleReach, Gaussian noise at (25,25), Perturbed: noise_types prints " + a + ", filter_modes " + b +
                    " and mixes " + c + " for what reads as the same setting.");
  }
  {
    const std::string p = get("filter_modes", "GauzeRetrieve", "Action/Perturbed"), f = get("filter_modes", "GauzeRetrieve", "Action/Offline"),
                      n = get("filter_modes", "GauzeRetrieve", "Action/Online");
    if (!p.empty() && p == f && f == n)
      out.push_back("GauzeRetrieve, action-level: Perturbed, offline and online are all " + p +
                    " in filter_modes, so the table cannot show an online/offline difference there.");
  }
  // The headline gains against the paper's own noise_types table.
  for (const auto& [cols, claim, label] :
       {std::tuple{std::vector<std::string>{"Gaussian", "Poisson", "Uniform"}, 31, "action-level"},
        {std::vector<std::string>{"Type1", "Type2", "Type3"}, 28, "trajectory-level"}}) {
    double sum = 0, rel = 0;
    int n = 0, nrel = 0;
    for (const auto& [key, v] : reported) {
      if (key.rfind("noise_types|", 0) != 0) continue;
      const auto bar = key.rfind('|');
      const std::string row = key.substr(12, bar - 12), col = key.substr(bar + 1);
      for (const auto& cname : cols) {
        if (col != cname + "/DSP") continue;
        const auto base = reported.find(reported_key("noise_types", row, cname + "/Perturbed"));
        if (base == reported.end() || v.value == "--" || base->second.value == "--") continue;
        const double d = std::stod(v.value), p = std::stod(base->second.value);
        sum += d - p;
        ++n;
        if (p > 0) rel += (d - p) / p, ++nrel;
      }
    }
    if (n)
      out.push_back(std::string("The text claims a ") + std::to_string(claim) + "% gain under " + label +
                    " perturbations; the paper's noise_types table gives a mean absolute gain of " + fmt(100 * sum / n, 1) +
                    " points over " + std::to_string(n) + " cells" +
                    (nrel ? " and a mean relative gain of " + fmt(100 * rel / nrel, 0) + "%" : std::string()) +
                    " (the text does not say how its figure was computed).");
  }
  // ... and against the Aggregate rows of mixes.
  for (const std::string level : {"Action", "Trajectory"}) {
    double sum = 0;
    int n = 0;
    std::string parts;
    for (const std::string mix : {"(15,15)", "(25,25)", "(15,35)"}) {
      const auto d = reported.find(reported_key("mixes", "Aggregate", level + "/" + mix + "/DSP"));
      const auto p = reported.find(reported_key("mixes", "Aggregate", level + "/" + mix + "/Perturbed"));
      if (d == reported.end() || p == reported.end() || d->second.value == "--" || p->second.value == "--") continue;
      const double g = std::stod(d->second.value) - std::stod(p->second.value);
      sum += g;
      ++n;
      parts += (parts.empty() ? "" : ", ") + mix + " " + (g >= 0 ? "+" : "") + fmt(g);
    }
    if (n)
      out.push_back("mixes, Aggregate row, " + level + "-level: DSP − Perturbed is " + parts + " (mean " + fmt(100 * sum / n, 1) +
                    " points), against the text's " + (level == "Action" ? "31%" : "28%") + ".");
  }
  out.push_back("The text uses μ̂ for action-level and μ̂−σ̂ for trajectory-level runs; the tables do not say which "
                "threshold each cell used (the suite follows the text).");
  out.push_back("filter_modes and mixes do not name the trajectory-level perturbation type; the suite uses Type 1.");
  return out;
}

namespace {
// ---- Figures ------------------------------------------------------------------------------

struct Figure {
  std::string name, title, caption;
};

bool have_program(const std::string& program) {
  if (program.empty()) return false;
  if (program.find('/') != std::string::npos) return file_exists(program);
  return std::system(("command -v " + program + " > /dev/null 2>&1").c_str()) == 0;
}

// Writes name.gp (and its data, already written) and runs gnuplot for PNG and PDF.
bool run_gnuplot(const std::string& gnuplot, const std::string& dir, const std::string& name, const std::string& body,
                 std::vector<std::string>& files, std::vector<std::string>& notes) {
  std::string script = "set encoding utf8\n";
  script += "set terminal pngcairo size 900,560 font 'DejaVu Sans,11'\nset output '" + name + ".png'\n" + body;
  script += "set terminal pdfcairo size 6in,3.7in font 'DejaVu Sans,9'\nset output '" + name + ".pdf'\nreplot\nunset output\n";
  file_format::write_sealed(dir + "/" + name + ".gp", "report", script);
  const std::string cmd = "cd '" + dir + "' && " + gnuplot + " " + name + ".gp > " + name + ".log 2>&1";
  if (std::system(cmd.c_str()) != 0 || !file_exists(dir + "/" + name + ".png")) {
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

ReportFiles write_report(const std::string& results_dir, const std::string& profile_name, const ReportOptions& options) {
  ReportFiles rep;
  const auto results = read_results(results_dir + "/results.csv");
  DSP_DEMAND(!results.empty(), "results '" << results_dir << "/results.csv' has no rows");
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
  std::vector<TableSpec> specs = paper_tables();
  specs.insert(specs.begin(), needle_reach_table());
  for (const auto& spec : specs) {
    const auto cells = aggregate_table(spec, results, reported, options.seed, options.reps);
    int filled = 0;
    for (const auto& c : cells) filled += c.runs > 0;
    file_format::write_sealed(table_dir + "/" + spec.name + ".csv", "table", table_csv(cells));
    file_format::write_sealed(table_dir + "/" + spec.name + ".tex", "table", table_latex(spec, cells, context));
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
  const FilterLogs logs = read_filter_logs(results_dir + "/cells", results);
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
    // (2) six thresholds on NeedlePick and BiPegTransfer, Gaussian and trajectory noise, (25,25).
    const std::vector<std::string> thresholds = {"mean", "strict", "loose", "otsu", "gmm", "kmeans"};
    for (const std::string task : {"NeedlePick", "BiPegTransfer", "NeedleReach"}) {
      std::ostringstream dat;
      dat << "# threshold gaussian_iqm lo hi type1_iqm lo hi\n";
      int found = 0;
      std::map<std::string, int> found_per_noise;
      for (size_t i = 0; i < thresholds.size(); ++i) {
        dat << i << " " << thresholds[i];
        for (const std::string noise : {"gaussian", "type1"}) {
          std::vector<double> v;
          for (const auto& r : results)
            if (r.task == task && r.method == "dsp" && r.noise == noise && r.threshold == thresholds[i] && r.mode == "online" &&
                r.clean == 25 && r.perturbed == 25)
              v.push_back(r.success_rate);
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
        dat << "\n";
      }
      if (!found) {
        figure_gaps.push_back("thresholds_" + task + ": no DSP runs at (25,25) with the six thresholds on " + task);
        continue;
      }
      const std::string name = "thresholds_" + task;
      file_format::write_sealed(fig_dir + "/" + name + ".dat", "report", dat.str());
      const std::string body = "set title '" + task + ": six thresholds, (25,25), online'\nset ylabel 'success rate (IQM, 95% CI)'\n"
                               "set yrange [0:1.05]\nset style data histogram\nset style histogram errorbars gap 2 lw 1\n"
                               "set style fill solid 0.6 border -1\nset key top right\nset grid ytics\n"
                               "set datafile missing 'NaN'\nplot " +
                               (found_per_noise["gaussian"] ? "'" + name + ".dat' using 3:4:5:xtic(2) title 'Gaussian'" : std::string()) +
                               (found_per_noise["gaussian"] && found_per_noise["type1"] ? ", " : "") +
                               (found_per_noise["type1"] ? "'" + name + ".dat' using 6:7:8" +
                                                               (found_per_noise["gaussian"] ? "" : ":xtic(2)") + " title 'trajectory (Type 1)'"
                                                         : std::string()) + "\n";
      if (run_gnuplot(options.gnuplot, fig_dir, name, body, rep.files, rep.notes))
        figures.push_back({name, task + ": six thresholds",
                           "DSP success rate (IQM over seeds, stratified-bootstrap 95% CI) for each threshold under Gaussian and Type 1 noise; missing bars have no runs."});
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
          const ScoreMatrix m = matrix_of(groups, strata);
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
    // (4) performance profiles: each method's runs over every cell it has.
    {
      std::vector<double> taus;
      for (int i = 0; i <= 20; ++i) taus.push_back(i / 20.0);
      std::ostringstream dat;
      std::string plot;
      int block = 0;
      for (const auto& [method, label] : {std::pair{"bc", "BC"}, {"dp", "Perturbed"}, {"dsp", "DSP"}}) {
        std::vector<double> v;
        for (const auto& r : results)
          if (r.method == method) v.push_back(r.success_rate);
        if (v.empty()) continue;
        Rng rng = root.child(std::string("profile/") + method);
        const auto prof = performance_profile(ScoreMatrix::from_task_columns({v}), taus, rng, 2000);
        dat << "# " << label << " (" << v.size() << " runs)\n";
        for (const auto& p : prof) dat << p.tau << " " << p.fraction.point << " " << p.fraction.low << " " << p.fraction.high << "\n";
        dat << "\n\n";
        plot += std::string(plot.empty() ? "plot " : ", ") + "'profiles.dat' index " + std::to_string(block) +
                " using 1:3:4 with filledcurves fs transparent solid 0.2 notitle lc " + std::to_string(block + 1) +
                ", '' index " + std::to_string(block) + " using 1:2 with lines lw 2 lc " + std::to_string(block + 1) + " title '" +
                label + " (" + std::to_string(v.size()) + " runs)'";
        ++block;
      }
      if (block) {
        file_format::write_sealed(fig_dir + "/profiles.dat", "report", dat.str());
        const std::string body = "set title 'Performance profiles (all runs of each method)'\nset xlabel 'success rate {/Symbol t}'\n"
                                 "set ylabel 'fraction of runs with score > {/Symbol t}'\nset yrange [0:1.05]\nset key top right\nset grid\n" +
                                 plot + "\n";
        if (run_gnuplot(options.gnuplot, fig_dir, "profiles", body, rep.files, rep.notes))
          figures.push_back({"profiles", "Performance profiles",
                             "rliable score distributions: fraction of runs with success rate > τ, with stratified-bootstrap 95% bands (2000 replicates)."});
      }
    }
  }
  rep.figures = static_cast<int>(figures.size());

  // ---- claims
  const auto claims = check_claims(results, logs, options.seed, options.reps);
  const auto inconsistencies = paper_inconsistencies(reported);
  std::ostringstream md;
  md << "# Claim check\n\n| claim | verdict | evidence |\n| --- | --- | --- |\n";
  for (const auto& c : claims) md << "| " << c.claim << " | " << c.verdict << " | " << c.evidence << " |\n";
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
  h << "<h2 id=\"tables\">Tables</h2>\n" << tables_html.str();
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
  h << "<table class=\"claims\"><thead><tr><th>claim</th><th>verdict</th><th>evidence (ours)</th></tr></thead><tbody>\n";
  for (const auto& c : claims) {
    const std::string cls = c.verdict == "reproduced" ? "reproduced" : c.verdict == "not reproduced" ? "not" : "inconclusive";
    h << "<tr><td class=\"l\">" << html_escape(c.claim) << "</td><td class=\"" << cls << "\">" << c.verdict << "</td><td class=\"l\">"
      << html_escape(c.evidence) << "</td></tr>\n";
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
