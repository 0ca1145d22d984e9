// dspbench ab: is method A above method B? Two results directories (or one twice), each side's
// runs matched by setting (task, N, Ñ, noise), and per setting an exact one-sided permutation
// test of the difference of mean success (report/stats.hpp permutation_test_greater): the
// decision rule of the suite's verdicts about the paper, with its false-alarm rate at most α.
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "benchmark/cli.hpp"
#include "benchmark/cli_numbers.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"
#include "core/method.hpp"
#include "core/profile.hpp"
#include "core/number_text.hpp"
#include "core/rng.hpp"
#include "report/results_table.hpp"
#include "report/stats.hpp"

namespace dspbench::cli {

namespace {

struct Side {
  std::vector<std::string> dirs;  // their runs are pooled (e.g. seeds 1-3 and seeds 4-5 of one configuration)
  std::string method, threshold, mode;  // threshold, mode empty: any (must be one per setting)
};

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') cell += '"', ++i;
      else if (c == '"') quoted = false;
      else cell += c;
    } else if (c == '"') quoted = true;
    else if (c == ',') cells.push_back(cell), cell.clear();
    else cell += c;
  }
  cells.push_back(cell);
  return cells;
}

// The profile columns of `method`'s rows in a results file (one value per column, or an error
// naming the column that varies), without the profile's name and seed list: two directories of
// one side pool their runs only when everything else the cell was trained with agrees.
std::map<std::string, std::string> configuration_of(const std::string& dir, const std::string& method,
                                                    const std::string& flag) {
  const std::string path = dir + "/results.csv";
  std::istringstream in(file_format::read_sealed(path, "results"));
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = split_csv_line(line);
  std::map<std::string, std::string> out;
  while (std::getline(in, line)) {
    const std::vector<std::string> row = split_csv_line(line);
    std::string row_method;
    for (size_t i = 0; i < header.size() && i < row.size(); ++i)
      if (header[i] == "method") row_method = row[i];
    if (row_method != method) continue;
    for (size_t i = 0; i < header.size() && i < row.size(); ++i) {
      const std::string& name = header[i];
      if (name.rfind("profile.", 0) != 0 || name == "profile.seeds") continue;
      const auto [it, fresh] = out.emplace(name, row[i]);
      DSP_DEMAND(fresh || it->second == row[i], flag << ": '" << path << "' has " << method << " rows with " << name << " = '"
                                                      << it->second << "' and '" << row[i] << "'");
    }
  }
  return out;
}

using Setting = std::tuple<std::string, int, int, std::string>;  // task, N, Ñ, noise

std::string setting_text(const Setting& s) {
  return std::get<0>(s) + " (" + std::to_string(std::get<1>(s)) + "," + std::to_string(std::get<2>(s)) + ") " + std::get<3>(s);
}

// Setting → seed → score of the side's rows; a setting with two readings of the side's method
// (another threshold or mode) is an error unless the side names one.
std::map<Setting, std::map<uint64_t, double>> runs_of(const Side& side, const std::string& flag) {
  std::map<Setting, std::map<uint64_t, double>> out;
  std::map<Setting, std::string> reading;
  std::map<std::string, std::string> first_configuration;
  for (const std::string& dir : side.dirs) {
  if (side.dirs.size() > 1) {
    const auto configuration = configuration_of(dir, side.method, flag);
    if (first_configuration.empty()) first_configuration = configuration;
    // The first column (in name order) where the two differ. A column one of them lacks was added
    // after it was written, when its reading did not exist yet: it ran the column's default.
    std::set<std::string> names;
    for (const auto& kv : configuration) names.insert(kv.first);
    for (const auto& kv : first_configuration) names.insert(kv.first);
    std::map<std::string, std::string> defaults;
    for (const auto& [name, value] : describe_profile(Profile{})) defaults[name] = value;
    // A row's value of `name`: its column, else the default for a column written after it; none
    // for a column that is not a profile column of this build.
    const auto effective = [&](const std::map<std::string, std::string>& c, const std::string& name) -> std::string {
      const auto it = c.find(name);
      if (it != c.end()) return it->second;
      const auto d = defaults.find(name);
      return d != defaults.end() ? d->second : std::string("\x01");
    };
    const auto shown = [&](const std::map<std::string, std::string>& c, const std::string& name) {
      const std::string v = effective(c, name);
      if (v == "\x01") return std::string("(no such column)");
      return c.count(name) ? v : v + " (the default; no such column)";
    };
    for (const std::string& name : names) {
      const std::string a = effective(configuration, name), b = effective(first_configuration, name);
      if (a == b && a != "\x01") continue;
      const std::string value = shown(configuration, name), first = shown(first_configuration, name);
      DSP_FAIL(flag << ": '" << dir << "' trained " << side.method << " with " << name << " = '" << value << "', '"
                    << side.dirs.front() << "' with '" << first << "'; only runs of one configuration are pooled");
    }
  }
  const auto rows = report::read_results(dir + "/results.csv");
  bool any_method = false;
  for (const auto& r : rows) {
    if (r.method != side.method || r.filter_clean) continue;
    any_method = true;
    if (!side.threshold.empty() && r.threshold != side.threshold) continue;
    if (!side.mode.empty() && r.mode != side.mode) continue;
    const Setting s{r.task, r.clean, r.perturbed, r.noise};
    const std::string this_reading = r.threshold + "/" + r.mode;
    const auto [it, fresh] = reading.emplace(s, this_reading);
    DSP_DEMAND(fresh || it->second == this_reading,
               flag << ": '" << dir << "/results.csv' has " << side.method << " with threshold/mode " << it->second
                    << " and " << this_reading << " for " << setting_text(s) << "; name one with " << flag
                    << "-threshold and " << flag << "-mode");
    DSP_DEMAND(out[s].emplace(r.seed, r.success_rate).second,
               flag << ": seed " << r.seed << " of " << side.method << " on " << setting_text(s) << " is in '" << dir
                    << "/results.csv' and in an earlier " << flag << " directory (or twice in it)");
  }
  DSP_DEMAND(any_method, flag << ": '" << dir << "/results.csv' has no rows of method '" << side.method << "'");
  }
  return out;
}

std::string fixed2(double x) { return text::fixed(x, 2); }

std::string range_text(const std::map<uint64_t, double>& runs) {
  double lo = 1e300, hi = -1e300, sum = 0;
  for (const auto& [seed, v] : runs) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    sum += v;
  }
  return fixed2(sum / static_cast<double>(runs.size())) + " [" + fixed2(lo) + ", " + fixed2(hi) + "]";
}

}  // namespace

Subcommand add_ab(CLI::App& app) {
  struct Args {
    Side a, b;
    double alpha = 0.05;
    uint64_t seed = 0;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  auto* sub = app.add_subcommand(
      "ab", "Is method A above method B? Per setting, an exact one-sided permutation test of mean success");
  sub->add_option("--a", args->a.dirs,
                  "Results directory of side A (with results.csv); repeat it to pool the runs of one configuration "
                  "(e.g. seeds 1-3 and 4-5)")->required();
  sub->add_option("--a-method", args->a.method, "Method of side A (e.g. dsp)")->required();
  sub->add_option("--a-threshold", args->a.threshold, "Only A's rows with this threshold");
  sub->add_option("--a-mode", args->a.mode, "Only A's rows with this mode");
  sub->add_option("--b", args->b.dirs, "Results directory of side B (may be A's; repeatable as --a)")->required();
  sub->add_option("--b-method", args->b.method, "Method of side B (e.g. dp)")->required();
  sub->add_option("--b-threshold", args->b.threshold, "Only B's rows with this threshold");
  sub->add_option("--b-mode", args->b.mode, "Only B's rows with this mode");
  add_number(sub, "--alpha", args->alpha, "Level of the test: A > B when p <= alpha", 0.0, 1.0);
  add_number(sub, "--seed", args->seed, "Seed of the Monte Carlo splits (only beyond 2e6 splits)");
  sub->add_flag("--json", args->json, "One JSON object per setting");
  return {sub, [args] {
            DSP_DEMAND(args->alpha > 0 && args->alpha < 1, "--alpha must be in (0, 1), got " << args->alpha);
            const auto a = runs_of(args->a, "--a"), b = runs_of(args->b, "--b");
            Rng rng(derive_seed(args->seed, "ab"));
            nlohmann::json out = nlohmann::json::array();
            std::ostringstream text;
            const auto dirs = [](const Side& side) {
              std::string out;
              for (const auto& d : side.dirs) out += (out.empty() ? "" : " + ") + d;
              return out;
            };
            text << "A: " << args->a.method << " in " << dirs(args->a) << "\nB: " << args->b.method << " in " << dirs(args->b)
                 << "\nTest: exact one-sided permutation test of mean(A) - mean(B) over every split of the pooled runs;"
                    " A > B when p <= " << args->alpha << " (false-alarm rate at most " << args->alpha << ").\n";
            text << "setting | A runs | A mean [min, max] | B runs | B mean [min, max] | A - B | p | smallest p possible | verdict\n";
            int matched = 0;
            for (const auto& [setting, a_runs] : a) {
              const auto found = b.find(setting);
              if (found == b.end()) continue;
              ++matched;
              std::vector<double> xa, xb;
              for (const auto& [seed, v] : a_runs) xa.push_back(v);
              for (const auto& [seed, v] : found->second) xb.push_back(v);
              const report::PermutationTest t = report::permutation_test_greater(xa, xb, rng);
              const std::string verdict = t.p <= args->alpha ? "A > B"
                                          : t.min_p > args->alpha
                                              ? "cannot be shown with " + std::to_string(xa.size()) + " and " +
                                                    std::to_string(xb.size()) + " runs"
                                              : "not shown";
              text << setting_text(setting) << " | " << xa.size() << " | " << range_text(a_runs) << " | " << xb.size()
                   << " | " << range_text(found->second) << " | " << (t.difference >= 0 ? "+" : "") << fixed2(t.difference)
                   << " | " << text::fixed(t.p, 3) << (t.exact ? "" : " (Monte Carlo)") << " | " << text::fixed(t.min_p, 3)
                   << " | " << verdict << "\n";
              out.push_back({{"task", std::get<0>(setting)}, {"clean", std::get<1>(setting)},
                             {"perturbed", std::get<2>(setting)}, {"noise", std::get<3>(setting)},
                             {"a_runs", xa.size()}, {"b_runs", xb.size()}, {"a", xa}, {"b", xb},
                             {"difference", t.difference}, {"p", t.p}, {"min_p", t.min_p}, {"exact", t.exact},
                             {"verdict", verdict}});
            }
            DSP_DEMAND(matched > 0, "no setting (task, N, N~, noise) has runs of both " << args->a.method << " in '"
                                                                                       << dirs(args->a) << "' and "
                                                                                       << args->b.method << " in '"
                                                                                       << dirs(args->b) << "'");
            const std::string s = args->json ? out.dump(1) + "\n" : text.str();
            std::fputs(s.c_str(), stdout);
            return 0;
          }};
}

}  // namespace dspbench::cli
