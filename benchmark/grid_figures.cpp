#include "benchmark/grid_figures.hpp"

#include <map>
#include <set>
#include <tuple>

#include "core/error.hpp"
#include "core/text.hpp"
#include "data/action_noise.hpp"
#include "dsp/thresholds/thresholds.hpp"

namespace dspbench {

namespace {
using namespace grid_keys;

// Each kind's keys besides `kind`, the ones it needs, and its file stem.
struct FigureKind {
  std::set<std::string> keys, needs;
  std::string name;  // default file stem ("{task}": a figure per task); empty: no `name` key
};
const std::map<std::string, FigureKind>& figure_kinds() {
  static const std::map<std::string, FigureKind> kinds = {
      {"filter_recall",
       {{"name", "caption", "tasks", "noises", "method", "mode", "mix", "threshold"},
        {"caption", "tasks", "noises", "method", "mix"},
        "filter_{task}"}},
      {"thresholds",
       {{"name", "caption", "tasks", "noises", "method", "mode", "mix", "thresholds"},
        {"caption", "tasks", "noises", "method", "mix", "thresholds"},
        "thresholds_{task}"}},
      {"demo_counts", {{"name", "caption", "tasks", "clean", "series"}, {"caption", "clean", "series"}, "demo_counts"}},
      {"curves", {{}, {}, ""}},
      {"profiles", {{}, {}, ""}},
  };
  return kinds;
}

// The figure's method: one with a filter (the figure selects its rows by mode and threshold).
const MethodEntry& filtering_method(const toml::table& t, const std::string& kind, const std::string& source) {
  const MethodEntry& m = method_of(t, "method", source);
  DSP_DEMAND(m.filters, toml_line(source, *t.get("method")) << ": a " << kind << " figure needs a method with a filter; '"
                                                            << m.name << "' has none");
  return m;
}

// A line of a demo_counts figure ([[figure.series]]).
report::FigureSeries series_of(const toml::table& t, const std::string& source) {
  demand_keys(t, {"method", "label", "mode", "threshold"}, "series", source);
  demand_present(t, "method", "a series", source);
  const MethodEntry& m = method_of(t, "method", source);
  report::FigureSeries s;
  s.method = m.name;
  s.label = label_of(t, "label", source, m.label_for(0));
  if (!m.filters) {
    for (const char* key : {"mode", "threshold"})
      DSP_DEMAND(!t.get(key), toml_line(source, *t.get(key)) << ": '" << key << "' applies to a method with a filter; '"
                                                             << m.name << "' has none");
    return s;
  }
  s.mode = name_of(t, "mode", source, modes_known(), "mode", "online");
  s.threshold = threshold_of(t, "threshold", source).of("none");  // clean data: no noise
  return s;
}

report::FigureSpec figure_of(const toml::table& t, const std::string& source, const Sets& sets,
                             const std::vector<std::string>& known_tasks) {
  std::vector<std::string> kind_names;
  for (const auto& k : figure_kinds()) kind_names.push_back(k.first);
  demand_present(t, "kind", "a [[figure]]", source);
  report::FigureSpec f;
  f.kind = name_of(t, "kind", source, kind_names, "figure kind", "");
  const FigureKind& kind = figure_kinds().at(f.kind);
  std::set<std::string> keys = kind.keys;
  keys.insert("kind");
  demand_keys(t, keys, f.kind + " figure", source);
  for (const auto& key : kind.needs) demand_present(t, key.c_str(), "a " + f.kind + " figure", source);
  f.name = toml_string(t, "name", source, kind.name);
  f.caption = caption_of(t, "caption", source, "");
  f.tasks = tasks_of(t, "tasks", source, sets, known_tasks);
  if (f.kind == "filter_recall" || f.kind == "thresholds") {
    const MethodEntry& m = filtering_method(t, f.kind, source);
    f.method = m.name;
    f.mode = name_of(t, "mode", source, modes_known(), "mode", "online");
    std::tie(f.clean, f.perturbed) = mix_of(t, "mix", source);
    f.method_label = m.label_for(f.perturbed);
    const report::ThresholdChoice threshold = threshold_of(t, "threshold", source);
    for (const auto& n : names_of(t, "noises", source, noise_names(), "noise", {}))
      f.noises.push_back({n, noise_label(n), f.kind == "filter_recall" ? threshold.of(n) : std::string(), trajectory_type(n) > 0});
    f.thresholds = names_of(t, "thresholds", source, thresholds::threshold_names(), "threshold", {});
  } else if (f.kind == "demo_counts") {
    f.clean_counts = counts_of(t, "clean", source);
    for_each_table(t, "series", source, [&](const toml::table& s) { f.series.push_back(series_of(s, source)); });
  }
  if (kind.name.empty()) return f;  // curves, profiles: a figure per task or table, named by it
  // The name becomes figures/<name>.{dat,gp,png,pdf}; a figure per task has one per task.
  const bool per_task = f.kind == "filter_recall" || f.kind == "thresholds";
  const std::string stem = per_task ? text::replace_all(f.name, "{task}", "T") : f.name;
  const toml::node& name_at = t.get("name") ? *t.get("name") : static_cast<const toml::node&>(t);
  DSP_DEMAND(!per_task || f.tasks.size() < 2 || f.name.find("{task}") != std::string::npos,
             toml_line(source, name_at) << ": figure name '" << f.name << "' needs {task}: the figure is drawn per task");
  DSP_DEMAND(!stem.empty() && stem.size() <= 64 &&
                 stem.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") == std::string::npos,
             toml_line(source, name_at) << ": figure name '" << f.name
                                        << "' must be 1-64 letters, digits, '_' or '-' (and {task}): it names files");
  return f;
}

}  // namespace

std::vector<report::FigureSpec> parse_figures(const toml::table& root, const std::string& source, const Sets& sets,
                                              const std::vector<std::string>& known_tasks) {
  std::vector<report::FigureSpec> out;
  std::set<std::string> names;  // every file stem (curves and profiles: their kind)
  for_each_table(root, "figure", source, [&](const toml::table& t) {
    report::FigureSpec f = figure_of(t, source, sets, known_tasks);
    std::vector<std::string> stems;
    if (f.kind == "curves" || f.kind == "profiles") stems = {f.kind + "_*"};
    else if (f.kind == "demo_counts") stems = {f.name};
    for (const auto& task : f.kind == "filter_recall" || f.kind == "thresholds" ? f.tasks : std::vector<std::string>{})
      stems.push_back(text::replace_all(f.name, "{task}", task));
    for (const auto& stem : stems)
      DSP_DEMAND(names.insert(stem).second, toml_line(source, t) << ": figure '" << stem << "' is declared twice");
    out.push_back(std::move(f));
  });
  return out;
}

}  // namespace dspbench
