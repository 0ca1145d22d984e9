// What the paper's own numbers say about the paper: settings printed twice with different values,
// and how its headline gains come out of its tables (reported.csv).
#include <cmath>
#include <cstdio>
#include <tuple>

#include "core/number_text.hpp"
#include "report/claims.hpp"

namespace dspbench::report {

namespace {
std::string pct(double g) {
  char b[64];
  std::snprintf(b, sizeof b, "%+.1f %%", 100 * g);
  return b;
}
}  // namespace

std::vector<std::string> paper_inconsistencies(const std::map<std::string, PaperValue>& reported) {
  std::vector<std::string> out;
  auto get = [&](const std::string& t, const std::string& r, const std::string& c) -> std::string {
    const auto it = reported.find(reported_key(t, r, c));
    return it == reported.end() ? "" : it->second.value + (it->second.ci.empty() ? "" : " (±" + it->second.ci + ")");
  };
  auto number = [&](const std::string& t, const std::string& r, const std::string& c, double& v) {
    const auto it = reported.find(reported_key(t, r, c));
    if (it == reported.end() || it->second.value == "--" || it->second.value.empty()) return false;
    v = std::stod(it->second.value);
    return true;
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
  // The headline gains, recomputed from the paper's own noise_types table both ways: pooled over
  // cells, and per task then averaged.
  for (const auto& [cols, claim, label] :
       {std::tuple{std::vector<std::string>{"Gaussian", "Poisson", "Uniform"}, 31, "action-level"},
        {std::vector<std::string>{"Type1", "Type2", "Type3"}, 28, "trajectory-level"}}) {
    double sd = 0, sp = 0, per_task = 0;
    int cells = 0, tasks = 0;
    for (const auto& task : paper_manipulation_tasks()) {
      double td = 0, tp = 0;
      for (const auto& col : cols) {
        double d, p;
        if (!number("noise_types", task, col + "/DSP", d) || !number("noise_types", task, col + "/Perturbed", p)) continue;
        td += d, tp += p, ++cells;
      }
      if (tp > 0) per_task += td / tp - 1, ++tasks;
      sd += td, sp += tp;
    }
    if (!cells || !tasks || sp <= 0) continue;
    const double pooled = sd / sp - 1, averaged = per_task / tasks;
    const bool pooled_fits = std::lround(100 * pooled) == claim, averaged_fits = std::lround(100 * averaged) == claim;
    out.push_back(std::string("The text's +") + std::to_string(claim) + " % (" + label + ") is a relative gain of the paper's " +
                  "noise_types table: mean(DSP) / mean(Perturbed) − 1 pooled over its " + std::to_string(cells) +
                  " cells gives " + pct(pooled) + ", the per-task ratio of means averaged over " + std::to_string(tasks) +
                  " tasks " + pct(averaged) + "; " +
                  (pooled_fits && !averaged_fits   ? "the text's figure is the pooled one."
                   : averaged_fits && !pooled_fits ? "the text's figure is the per-task average."
                                                   : "the text does not say which.") +
                  " The two headline figures use different aggregations, and the text names neither; the claim check "
                  "uses the one that gives each figure.");
  }
  {
    double d, x;
    if (number("baselines", "BiPegTransfer", "DSP", d) && number("baselines", "BiPegTransfer", "DEX", x) && x > 0)
      out.push_back("The text's +355 % on BiPegTransfer is DSP " + text::fixed(d, 2) + " / DEX " + text::fixed(x, 2) + " − 1 = " + pct(d / x - 1) +
                    " in the baselines table (a relative gain, truncated rather than rounded).");
  }
  // ... and the Aggregate rows of mixes, read the same relative way.
  for (const std::string level : {"Action", "Trajectory"}) {
    std::string parts;
    for (const std::string mix : {"(15,15)", "(25,25)", "(15,35)"}) {
      double d, p;
      if (!number("mixes", "Aggregate", level + "/" + mix + "/DSP", d) || !number("mixes", "Aggregate", level + "/" + mix + "/Perturbed", p) || p <= 0)
        continue;
      parts += (parts.empty() ? "" : ", ") + mix + " " + pct(d / p - 1);
    }
    if (!parts.empty())
      out.push_back("mixes, Aggregate row, " + level + "-level (" +
                    (level == "Action" ? "Gaussian only" : "one trajectory type, not named") + "): DSP / Perturbed − 1 is " + parts + ", against the text's " + (level == "Action" ? "+31 %" : "+28 %") +
                    " over all " + (level == "Action" ? "action" : "trajectory") + "-level noises.");
  }
  out.push_back("The text uses μ̂ for action-level and μ̂−σ̂ for trajectory-level runs; the tables do not say which "
                "threshold each cell used (the suite follows the text).");
  out.push_back("filter_modes and mixes do not name the trajectory-level perturbation type. Their (25,25) trajectory "
                "values equal noise_types' Type 1 (value and ±) for five tasks and Type 2 for PegTransfer (0.83 ± .10 "
                "Perturbed, 0.61 ± .09 online DSP), so the suite runs Type 2 for PegTransfer there and Type 1 elsewhere "
                "(grids/paper.toml, trajectory_type).");
  return out;
}

const std::vector<std::string>& paper_manipulation_tasks() {
  static const std::vector<std::string> tasks = {"NeedleReach",   "GauzeRetrieve", "NeedlePick",
                                                 "PegTransfer",   "NeedleRegrasp", "BiPegTransfer"};
  return tasks;
}

}  // namespace dspbench::report
