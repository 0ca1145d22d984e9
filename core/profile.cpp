#include "core/profile.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/data_dir.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"
#include "core/number_text.hpp"
#include "core/text.hpp"
#include "core/toml_check.hpp"

namespace dspbench {

namespace {
// Shortest text that reads back to the same double, so "0.2" stays "0.2" in result files.
std::string format_double(double x) { return text::shortest(x); }

// Upper bounds of the integer keys. The sizes bound the memory a cell allocates up front (the
// network is hidden_dim² per layer with its gradient, moments and EMA; evaluation builds every
// episode's world at once), so a typo is refused here, not met later as std::bad_alloc; the
// step counts are only kept within int.
struct IntegerKey {
  const char* key;
  int Profile::* field;
  int64_t max;
  int64_t min = 1;
};
constexpr int64_t kMaxSteps = 100000000;  // 1000 × the paper's 100k
const IntegerKey kIntegerKeys[] = {
    {"eval_episodes", &Profile::eval_episodes, 10000},  {"batch_size", &Profile::batch_size, 16384},
    {"hidden_dim", &Profile::hidden_dim, 2048},          {"emb_dim", &Profile::emb_dim, 2048},
    {"eval_every", &Profile::eval_every, kMaxSteps, 0},
};

// `node` as an integer in [min, max]; `where` is "file:line: 'key'" (errors start with it).
int64_t integer_in(const toml::node& node, const std::string& where, int64_t min, int64_t max) {
  // as_integer, not value<int64_t>: toml++ would convert a float such as 3e22 with undefined
  // behaviour (found by fuzz_profile), and a float or string is a mistake, not a number.
  const auto* integer = node.as_integer();
  DSP_DEMAND(integer != nullptr, where << " must be an integer, got " << toml_type_name(node));
  const int64_t value = integer->get();
  DSP_DEMAND(value >= min && value <= max, where << " must be an integer in [" << min << ", " << max << "], got " << value);
  return value;
}

// `node` as a number (an integer or a float), finite, in [min, max].
double number_in(const toml::node& node, const std::string& where, double min, double max) {
  DSP_DEMAND(node.is_number(), where << " must be a number, got " << toml_type_name(node));
  const double value = node.is_integer() ? static_cast<double>(node.as_integer()->get()) : node.as_floating_point()->get();
  DSP_DEMAND(std::isfinite(value) && value >= min && value <= max,
             where << " must be in [" << format_double(min) << ", " << format_double(max) << "], got " << format_double(value));
  return value;
}

std::string top_level(const std::string& source, const toml::node& node, const char* key) {
  return toml_line(source, node) + ": '" + key + "'";
}

void read_integer(const toml::table& table, const std::string& source, const IntegerKey& k, Profile& p) {
  if (const auto* node = table.get(k.key)) p.*k.field = static_cast<int>(integer_in(*node, top_level(source, *node, k.key), k.min, k.max));
}

void read_real(const toml::table& table, const std::string& source, const char* key, double min, double max,
               double& out) {
  if (const auto* node = table.get(key)) out = number_in(*node, top_level(source, *node, key), min, max);
}

// One value of a [method.<section>] table, type- and range-checked at its line.
double read_option(const toml::node& node, const std::string& source, const MethodSection& section, const MethodOption& o) {
  const std::string where = toml_line(source, node) + ": [method." + section.name + "] '" + o.key + "'";
  if (o.is_choice()) {
    std::string known;
    for (const auto& c : o.choices) known += (known.empty() ? "" : ", ") + c;
    const auto* name = node.as_string();
    DSP_DEMAND(name != nullptr, where << " must be one of " << known << " (a string), got " << toml_type_name(node));
    const auto found = std::find(o.choices.begin(), o.choices.end(), name->get());
    DSP_DEMAND(found != o.choices.end(), where << " must be one of " << known << ", got '" << name->get() << "'");
    return static_cast<double>(found - o.choices.begin());
  }
  if (o.integer)
    return static_cast<double>(integer_in(node, where, static_cast<int64_t>(o.min), static_cast<int64_t>(o.max)));
  return number_in(node, where, o.min, o.max);
}

// The [method.<section>] tables: every section and key known, every value in range.
void read_method_sections(const toml::node& node, const std::string& source, const MethodSections& sections, Profile& p) {
  const auto* methods = node.as_table();
  DSP_DEMAND(methods, toml_line(source, node) << ": 'method' must hold tables such as [method.dsp], got "
                                              << toml_type_name(node));
  std::vector<std::string> names;
  for (const MethodSection* s : sections) names.push_back(s->name);
  for (const auto& entry : *methods) {
    // Named, not structured bindings: clang 14 cannot capture those in DSP_FAIL's lambda.
    const std::string name(entry.first.str());
    const toml::node& table_node = entry.second;
    const auto found = std::find_if(sections.begin(), sections.end(), [&](const MethodSection* s) { return s->name == name; });
    if (found == sections.end())
      DSP_FAIL(toml_line(source, table_node) << ": [method." << name << "]: " << unknown_name_message("method section", name, names));
    const MethodSection& section = **found;
    const auto* table = table_node.as_table();
    DSP_DEMAND(table, toml_line(source, table_node) << ": 'method." << name << "' must be a table, got " << toml_type_name(table_node));
    for (const auto& kv : *table) {
      const std::string k(kv.first.str());
      const toml::node& value = kv.second;
      const MethodOption* o = section.option(k);
      if (!o) {
        std::string known;
        for (const auto& opt : section.options) known += (known.empty() ? "" : ", ") + opt.key;
        DSP_FAIL(toml_line(source, value) << ": unknown key '" << k << "' in [method." << name << "] (known: " << known << ")");
      }
      p.method_options[name][k] = read_option(value, source, section, *o);
    }
    if (section.check) {
      std::map<std::string, double> all;
      for (const auto& o : section.options) all[o.key] = p.option(section, o.key);
      const std::string wrong = section.check(all);
      DSP_DEMAND(wrong.empty(), toml_line(source, table_node) << ": [method." << name << "] " << wrong);
    }
  }
}
}  // namespace

std::string MethodOption::text(double value) const {
  if (is_choice()) {
    const auto i = static_cast<size_t>(value);
    DSP_ASSERT(value >= 0 && i < choices.size(), "choice index " << value << " of '" << key << "'");
    return choices[i];
  }
  return integer ? std::to_string(static_cast<long long>(value)) : format_double(value);
}

const std::string& Profile::choice_option(const MethodSection& section, const std::string& key) const {
  const MethodOption* o = section.option(key);
  DSP_DEMAND(o && o->is_choice(), "[method." << section.name << "] has no choice option '" << key << "'");
  return o->choices.at(static_cast<size_t>(option(section, key)));
}

void Profile::set_choice(const MethodSection& section, const std::string& key, const std::string& name) {
  const MethodOption* o = section.option(key);
  DSP_DEMAND(o && o->is_choice(), "[method." << section.name << "] has no choice option '" << key << "'");
  const auto found = std::find(o->choices.begin(), o->choices.end(), name);
  DSP_DEMAND(found != o->choices.end(), "[method." << section.name << "] '" << key << "' has no choice '" << name << "'");
  method_options[section.name][key] = static_cast<double>(found - o->choices.begin());
}

const MethodOption* MethodSection::option(const std::string& key) const {
  for (const auto& o : options)
    if (o.key == key) return &o;
  return nullptr;
}

double Profile::option(const MethodSection& section, const std::string& key) const {
  const MethodOption* o = section.option(key);
  DSP_DEMAND(o, "[method." << section.name << "] has no option '" << key << "'");
  const auto s = method_options.find(section.name);
  if (s == method_options.end()) return o->fallback;
  const auto v = s->second.find(key);
  return v == s->second.end() ? o->fallback : v->second;
}

void Profile::set_option(const MethodSection& section, const std::string& key, double value) {
  DSP_DEMAND(section.option(key), "[method." << section.name << "] has no option '" << key << "'");
  method_options[section.name][key] = value;
}

KeyValues Profile::describe(const MethodSections& sections) const {
  std::string seed_list;
  for (auto s : seeds) seed_list += (seed_list.empty() ? "" : " ") + std::to_string(s);
  const auto options = [&](MethodOption::Group group, KeyValues& out) {
    for (const MethodSection* s : sections)
      for (const auto& o : s->options)
        if (o.group == group)
          out.emplace_back("profile." + o.column, o.text(option(*s, o.key)));
  };
  KeyValues out = {{"profile", name},
                   {"profile.seeds", seed_list},
                   {"profile.eval_episodes", std::to_string(eval_episodes)},
                   {"profile.batch_size", std::to_string(batch_size)}};
  options(MethodOption::Group::schedule, out);
  for (auto& kv : KeyValues{{"profile.perturb_share", format_double(perturb_share)},
                            {"profile.hidden_dim", std::to_string(hidden_dim)},
                            {"profile.emb_dim", std::to_string(emb_dim)},
                            {"profile.schedule", schedule},
                            {"profile.ema_rate", format_double(ema_rate)}})
    out.push_back(std::move(kv));
  options(MethodOption::Group::optimiser, out);
  for (auto& kv : KeyValues{{"profile.input_range_floor", format_double(input_range_floor)},
                            {"profile.input_clip", format_double(input_clip)},
                            {"profile.eval_every", std::to_string(eval_every)},
                            {"profile.curve_stop_flat", format_double(curve_stop_flat)},
                            {"profile.action_noise", action_noise}})
    out.push_back(std::move(kv));
  // The readings added since (issue 29), after every column results had before them.
  for (auto& kv : KeyValues{{"profile.perturbed_kept", perturbed_kept}, {"profile.temperature", format_double(temperature)}})
    out.push_back(std::move(kv));
  options(MethodOption::Group::reading, out);
  // The products' precision (issue 32), after every column results had before it.
  out.emplace_back("profile.precision", precision);
  return out;
}

Profile parse_profile(const std::string& toml_text, const std::string& source, const MethodSections& sections) {
  toml::table table;
  try {
    table = toml::parse(toml_text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream where;
    where << source << ":" << e.source().begin.line << ": " << e.description();
    DSP_FAIL(where.str());
  }
  static const std::set<std::string> known = {
      "name", "description", "seeds", "eval_episodes", "batch_size", "perturb_share", "hidden_dim",
      "emb_dim", "schedule", "ema_rate", "input_range_floor", "input_clip", "eval_every",
      "curve_stop_flat", "action_noise", "perturbed_kept", "temperature", "precision", "method"};
  for (const auto& entry : table) {
    const std::string k(entry.first.str());
    const toml::node& node = entry.second;
    if (known.count(k)) continue;
    // A key that names an option's results column is a profile written before [method.*].
    for (const MethodSection* s : sections)
      for (const auto& o : s->options)
        DSP_DEMAND(o.column != k, toml_line(source, node) << ": '" << k << "' is now '" << o.key << "' in [method." << s->name << "]");
    DSP_FAIL(toml_line(source, node) << ": unknown profile key '" << k << "'");
  }
  Profile p;
  if (const auto* node = table.get("method")) read_method_sections(*node, source, sections, p);
  p.name = toml_string(table, "name", source, std::filesystem::path(source).stem().string());
  // The name is written into every result row and caption: a newline, comma or quote in it made
  // every cell unreadable once written (its row no longer one CSV line).
  {
    const toml::node* node = table.get("name");
    DSP_DEMAND(text::is_plain_name(p.name), (node ? toml_line(source, *node) + ": 'name'" : source)
                                                << ": profile name '" << text::printable(p.name) << "' must be "
                                                << text::kPlainNameRule << ": it is written into every result row"
                                                << (node ? "" : " (here it is the file's name; set 'name' in the profile)"));
  }
  p.description = toml_string(table, "description", source, "");
  if (const auto* node = table.get("seeds")) {
    const auto* seeds = node->as_array();
    DSP_DEMAND(seeds, toml_line(source, *node) << ": 'seeds' must be a list of integers such as [1, 2, 3], got "
                                        << toml_type_name(*node));
    p.seeds.clear();
    std::set<uint64_t> seen;
    for (const auto& s : *seeds) {
      // TOML integers are 64-bit signed: [0, 2^63) is what a file can state.
      const auto* value = s.as_integer();
      DSP_DEMAND(value, toml_line(source, s) << ": 'seeds' must list integers, got " << toml_type_name(s));
      DSP_DEMAND(value->get() >= 0, toml_line(source, s) << ": 'seeds' must be non-negative, got " << value->get());
      const auto seed = static_cast<uint64_t>(value->get());
      // A repeated seed is the same run twice: it would count twice in every aggregate.
      DSP_DEMAND(seen.insert(seed).second, toml_line(source, s) << ": seed " << seed << " is listed twice in 'seeds'");
      p.seeds.push_back(seed);
    }
    DSP_DEMAND(!p.seeds.empty(), toml_line(source, *node) << ": 'seeds' must not be empty");
  }
  for (const auto& k : kIntegerKeys) read_integer(table, source, k, p);
  // The diffusion network's shapes (diffusion/pearce_network.cpp), checked here rather than in
  // every cell after its demonstrations: GroupNorm splits hidden_dim into min(8, hidden_dim / 4)
  // groups of at least 4, and the sinusoidal embedding takes half of emb_dim each for sin and cos.
  if (const auto* node = table.get("hidden_dim"))
    DSP_DEMAND(p.hidden_dim % 4 == 0 && p.hidden_dim % std::min(8, p.hidden_dim / 4) == 0,
               top_level(source, *node, "hidden_dim") << " must be a multiple of 4 (of 8 from 32 on: GroupNorm's "
                                                      << "min(8, hidden_dim / 4) groups), got " << p.hidden_dim);
  if (const auto* node = table.get("emb_dim"))
    DSP_DEMAND(p.emb_dim % 2 == 0, top_level(source, *node, "emb_dim") << " must be even (half sine, half cosine), got "
                                                                       << p.emb_dim);
  read_real(table, source, "perturb_share", 0.0, 1.0, p.perturb_share);
  read_real(table, source, "ema_rate", 0.0, 1.0, p.ema_rate);
  DSP_DEMAND(p.ema_rate < 1.0, toml_line(source, *table.get("ema_rate")) << ": 'ema_rate' must be below 1, got " << p.ema_rate);
  read_real(table, source, "input_range_floor", 0.0, 1000.0, p.input_range_floor);
  read_real(table, source, "input_clip", 0.0, 1e6, p.input_clip);
  DSP_DEMAND(p.input_clip == 0 || p.input_clip >= 1,
             toml_line(source, *table.get("input_clip")) << ": 'input_clip' must be 0 (no clip) or at least 1 (the data's "
                                                         "own range), got " << format_double(p.input_clip));
  read_real(table, source, "curve_stop_flat", 0.0, 1.0, p.curve_stop_flat);
  DSP_DEMAND(p.curve_stop_flat == 0 || p.eval_every > 0,
             toml_line(source, *table.get("curve_stop_flat")) << ": 'curve_stop_flat' needs 'eval_every' (the checkpoints it reads)");
  p.action_noise = toml_string(table, "action_noise", source, p.action_noise);
  DSP_DEMAND(p.action_noise == "executed" || p.action_noise == "recorded",
             toml_line(source, *table.get("action_noise")) << ": 'action_noise' must be 'executed' or 'recorded', got '"
                                                           << p.action_noise << "'");
  p.perturbed_kept = toml_string(table, "perturbed_kept", source, p.perturbed_kept);
  DSP_DEMAND(p.perturbed_kept == "all" || p.perturbed_kept == "successful",
             toml_line(source, *table.get("perturbed_kept")) << ": 'perturbed_kept' must be 'all' or 'successful', got '"
                                                             << p.perturbed_kept << "'");
  read_real(table, source, "temperature", 0.0, 10.0, p.temperature);
  p.precision = toml_string(table, "precision", source, p.precision);
  DSP_DEMAND(p.precision == "fp32" || p.precision == "bf16",
             toml_line(source, *table.get("precision")) << ": 'precision' must be 'fp32' or 'bf16', got '" << p.precision
                                                        << "'");
  p.schedule = toml_string(table, "schedule", source, p.schedule);
  DSP_DEMAND(p.schedule == "linear" || p.schedule == "cosine",
             toml_line(source, *table.get("schedule")) << ": 'schedule' must be 'linear' or 'cosine', got '" << p.schedule << "'");
  return p;
}

std::string profiles_directory() { return data_path("profiles"); }

std::vector<std::string> profile_names() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(profiles_directory(), ec))
    if (entry.path().extension() == ".toml") names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

Profile load_profile(const std::string& name_or_path, const MethodSections& sections) {
  const bool is_path = name_or_path.size() > 5 && name_or_path.substr(name_or_path.size() - 5) == ".toml";
  const std::string path = is_path ? name_or_path : profiles_directory() + "/" + name_or_path + ".toml";
  if (!is_path && !file_exists(path)) DSP_FAIL(unknown_name_message("profile", name_or_path, profile_names()));
  std::error_code ec;
  DSP_DEMAND(file_exists(path), "cannot read profile '" << path << "': "
                                                         << (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
  return parse_profile(file_format::read_input(path), path, sections);
}

}  // namespace dspbench
