// The page's "Filter diagnosis" section: per DSP setting, a table of its stage-2 windows, δ per
// set in the last window, which clean samples were dropped (by event, by dimension) and two
// figures (log10 δ per set; the clean drop rate by episode step).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/file_format.hpp"
#include "core/number_text.hpp"
#include "report/figures.hpp"
#include "report/filter_diagnosis.hpp"

namespace dspbench::report {

namespace {

constexpr const char* kDash = "–";

std::string fraction(double x) { return std::isfinite(x) ? text::fixed(x, 2) : kDash; }
std::string sig3(double x) {
  if (std::isnan(x)) return kDash;
  if (std::isinf(x)) return x < 0 ? "−∞" : "∞";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", x);
  return buffer;
}
std::string count(double x) { return std::isfinite(x) ? text::fixed(x, 0) : kDash; }

// "0.54 [0.51–0.57]" over the runs; the bracket only when the runs differ.
std::string spread_html(const Spread& s, std::string (*format)(double)) {
  if (s.n == 0) return kDash;
  std::string out = format(s.mean);
  if (s.n > 1 && format(s.min) != format(s.max)) out += " <small>[" + format(s.min) + "–" + format(s.max) + "]</small>";
  return out;
}

std::string set_label(const std::string& set) {
  if (set == "D") return "D (clean set)";
  if (set == "Dtilde_clean") return "D̃, clean samples";
  return "D̃, perturbed samples";
}
std::string event_label(const std::string& event) {
  if (event == "jaw_change") return "jaw change (the expert's jaw command changes sign)";
  if (event == "waypoint_switch") return "waypoint switch (without a jaw change)";
  if (event == "neither") return "neither";
  return "unknown (a dataset without expert events)";
}

std::string runs_text(int n) { return std::to_string(n) + (n == 1 ? " run" : " runs"); }

// The histogram bins' centres in log10 δ (the end bins drawn as one bin wide beyond −5 and 1).
double bin_centre(int b) { return kDiagnosisHistLow + kDiagnosisHistWidth * (b - 1) + kDiagnosisHistWidth / 2; }

struct FigureOut {
  std::string name, title, caption;
};

bool delta_figure(const DiagnosisGroup& g, const std::string& name, const std::string& gnuplot, const std::string& dir,
                  std::vector<std::string>& files, std::vector<std::string>& notes, FigureOut& fig) {
  std::ostringstream dat;
  dat << "# log10 delta bin centre, then each set's fraction of its samples in the bin (last window of each of " << g.runs
      << " runs, pooled): D Dtilde_clean Dtilde_perturbed\n";
  std::vector<double> totals;
  for (const auto& set : diagnosis_sets()) {
    double t = 0;
    for (double c : g.last_hist.at(set)) t += c;
    totals.push_back(t);
  }
  for (int b = 0; b < kDiagnosisHistBins; ++b) {
    dat << text::shortest(bin_centre(b));
    for (size_t s = 0; s < diagnosis_sets().size(); ++s) {
      const double c = g.last_hist.at(diagnosis_sets()[s])[static_cast<size_t>(b)];
      dat << " " << (totals[s] > 0 ? text::fixed(c / totals[s], 6) : std::string("NaN"));
    }
    dat << "\n";
  }
  std::string plot;
  const char* colours[] = {"#1f77b4", "#2ca02c", "#d62728"};
  for (size_t s = 0; s < diagnosis_sets().size(); ++s) {
    if (totals[s] <= 0) continue;
    plot += std::string(plot.empty() ? "plot '" + name + ".dat'" : ", ''") + " using 1:" + std::to_string(s + 2) +
            " with histeps lw 2 lc rgb '" + colours[s] + "' title '" +
            gnuplot_text(set_label(diagnosis_sets()[s]) + " (" + count(totals[s]) + ")") + "'";
  }
  if (plot.empty()) return false;
  std::string body = "set title '" + gnuplot_text(g.label() + ": log10 δ in the last window") + "'\n" +
                     "set xlabel 'log10 δ (end bins: below −5, 1 and above)'\nset ylabel 'fraction of the set'\n"
                     "set xrange [-5.5:1.5]\nset yrange [0:*]\nset key top left\nset grid\nset datafile missing 'NaN'\n";
  if (std::isfinite(g.last_gamma.mean) && g.last_gamma.mean > 0) {
    const std::string x = text::fixed(std::clamp(std::log10(g.last_gamma.mean), -5.25, 1.25), 4);
    body += "set arrow from " + x + ", graph 0 to " + x + ", graph 1 nohead dt 2 lw 2 lc rgb '#444444'\n" +
            "set label '" + gnuplot_text("mean γ " + sig3(g.last_gamma.mean)) + "' at " + x +
            ", graph 0.95 left offset 0.5,0\n";
  }
  body += plot + "\n";
  if (!draw_gnuplot_figure(gnuplot, dir, name, dat.str(), body, files, notes)) return false;
  fig = {name, g.label() + ": δ per set",
         "Histogram of log10 δ (bins of 0.25) in each run's last window, pooled over " + runs_text(g.runs) +
             ", each set as a fraction of its own samples (their number in the legend); the dashed line is the window's "
             "mean γ. Where the red curve lies right of the green one, a threshold on δ can tell perturbed from clean; "
             "where they overlap, it cannot."};
  return true;
}

bool drops_figure(const DiagnosisGroup& g, const std::string& name, const std::string& gnuplot, const std::string& dir,
                  std::vector<std::string>& files, std::vector<std::string>& notes, FigureOut& fig) {
  if (g.clean_scored <= 0) return false;
  std::ostringstream dat;
  dat << "# episode step, clean droppable samples scored, dropped, drop rate (pooled over stage 2 and " << g.runs << " runs)\n";
  for (const auto& row : g.by_step)
    dat << row.key << " " << count(row.scored) << " " << count(row.dropped) << " "
        << (std::isfinite(row.drop_rate) ? text::fixed(row.drop_rate, 6) : std::string("NaN")) << "\n";
  const double overall = g.clean_dropped / g.clean_scored;
  double most = 0;  // the counts' axis is scaled to keep their boxes in the lower third, under the rate
  for (const auto& row : g.by_step) most = std::max(most, row.scored);
  const std::string body =
      "set title '" + gnuplot_text(g.label() + ": clean samples dropped by episode step") + "'\n" +
      "set xlabel 'step within the episode'\nset ylabel 'drop rate of clean samples'\nset y2label 'clean samples scored'\n"
      "set yrange [0:*]\nset y2range [0:" + text::fixed(3 * std::max(most, 1.0), 0) + "]\nset ytics nomirror\nset y2tics\n"
      "set key top right\nset grid\n"
      "set style fill solid 0.25 noborder\nset datafile missing 'NaN'\n"
      "plot '" + name + ".dat' using 1:2 axes x1y2 with boxes lc rgb '#bbbbbb' title 'scored', '' using 1:4 with linespoints "
      "lw 2 pt 7 ps 0.6 lc rgb '#d62728' title 'drop rate', " + text::fixed(overall, 6) +
      " with lines dt 2 lc rgb '#444444' title '" + gnuplot_text("overall " + fraction(overall)) + "'\n";
  if (!draw_gnuplot_figure(gnuplot, dir, name, dat.str(), body, files, notes)) return false;
  fig = {name, g.label() + ": clean drops by episode step",
         "Drop rate (dropped ÷ scored) of the clean samples the filter could drop, by their step within the episode, pooled "
         "over every stage-2 window of " + runs_text(g.runs) + "; grey: how many were scored at each step. A filter that "
         "drops clean samples only at some steps (the grasp, the lift) takes away exactly what the policy must learn there."};
  return true;
}

void windows_table(std::ostringstream& h, const DiagnosisGroup& g) {
  const std::vector<size_t> shown = shown_windows(g.windows.size());
  h << "<div class=\"scroll\"><table class=\"diagnosis\"><caption>Per stage-2 window (" << shown.size() << " of "
    << g.windows.size() << " shown; every window in tables/filter_diagnosis.csv): mean over the runs with that window, "
       "[min–max] over them.</caption>\n<thead><tr><th>step</th><th>runs</th><th>droppable</th><th>perturbed share</th>"
       "<th>AUROC</th><th>AP</th><th>γ</th><th>γ recall</th><th>γ precision</th><th>best-F1 cut</th>"
       "<th>best-F1 recall</th><th>best-F1 precision</th><th>γ accuracy</th><th>best accuracy</th></tr></thead>\n<tbody>\n";
  for (size_t i : shown) {
    const DiagnosisWindowSummary& w = g.windows[i];
    const auto& s = w.summary;
    h << "<tr><td>" << w.step << "</td><td>" << w.runs << "</td><td>" << spread_html(s.at("n_droppable"), count) << "</td><td>"
      << spread_html(s.at("perturbed_share"), fraction) << "</td><td>" << spread_html(s.at("auroc"), fraction) << "</td><td>"
      << spread_html(s.at("average_precision"), fraction) << "</td><td>" << spread_html(s.at("gamma_mean"), sig3) << "</td><td>"
      << spread_html(s.at("gamma_recall"), fraction) << "</td><td>" << spread_html(s.at("gamma_precision"), fraction)
      << "</td><td>" << spread_html(s.at("best_f1_threshold"), sig3) << "</td><td>"
      << spread_html(s.at("best_f1_recall"), fraction) << "</td><td>" << spread_html(s.at("best_f1_precision"), fraction)
      << "</td><td>" << spread_html(s.at("gamma_accuracy"), fraction) << "</td><td>"
      << spread_html(s.at("best_accuracy_accuracy"), fraction) << "</td></tr>\n";
  }
  h << "</tbody></table></div>\n";
}

void delta_table(std::ostringstream& h, const DiagnosisGroup& g) {
  h << "<table class=\"diagnosis\"><caption>δ in each run's last window: each statistic's mean over the " << runs_text(g.runs)
    << "; mean γ there " << spread_html(g.last_gamma, sig3) << ".</caption>\n<thead><tr><th>set</th>";
  for (const auto& stat : diagnosis_delta_stats()) h << "<th>" << stat << "</th>";
  h << "</tr></thead>\n<tbody>\n";
  for (const auto& set : diagnosis_sets()) {
    h << "<tr><td class=\"l\">" << set_label(set) << "</td>";
    for (const auto& stat : diagnosis_delta_stats()) {
      const Spread& s = g.last_delta.at(set).at(stat);
      h << "<td>" << (stat == "n" ? count(s.mean) : sig3(s.mean)) << "</td>";
    }
    h << "</tr>\n";
  }
  h << "</tbody></table>\n";
}

void event_table(std::ostringstream& h, const DiagnosisGroup& g) {
  h << "<table class=\"diagnosis\"><caption>The clean samples the filter could drop, by what the expert did at them, pooled "
       "over every window of every run: "
    << count(g.clean_dropped) << " of " << count(g.clean_scored) << " dropped (drop rate "
    << fraction(g.clean_scored > 0 ? g.clean_dropped / g.clean_scored : NAN)
    << "). Enrichment = the event's share of the dropped ÷ its share of the scored: 1 = dropped as often as any clean "
       "sample, above 1 = the filter singles it out.</caption>\n<thead><tr><th>event</th><th>scored</th><th>dropped</th>"
       "<th>drop rate</th><th>share of scored</th><th>share of dropped</th><th>enrichment</th></tr></thead>\n<tbody>\n";
  for (const auto& row : g.by_event)
    h << "<tr><td class=\"l\">" << event_label(row.key) << "</td><td>" << count(row.scored) << "</td><td>" << count(row.dropped)
      << "</td><td>" << fraction(row.drop_rate) << "</td><td>" << fraction(row.scored_share) << "</td><td>"
      << fraction(row.dropped_share) << "</td><td>" << fraction(row.ratio) << "</td></tr>\n";
  h << "</tbody></table>\n";
}

void dim_table(std::ostringstream& h, const DiagnosisGroup& g) {
  h << "<table class=\"diagnosis\"><caption>Each action dimension's share of the squared error of the clean droppable samples "
       "(normalised action units, every dimension, whatever δ weighs), among all scored and among the dropped; pooled over "
       "windows, each window's share weighted by its number of samples. Ratio above 1: the dimension's errors are what "
       "got these samples dropped."
    << (g.jaw_dims_known ? std::string() : " Which dimension commands a jaw is not known for " + html_escape(g.task) + ".")
    << "</caption>\n<thead><tr><th>dimension</th><th>share among scored</th><th>share among dropped</th><th>ratio</th></tr>"
       "</thead>\n<tbody>\n";
  for (const auto& row : g.by_dim)
    h << "<tr><td>" << row.key << (row.label.empty() ? "" : " (" + row.label + ")") << "</td><td>" << fraction(row.scored_share)
      << "</td><td>" << fraction(row.dropped_share) << "</td><td>" << fraction(row.ratio) << "</td></tr>\n";
  h << "</tbody></table>\n";
}

}  // namespace

DiagnosisSection diagnosis_section(const std::vector<DiagnosisGroup>& groups, const std::string& gnuplot,
                                   const std::string& fig_dir, const std::string& fig_href, std::vector<std::string>& files,
                                   std::vector<std::string>& notes) {
  DiagnosisSection out;
  std::ostringstream h;
  h << "<h2 id=\"diagnosis\">Filter diagnosis</h2>\n"
       "<p>What DSP's stage-2 filter did, per setting over its seeds, from each cell's <code>cells/&lt;key&gt;.diagnosis.csv"
       "</code>; per window in <a href=\"tables/filter_diagnosis.csv\">tables/filter_diagnosis.csv</a>, the pooled drops in "
       "<a href=\"tables/filter_diagnosis_drops.csv\">tables/filter_diagnosis_drops.csv</a>. δ = ‖â − a‖² is a sample's "
       "action error under the policy being trained; the filter drops a droppable sample when δ exceeds γ. A window is a "
       "filter-log window of stage 2 (step: the stage-2 step it ends at); offline, step 0 is the one scoring pass. The "
       "droppable samples are D̃'s (and D's, where D is filtered too); <i>perturbed</i> is D̃'s ground-truth label. DSP "
       "cells without D̃ (nothing to drop) are left out.</p>\n<ul class=\"explain\">\n"
       "<li><b>AUROC</b>: the chance that a perturbed sample has a larger δ than a clean droppable one (ties count half). "
       "AUROC 0.5 = δ is no better than chance at telling perturbed from clean samples; 1 = some cut on δ separates them.</li>\n"
       "<li><b>AP</b> (average precision): the mean over the perturbed samples of the precision at their rank by δ; chance "
       "level is the <i>perturbed share</i> of the droppable samples.</li>\n"
       "<li><b>γ recall</b>: the share of the perturbed samples that γ dropped; <b>γ precision</b>: the share of the dropped "
       "samples that were perturbed (γ: the window's mean threshold).</li>\n"
       "<li><b>best-F1 cut</b>: the single cut on δ that maximises F1 over the window's droppable samples, with hindsight "
       "(the labels known; −∞: dropping every droppable sample); its recall and precision are what a perfectly tuned "
       "threshold on this δ reaches. The gap from "
       "γ's to the best cut's is what the threshold rule loses; the gap from the best cut's to 1, what δ itself loses.</li>\n"
       "<li><b>γ accuracy</b>: the share of droppable samples γ got right (perturbed dropped, clean kept), against the "
       "<b>best accuracy</b> any single cut reaches (which may be to drop nothing: then it is the clean share).</li>\n"
       "</ul>\n";
  if (groups.empty()) h << "<p>No DSP cells with D̃ in these results: nothing to diagnose.</p>\n";
  if (gnuplot.empty()) h << "<p>gnuplot was not found when this page was made: no diagnosis figures.</p>\n";
  if (groups.size() > 1) {
    h << "<p class=\"files\">Settings:";
    for (size_t i = 0; i < groups.size(); ++i)
      h << (i ? " · " : " ") << "<a href=\"#diagnosis-" << i << "\">" << html_escape(groups[i].label()) << "</a>";
    h << "</p>\n";
  }
  for (size_t i = 0; i < groups.size(); ++i) {
    const DiagnosisGroup& g = groups[i];
    const std::string id = "diagnosis-" + std::to_string(i);
    h << "<section class=\"diagnosis\" id=\"" << id << "\"><h3>" << html_escape(g.label()) << " — " << runs_text(g.runs)
      << " diagnosed</h3>\n";
    for (const auto& m : g.missing)
      h << "<p class=\"note\">" << runs_text(m.second) << ": " << html_escape(m.first) << ".</p>\n";
    if (g.runs == 0) {
      h << "</section>\n";
      continue;
    }
    windows_table(h, g);
    delta_table(h, g);
    event_table(h, g);
    dim_table(h, g);
    if (!gnuplot.empty()) {
      const std::string stem = "diagnosis_" + std::to_string(i);  // chosen here, never from data
      FigureOut figs[2];
      const bool drawn[2] = {delta_figure(g, stem + "_delta", gnuplot, fig_dir, files, notes, figs[0]),
                             drops_figure(g, stem + "_drops", gnuplot, fig_dir, files, notes, figs[1])};
      for (int f = 0; f < 2; ++f) {
        if (!drawn[f]) continue;
        ++out.figures;
        h << "<figure id=\"figure-" << figs[f].name << "\"><img src=\"" << fig_href << "/" << figs[f].name << ".png\" alt=\""
          << html_escape(figs[f].title) << "\"><figcaption><b>" << html_escape(figs[f].title) << ".</b> "
          << html_escape(figs[f].caption) << " <a href=\"" << fig_href << "/" << figs[f].name
          << ".pdf\">PDF</a></figcaption></figure>\n";
      }
    }
    h << "</section>\n";
  }
  out.html = h.str();
  return out;
}

}  // namespace dspbench::report
