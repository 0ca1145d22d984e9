#include "report/figures.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"
#include "core/number_text.hpp"
#include "core/process.hpp"
#include "core/rng.hpp"
#include "core/text.hpp"
#include "report/gnuplot_text.hpp"
#include "report/profiles.hpp"
#include "report/stats.hpp"

namespace dspbench::report {

namespace {

const Statistic kIqm = [](const ScoreMatrix& m) { return iqm(m); };

// A figure's file stem: letters, digits, '_' and '-' only. Names come from results rows and grids
// (a task, a table); anything else becomes '_', so no figure file is ever named outside DIR.
std::string figure_stem(const std::string& name) {
  std::string stem;
  for (const char c : name.substr(0, 96))
    stem += std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' ? c : '_';
  return stem.empty() || stem[0] == '-' ? "_" + stem : stem;
}

// Writes stem.dat and stem.gp into `dir` and runs gnuplot on them for stem.png and stem.pdf.
// gnuplot opens its outputs itself and would follow a symlink planted at one, so it runs in a
// scratch directory of its own with copies of both files, and each finished file is renamed into
// `dir`: an interrupted page leaves the previous figures, never a half-written one.
bool run_gnuplot(const std::string& gnuplot, const std::string& dir, const std::string& stem, const std::string& data,
                 const std::string& body, std::vector<std::string>& files, std::vector<std::string>& notes) {
  std::string script = "set encoding utf8\n";
  script += "set terminal pngcairo size 900,560 font 'DejaVu Sans,11'\nset output " + gnuplot_file(stem + ".png") + "\n" + body;
  script += "set terminal pdfcairo size 6in,3.7in font 'DejaVu Sans,9'\nset output " + gnuplot_file(stem + ".pdf") +
            "\nreplot\nunset output\n";
  const std::vector<std::pair<std::string, std::string>> inputs = {
      {stem + ".dat", file_format::seal("report", data, stem + ".dat")},
      {stem + ".gp", file_format::seal("report", script, stem + ".gp")}};
  for (const auto& [name, text] : inputs) write_file_atomically(dir + "/" + name, text);
  const ScratchDirectory scratch(dir);
  for (const auto& [name, text] : inputs) write_file_atomically(scratch.path() + "/" + name, text);
  // No shell: the results directory's name may hold any character.
  const int status = run_program({gnuplot, stem + ".gp"}, scratch.path(), stem + ".log");
  const bool drawn = status == 0 && file_exists(scratch.path() + "/" + stem + ".png") &&
                     file_exists(scratch.path() + "/" + stem + ".pdf");
  scratch.publish(stem + ".log");
  if (!drawn || !scratch.publish(stem + ".png") || !scratch.publish(stem + ".pdf")) {
    notes.push_back("gnuplot failed on " + dir + "/" + stem + ".gp (see " + stem + ".log)");
    return false;
  }
  files.push_back(dir + "/" + stem + ".png");
  files.push_back(dir + "/" + stem + ".pdf");
  return true;
}

std::string mix_text(const FigureSpec& f) { return "(" + std::to_string(f.clean) + "," + std::to_string(f.perturbed) + ")"; }
std::string name_of(const FigureSpec& f, const std::string& task) { return figure_stem(text::replace_all(f.name, "{task}", task)); }

// What one figure kind draws; each appends to `out` and the files and notes.
struct Drawing {
  const FigureInputs& in;
  const Rng root;
  std::vector<std::string>& files;
  std::vector<std::string>& notes;
  DrawnFigures& out;

  bool plot(const std::string& name, const std::string& data, const std::string& body) {
    return run_gnuplot(in.gnuplot, in.dir, name, data, body, files, notes);
  }

  // Filter recall and accuracy along stage 2, one block per noise, averaged over seeds at each logged step.
  void filter_recall(const FigureSpec& f) {
    for (const auto& task : f.tasks) {
      const std::string name = name_of(f, task);
      std::ostringstream dat;
      std::string plot_line;
      int blocks = 0, total_runs = 0;
      for (const auto& n : f.noises) {
        std::map<double, std::pair<std::vector<double>, std::vector<double>>> by_step;
        int runs = 0;
        for (const auto& r : in.results) {
          if (r.task != task || r.method != f.method || r.mode != f.mode || r.threshold != n.threshold || r.noise != n.noise ||
              r.clean != f.clean || r.perturbed != f.perturbed)
            continue;
          const auto it = in.logs.find(r.config_hash);
          if (it == in.logs.end()) continue;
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
        dat << "# " << n.noise << " (threshold " << n.threshold << "): step recall accuracy, means over " << runs << " runs\n";
        for (const auto& [step, v] : by_step) {
          const double a = avg(v.first), b = avg(v.second);
          dat << step << " " << (std::isfinite(a) ? text::fixed(a, 4) : "NaN") << " " << (std::isfinite(b) ? text::fixed(b, 4) : "NaN") << "\n";
        }
        dat << "\n\n";
        const std::string idx = std::to_string(blocks), lc = std::to_string(blocks + 1);
        plot_line += std::string(plot_line.empty() ? "plot " : ", ") + gnuplot_file(name + ".dat") + " index " + idx +
                     " using 1:2 with linespoints lw 2 lc " + lc + " dt 1 title " +
                     gnuplot_string("recall, " + n.label + " (" + std::to_string(runs) + " runs)") + ", '' index " + idx +
                     " using 1:3 with linespoints lw 2 lc " + lc + " dt 2 title " + gnuplot_string("accuracy, " + n.label);
        ++blocks;
      }
      if (!blocks) {
        out.gaps.push_back(name + ": no " + f.mode + " " + f.method_label + " runs at " + mix_text(f) +
                           " with a filter log on " + task);
        continue;
      }
      const std::string body = "set title " + gnuplot_string(task + ": filter recall and accuracy along stage 2, " + mix_text(f) +
                                                      ", " + f.mode) +
                               "\nset xlabel 'stage-2 step'\nset ylabel 'fraction'\nset yrange [0:1.05]\n"
                               "set key bottom right\nset grid\nset datafile missing 'NaN'\n" + plot_line + "\n";
      if (plot(name, dat.str(), body))
        out.figures.push_back({name, task + ": filter recall and accuracy",
                               text::replace_all(f.caption, "{runs}", std::to_string(total_runs))});
    }
  }

  // Success per threshold, a bar per threshold and noise. The last columns of the data are the
  // mean stage-2 kept fractions (all samples; D̃'s), so a bar that is the stage-1 policy in
  // disguise shows it. Only the paper's reading (D̃ filtered) is drawn.
  void thresholds(const FigureSpec& f) {
    for (const auto& task : f.tasks) {
      const std::string name = name_of(f, task);
      std::ostringstream dat;
      dat << "# threshold";
      for (const auto& n : f.noises) dat << " " << n.noise << "_iqm lo hi";
      for (const auto& n : f.noises) dat << " " << n.noise << "_kept " << n.noise << "_dtilde_kept";
      dat << "\n";
      int found = 0;
      std::vector<int> found_per_noise(f.noises.size(), 0);
      for (size_t i = 0; i < f.thresholds.size(); ++i) {
        const std::string& threshold = f.thresholds[i];
        dat << i << " " << threshold;
        std::string kept_columns;
        for (size_t j = 0; j < f.noises.size(); ++j) {
          const std::string& noise = f.noises[j].noise;
          std::vector<double> v;
          double kept = 0, dtilde_kept = 0;
          int n_kept = 0, n_dtilde = 0;
          for (const auto& r : in.results)
            if (r.task == task && r.method == f.method && r.noise == noise && r.threshold == threshold && r.mode == f.mode &&
                r.clean == f.clean && r.perturbed == f.perturbed && !r.filter_clean) {
              v.push_back(r.success_rate);
              if (std::isfinite(r.stage2_kept_fraction)) kept += r.stage2_kept_fraction, ++n_kept;
              if (std::isfinite(r.stage2_perturbed_kept_fraction)) dtilde_kept += r.stage2_perturbed_kept_fraction, ++n_dtilde;
            }
          kept_columns += " " + (n_kept ? text::fixed(kept / n_kept, 4) : std::string("NaN")) + " " +
                          (n_dtilde ? text::fixed(dtilde_kept / n_dtilde, 4) : std::string("NaN"));
          if (v.empty()) {
            dat << " NaN NaN NaN";
            continue;
          }
          ++found;
          ++found_per_noise[j];
          Rng rng = root.child("thresholds/" + task + "/" + noise + "/" + threshold);
          const auto e = bootstrap_ci(ScoreMatrix::from_task_columns({v}), kIqm, rng, in.reps);
          dat << " " << e.point << " " << e.low << " " << e.high;
        }
        dat << kept_columns << "\n";
      }
      if (!found) {
        out.gaps.push_back(name + ": no " + f.method_label + " runs at " + mix_text(f) + " with the thresholds on " + task);
        continue;
      }
      // A bar group per noise with runs; the first one's bars carry the threshold names.
      std::string bars;
      for (size_t j = 0; j < f.noises.size(); ++j) {
        if (!found_per_noise[j]) continue;
        const int column = 3 + 3 * static_cast<int>(j);
        const FigureNoise& n = f.noises[j];
        const std::string legend = n.trajectory ? "trajectory (" + n.label + ")" : n.label;
        bars += std::string(bars.empty() ? "" : ", ") + gnuplot_file(name + ".dat") + " using " + std::to_string(column) + ":" +
                std::to_string(column + 1) + ":" + std::to_string(column + 2) + (bars.empty() ? ":xtic(2)" : "") +
                " title " + gnuplot_string(legend);
      }
      const bool strict_var = std::find(f.thresholds.begin(), f.thresholds.end(), "strict_var") != f.thresholds.end();
      const std::string body = "set title " +
                               gnuplot_string(task + ": thresholds" + (strict_var ? " (strict_var = mu - sigma^2)" : "") + ", " +
                                              mix_text(f) + ", " + f.mode) +
                               "\nset ylabel 'success rate (IQM, 95% CI)'\n"
                               "set yrange [0:1.05]\nset style data histogram\nset style histogram errorbars gap 2 lw 1\n"
                               "set style fill solid 0.6 border -1\nset key top right\nset grid ytics\n"
                               "set datafile missing 'NaN'\nplot " + bars + "\n";
      if (plot(name, dat.str(), body)) out.figures.push_back({name, task + ": thresholds", f.caption});
    }
  }

  // Success against the number of clean episodes (no perturbed data), pooled over tasks.
  void demo_counts(const FigureSpec& f) {
    const std::string name = figure_stem(f.name);
    std::ostringstream dat;
    dat << "# clean";
    for (const auto& s : f.series) dat << " " << s.method << "_iqm lo hi";
    dat << "\n";
    int found = 0;
    for (int n : f.clean_counts) {
      dat << n;
      for (const auto& s : f.series) {
        StrataScores groups;
        for (const auto& r : in.results)
          if (r.method == s.method && r.clean == n && r.perturbed == 0 && (s.threshold.empty() || r.threshold == s.threshold) &&
              (s.mode.empty() || r.mode == s.mode) &&
              (f.tasks.empty() || std::find(f.tasks.begin(), f.tasks.end(), r.task) != f.tasks.end()))
            groups[r.task][r.seed] = r.success_rate;
        std::vector<std::string> strata;
        for (const auto& [k, v] : groups) strata.push_back(k);
        const ScoreMatrix m = matrix_over(groups, strata);
        if (m.empty()) {
          dat << " NaN NaN NaN";
          continue;
        }
        ++found;
        Rng rng = root.child("demo_counts/" + s.method + "/" + std::to_string(n));
        const auto e = bootstrap_ci(m, kIqm, rng, in.reps);
        dat << " " << e.point << " " << e.low << " " << e.high;
      }
      dat << "\n";
    }
    if (!found) {
      std::string labels;
      for (size_t i = 0; i < f.series.size(); ++i)
        labels += (i == 0 ? "" : i + 1 == f.series.size() ? " or " : ", ") + f.series[i].label;
      out.gaps.push_back(name + ": no " + labels + " runs on clean data only");
      return;
    }
    const int most = *std::max_element(f.clean_counts.begin(), f.clean_counts.end());
    std::string lines;
    for (size_t i = 0; i < f.series.size(); ++i) {
      const int column = 2 + 3 * static_cast<int>(i);
      lines += (i == 0 ? "plot " + gnuplot_file(name + ".dat") : std::string(", ''")) + " using 1:" + std::to_string(column) +
               ":" + std::to_string(column + 1) + ":" + std::to_string(column + 2) + " with yerrorlines lw 2 title " +
               gnuplot_string(f.series[i].label);
    }
    const std::string body = "set title 'Success against the number of clean episodes'\nset xlabel 'clean episodes'\n"
                             "set ylabel 'success rate (IQM over runs x tasks, 95% CI)'\nset yrange [0:1.05]\nset xrange [0:" +
                             std::to_string(most + most / 10) + "]\nset key bottom right\nset grid\nset datafile missing 'NaN'\n" +
                             lines + "\n";
    if (plot(name, dat.str(), body)) out.figures.push_back({name, "Success against clean episodes", f.caption});
  }

  // Success along training per task: the seeds' mean, bars from the lowest to the highest seed.
  void curves() {
    std::set<std::string> curve_tasks;
    for (const auto& c : in.curves) curve_tasks.insert(c.task);
    for (const auto& task : curve_tasks) {
      const std::string name = figure_stem("curves_" + task);
      const CurveFigureText text = curve_figure_text(in.curves, task, name + ".dat");
      const std::string body = "set title " + gnuplot_string(task + ": success along training") +
                               "\nset xlabel 'training step'\n"
                               "set ylabel 'success rate'\nset yrange [0:1.05]\nset key outside right\nset grid\n" + text.plot + "\n";
      if (plot(name, text.data, body))
        out.figures.push_back({name, task + ": success along training",
                               "Success rate of the policy at each checkpoint (the EMA weights for the diffusion methods, the same "
                               "evaluation scenes as the final row): mean over seeds, bars from the lowest to the highest seed, "
                               "from cells/*.curve.csv. '(not flat)': the last three checkpoints' means span more than " +
                                   text::fixed(kFlatTolerance, 1) + "."});
    }
  }

  // Performance profiles, one per paper table, every method over the same strata.
  void profiles() {
    std::vector<double> taus;
    for (int i = 0; i <= 20; ++i) taus.push_back(i / 20.0);
    for (const auto& a : artefact_profiles(in.layout.paper_tables(), in.results, taus, in.seed)) {
      const std::string name = figure_stem("profiles_" + a.artefact);
      if (!a.gap.empty()) {
        out.gaps.push_back(name + ": " + a.gap);
        continue;
      }
      std::ostringstream dat;
      std::string plot_line;
      for (size_t b = 0; b < a.series.size(); ++b) {
        const auto& s = a.series[b];
        dat << "# " << s.label << " (" << s.runs << " runs x " << a.strata.size() << " strata)\n";
        for (const auto& p : s.points) dat << p.tau << " " << p.fraction.point << " " << p.fraction.low << " " << p.fraction.high << "\n";
        dat << "\n\n";
        const std::string idx = std::to_string(b), lc = std::to_string(b + 1);
        plot_line += std::string(plot_line.empty() ? "plot " : ", ") + gnuplot_file(name + ".dat") + " index " + idx +
                     " using 1:3:4 with filledcurves fs transparent solid 0.2 notitle lc " + lc + ", '' index " + idx +
                     " using 1:2 with lines lw 2 lc " + lc + " title " +
                     gnuplot_string(s.label + " (" + std::to_string(s.runs) + " runs)");
      }
      const std::string body = "set title " +
                               gnuplot_string(a.artefact + ": performance profiles over " + std::to_string(a.strata.size()) +
                                              " shared strata") +
                               "\nset xlabel 'success rate {/Symbol t}'\n"
                               "set ylabel 'fraction of runs with score > {/Symbol t}'\nset yrange [0:1.05]\nset key top right\nset grid\n" +
                               plot_line + "\n";
      if (plot(name, dat.str(), body))
        out.figures.push_back({name, a.artefact + ": performance profiles",
                               "rliable score distributions over the same " + std::to_string(a.strata.size()) +
                                   " task × setting strata of the " + a.artefact +
                                   " table for every method shown: fraction of runs with success rate > τ, with "
                                   "stratified-bootstrap 95% bands (runs resampled within each stratum, 2000 replicates)."});
    }
  }
};

}  // namespace

DrawnFigures draw_figures(const FigureInputs& in, std::vector<std::string>& files, std::vector<std::string>& notes) {
  DrawnFigures out;
  Drawing d{in, Rng(in.seed), files, notes, out};
  for (const auto& f : in.layout.figures) {
    if (f.kind == "filter_recall") d.filter_recall(f);
    else if (f.kind == "thresholds") d.thresholds(f);
    else if (f.kind == "demo_counts") d.demo_counts(f);
    else if (f.kind == "curves") d.curves();
    else if (f.kind == "profiles") d.profiles();
    else DSP_FAIL("internal: unknown figure kind '" << f.kind << "'");
  }
  return out;
}

// For the page's other sections (report/diagnosis_page.cpp): the same gnuplot run and quoting.
bool draw_gnuplot_figure(const std::string& gnuplot, const std::string& dir, const std::string& name, const std::string& data,
                         const std::string& body, std::vector<std::string>& files, std::vector<std::string>& notes) {
  return run_gnuplot(gnuplot, dir, figure_stem(name), data, body, files, notes);
}

std::string gnuplot_text(const std::string& s) {
  const std::string quoted = gnuplot_string(s);  // control characters already spaces, markup escaped
  return quoted.substr(1, quoted.size() - 2);
}

}  // namespace dspbench::report
