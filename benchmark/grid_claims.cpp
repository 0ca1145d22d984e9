#include "benchmark/grid_claims.hpp"

#include <algorithm>
#include <set>
#include <tuple>

#include "benchmark/grid.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "data/action_noise.hpp"
#include "envs/env.hpp"
#include "report/claims.hpp"

namespace dspbench {

namespace {
using namespace grid_keys;

// `what` has exactly `wanted` entries (0: any number).
void demand_count(size_t got, size_t wanted, const toml::table& t, const char* key, const std::string& what,
                  const std::string& source) {
  DSP_DEMAND(wanted == 0 || got == wanted, toml_line(source, *t.get(key)) << ": " << what << " needs exactly " << wanted << " in '"
                                                                        << key << "', got " << got);
}

report::ClaimSpec claim_of(const toml::table& t, const std::string& source, const Sets& sets,
                           const std::vector<std::string>& known_tasks) {
  demand_present(t, "name", "a [[claim]]", source);
  report::ClaimSpec c;
  c.name = name_of(t, "name", source, report::claim_registry().names(), "claim", "");
  const report::ClaimEntry& entry = report::claim_registry().find(c.name);
  const std::string what = "claim '" + c.name + "'";
  std::set<std::string> keys(entry.reads.begin(), entry.reads.end());
  keys.insert("name");
  demand_keys(t, keys, what, source);
  for (const auto& key : entry.reads)
    if (key != "mode" && key != "threshold") demand_present(t, key.c_str(), what, source);
  auto reads = [&](const char* key) { return keys.count(key) > 0; };

  // The claim's method is one with a filter: its rows are selected by mode and threshold.
  const MethodEntry& method = method_of(t, "method", source);
  DSP_DEMAND(method.filters, toml_line(source, *t.get("method")) << ": " << what << " is about a method with a filter; '"
                                                                  << method.name << "' has none");
  c.method = method.name;
  c.mode = name_of(t, "mode", source, modes_known(), "mode", "online");
  c.threshold = threshold_of(t, "threshold", source);
  if (reads("mix")) std::tie(c.clean, c.perturbed) = mix_of(t, "mix", source);
  c.method_label = method.label_for(c.perturbed);
  if (reads("versus")) {
    const MethodEntry& versus = method_of(t, "versus", source);
    DSP_DEMAND(!versus.filters, toml_line(source, *t.get("versus"))
                                    << ": " << what << " compares with a method without a filter (matched by method and mix "
                                    << "only); '" << versus.name << "' has one");
    c.versus = versus.name;
    c.versus_label = versus.label_for(c.perturbed);
  }
  if (reads("versus_mode")) {
    c.versus_mode = name_of(t, "versus_mode", source, modes_known(), "mode", "");
    DSP_DEMAND(c.versus_mode != c.mode, toml_line(source, *t.get("versus_mode"))
                                            << ": " << what << " compares mode '" << c.mode << "' with itself");
  }
  if (reads("clean")) {
    c.clean_counts = counts_of(t, "clean", source);
    DSP_DEMAND(std::is_sorted(c.clean_counts.begin(), c.clean_counts.end()) &&
                   std::adjacent_find(c.clean_counts.begin(), c.clean_counts.end()) == c.clean_counts.end(),
               toml_line(source, *t.get("clean")) << ": 'clean' must list distinct counts in ascending order");
    demand_count(c.clean_counts.size(), entry.clean, t, "clean", what, source);
  }
  c.tasks = tasks_of(t, "tasks", source, sets, known_tasks);
  demand_count(c.tasks.size(), entry.tasks, t, "tasks", what, source);
  if (reads("noises")) {
    c.noises = names_of(t, "noises", source, noise_names(), "noise", {});
    demand_count(c.noises.size(), entry.noises, t, "noises", what, source);
  }
  // A registered task without a trajectory-level type (NeedleReach has no Type 3) has no such cell.
  for (const auto& task : c.tasks)
    for (const auto& noise : c.noises) {
      CellConfig probe;
      probe.task = task;
      probe.noise = noise;
      probe.perturbed = 1;
      if (task_registry().lookup(task) && !skip_reason(probe).empty()) c.undefined.insert(task + "/" + noise);
    }
  if (reads("paper")) {
    c.paper = text::replace_all(label_of(t, "paper", source, ""), "{task}", c.tasks.front());
    DSP_DEMAND(std::count(c.paper.begin(), c.paper.end(), '|') == 2,
               toml_line(source, *t.get("paper")) << ": 'paper' must be \"table|row|column\" (with {task}), got '" << c.paper
                                                  << "'");
  }
  return c;
}

}  // namespace

std::vector<report::ClaimSpec> parse_claims(const toml::table& root, const std::string& source, const Sets& sets,
                                            const std::vector<std::string>& known_tasks) {
  std::vector<report::ClaimSpec> out;
  std::set<std::string> names;
  for_each_table(root, "claim", source, [&](const toml::table& t) {
    report::ClaimSpec c = claim_of(t, source, sets, known_tasks);
    DSP_DEMAND(names.insert(c.name).second, toml_line(source, t) << ": claim '" << c.name << "' is declared twice");
    out.push_back(std::move(c));
  });
  return out;
}

}  // namespace dspbench
