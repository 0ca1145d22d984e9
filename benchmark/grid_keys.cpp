#include "benchmark/grid_keys.hpp"

#include <algorithm>

#include "core/provenance.hpp"
#include "core/text.hpp"
#include "data/action_noise.hpp"
#include "dsp/thresholds/thresholds.hpp"

namespace dspbench::grid_keys {

void demand_keys(const toml::table& table, const std::set<std::string>& known, const std::string& what, const std::string& source) {
  for (const auto& entry : table) {
    // Named copies: clang 14 cannot capture structured bindings in DSP_FAIL's lambda.
    const std::string name(entry.first.str());
    if (known.count(name)) continue;
    const std::string at = toml_line(source, entry.second);
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
    DSP_FAIL(at << ": unknown " << what << " key '" << name << "' (known: " << list << ")");
  }
}

std::vector<std::string> tasks_of(const toml::table& table, const char* key, const std::string& source, const Sets& sets,
                                  const std::vector<std::string>& known_tasks) {
  std::vector<std::string> tasks = toml_strings(table, key, source, {});
  if (tasks.size() == 1 && sets.count(tasks[0])) tasks = sets.at(tasks[0]);
  for (const auto& t : tasks)
    DSP_DEMAND(std::find(known_tasks.begin(), known_tasks.end(), t) != known_tasks.end(),
               toml_line(source, *table.get(key)) << ": " << unknown_name_message("task", t, known_tasks));
  return tasks;
}

void demand_present(const toml::table& table, const char* key, const std::string& what, const std::string& source) {
  DSP_DEMAND(table.get(key), toml_line(source, table) << ": " << what << " needs '" << key << "'");
}

std::pair<int, int> mix_of(const toml::table& table, const char* key, const std::string& source) {
  const toml::node* node = table.get(key);
  const auto* pair = node ? node->as_array() : nullptr;
  // as_integer, not value<int64_t>: toml++ converts floats with undefined behaviour.
  const auto* n = pair && pair->size() == 2 ? (*pair)[0].as_integer() : nullptr;
  const auto* n_tilde = pair && pair->size() == 2 ? (*pair)[1].as_integer() : nullptr;
  DSP_DEMAND(n && n_tilde, toml_line(source, node ? *node : static_cast<const toml::node&>(table))
                               << ": '" << key << "' must be [N, Ñ] (two integers)");
  constexpr int64_t kMaxEpisodes = 1000000;
  DSP_DEMAND(n->get() >= 0 && n_tilde->get() >= 0 && n->get() <= kMaxEpisodes && n_tilde->get() <= kMaxEpisodes,
             toml_line(source, *node) << ": '" << key << "' counts must lie in [0, " << kMaxEpisodes << "]");
  return {static_cast<int>(n->get()), static_cast<int>(n_tilde->get())};
}

std::vector<int> counts_of(const toml::table& table, const char* key, const std::string& source) {
  const toml::node* node = table.get(key);
  const auto* array = node ? node->as_array() : nullptr;
  DSP_DEMAND(array && !array->empty(), toml_line(source, node ? *node : static_cast<const toml::node&>(table))
                                           << ": '" << key << "' must be a non-empty list of episode counts");
  std::vector<int> out;
  for (const auto& item : *array) {
    const auto* n = item.as_integer();
    DSP_DEMAND(n && n->get() > 0 && n->get() <= 1000000,
               toml_line(source, item) << ": '" << key << "' must list episode counts in [1, 1000000]");
    out.push_back(static_cast<int>(n->get()));
  }
  return out;
}

const MethodEntry& method_of(const toml::table& table, const char* key, const std::string& source) {
  const std::string name = toml_string(table, key, source, "");
  const MethodEntry* m = method_registry().lookup(name);
  DSP_DEMAND(m, toml_line(source, *table.get(key)) << ": " << unknown_name_message("method", name, method_registry().names()));
  return *m;
}

std::vector<std::string> names_of(const toml::table& table, const char* key, const std::string& source,
                                  const std::vector<std::string>& known, const char* what, std::vector<std::string> fallback) {
  if (!table.get(key)) return fallback;
  const std::vector<std::string> names = toml_strings(table, key, source, {});
  for (const auto& n : names)
    DSP_DEMAND(std::find(known.begin(), known.end(), n) != known.end(),
               toml_line(source, *table.get(key)) << ": " << unknown_name_message(what, n, known));
  return names;
}

std::string name_of(const toml::table& table, const char* key, const std::string& source, const std::vector<std::string>& known,
                    const char* what, const std::string& fallback) {
  if (!table.get(key)) return fallback;
  const std::string name = toml_string(table, key, source, fallback);
  DSP_DEMAND(std::find(known.begin(), known.end(), name) != known.end(),
             toml_line(source, *table.get(key)) << ": " << unknown_name_message(what, name, known));
  return name;
}

namespace {
void demand_display_text(const std::string& value, bool quotes_allowed, const toml::node& node, const char* key,
                         const std::string& source) {
  const std::string problem = text::display_text_problem(value, quotes_allowed);
  DSP_DEMAND(problem.empty(), toml_line(source, node) << ": '" << key << "' " << problem << " ('" << text::printable(value)
                                                      << "'); " << (quotes_allowed ? "captions and notes" : "labels")
                                                      << " reach gnuplot, CSV, LaTeX and HTML"
                                                      << (quotes_allowed ? "" : ": write it without quotes"));
}
}  // namespace

std::string label_of(const toml::table& table, const char* key, const std::string& source, const std::string& fallback) {
  const std::string value = toml_string(table, key, source, fallback);
  if (const toml::node* node = table.get(key)) demand_display_text(value, false, *node, key, source);
  return value;
}

std::vector<std::string> labels_of(const toml::table& table, const char* key, const std::string& source) {
  const std::vector<std::string> values = toml_strings(table, key, source, {});
  if (const toml::node* node = table.get(key))
    for (const auto& v : values) demand_display_text(v, false, *node, key, source);
  return values;
}

std::string caption_of(const toml::table& table, const char* key, const std::string& source, const std::string& fallback) {
  const std::string value = toml_string(table, key, source, fallback);
  if (const toml::node* node = table.get(key)) demand_display_text(value, true, *node, key, source);
  return value;
}

std::string paper_threshold(const std::string& noise) { return trajectory_type(noise) > 0 ? "strict" : "mean"; }

const std::vector<std::string>& modes_known() {
  static const std::vector<std::string> modes = {"online", "offline"};
  return modes;
}

report::ThresholdChoice threshold_of(const toml::table& table, const char* key, const std::string& source) {
  std::vector<std::string> known = thresholds::threshold_names();
  known.push_back("paper");
  auto resolve = [](const std::string& name) {
    report::ThresholdChoice c;
    if (name != "paper") {
      c.fallback = name;
      return c;
    }
    c.fallback = paper_threshold("none");
    for (const auto& n : noise_names()) c.by_noise[n] = paper_threshold(n);
    return c;
  };
  const toml::node* node = table.get(key);
  if (!node) return resolve("paper");
  if (node->is_string()) return resolve(name_of(table, key, source, known, "threshold", ""));
  const auto* per_noise = node->as_table();
  DSP_DEMAND(per_noise, toml_line(source, *node) << ": '" << key << "' must be a threshold or a table of thresholds per noise, "
                                                 << "e.g. { default = \"mean\", type1 = \"strict\" }");
  report::ThresholdChoice c;
  c.fallback.clear();
  std::vector<std::string> noise_keys = noise_names();
  noise_keys.insert(noise_keys.begin(), "default");
  for (const auto& entry : *per_noise) {
    const std::string noise(entry.first.str());
    DSP_DEMAND(std::find(noise_keys.begin(), noise_keys.end(), noise) != noise_keys.end(),
               toml_line(source, entry.second) << ": " << key << ": " << unknown_name_message("noise", noise, noise_keys));
    const std::string threshold = name_of(*per_noise, noise.c_str(), source, thresholds::threshold_names(), "threshold", "");
    if (noise == "default") c.fallback = threshold;
    else c.by_noise[noise] = threshold;
  }
  DSP_DEMAND(!c.fallback.empty(), toml_line(source, *node) << ": '" << key << "' needs a 'default' threshold");
  return c;
}

std::string noise_label(const std::string& noise) {
  const int type = trajectory_type(noise);
  return type > 0 ? "Type " + std::to_string(type) : text::capitalised(noise);
}

}  // namespace dspbench::grid_keys
