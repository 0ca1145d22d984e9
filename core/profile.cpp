#include "core/profile.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/data_dir.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"

namespace dspbench {

namespace {
// Shortest text that reads back to the same double, so "0.2" stays "0.2" in result files.
std::string format_double(double x) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), x);
  return std::string(buffer, result.ptr);
}

template <class T>
void read_positive(const toml::table& table, const std::string& source, const char* key, T& out) {
  const auto* node = table.get(key);
  if (!node) return;
  if constexpr (std::is_floating_point_v<T>) {
    auto value = node->value<double>();
    DSP_DEMAND(value.has_value(), source << ": '" << key << "' must be a number");
    DSP_DEMAND(*value >= 0, source << ": '" << key << "' must not be negative, got " << *value);
    out = static_cast<T>(*value);
  } else {
    // as_integer, not value<int64_t>: toml++ would convert a float such as 3e22 with undefined
    // behaviour (found by fuzz_profile).
    const auto* integer = node->as_integer();
    DSP_DEMAND(integer != nullptr, source << ": '" << key << "' must be an integer");
    const int64_t value = integer->get();
    DSP_DEMAND(value > 0, source << ": '" << key << "' must be positive, got " << value);
    DSP_DEMAND(static_cast<uint64_t>(value) <= static_cast<uint64_t>(std::numeric_limits<T>::max()),
               source << ": '" << key << "' is too large, got " << value);
    out = static_cast<T>(value);
  }
}
}  // namespace

KeyValues Profile::describe() const {
  std::string seed_list;
  for (auto s : seeds) seed_list += (seed_list.empty() ? "" : " ") + std::to_string(s);
  return {{"profile", name},
          {"profile.seeds", seed_list},
          {"profile.eval_episodes", std::to_string(eval_episodes)},
          {"profile.batch_size", std::to_string(batch_size)},
          {"profile.bc_steps", std::to_string(bc_steps)},
          {"profile.dp_steps", std::to_string(dp_steps)},
          {"profile.dsp_stage1_steps", std::to_string(dsp_stage1_steps)},
          {"profile.dsp_stage2_steps", std::to_string(dsp_stage2_steps)},
          {"profile.filter_log_every", std::to_string(filter_log_every)},
          {"profile.perturb_share", format_double(perturb_share)},
          {"profile.hidden_dim", std::to_string(hidden_dim)},
          {"profile.emb_dim", std::to_string(emb_dim)},
          {"profile.schedule", schedule},
          {"profile.ema_rate", format_double(ema_rate)},
          {"profile.bc_lr", format_double(bc_lr)}};
}

Profile parse_profile(const std::string& toml_text, const std::string& source) {
  toml::table table;
  try {
    table = toml::parse(toml_text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream where;
    where << source << ":" << e.source().begin.line << ": " << e.description();
    DSP_DEMAND(false, where.str());
  }
  static const std::set<std::string> known = {
      "name", "description", "seeds", "eval_episodes", "batch_size", "bc_steps", "dp_steps",
      "dsp_stage1_steps", "dsp_stage2_steps", "filter_log_every", "perturb_share", "hidden_dim",
      "emb_dim", "schedule", "ema_rate", "bc_lr"};
  for (const auto& [key, node] : table) {
    DSP_DEMAND(known.count(std::string(key.str())), source << ":" << node.source().begin.line
                                                             << ": unknown profile key '" << key.str() << "'");
  }
  Profile p;
  p.name = table["name"].value_or(std::filesystem::path(source).stem().string());
  p.description = table["description"].value_or(std::string());
  if (const auto* seeds = table.get_as<toml::array>("seeds")) {
    p.seeds.clear();
    for (const auto& s : *seeds) {
      const auto* value = s.as_integer();
      DSP_DEMAND(value && value->get() >= 0,
                 source << ":" << s.source().begin.line << ": seeds must be non-negative integers");
      p.seeds.push_back(static_cast<uint64_t>(value->get()));
    }
    DSP_DEMAND(!p.seeds.empty(), source << ": 'seeds' must not be empty");
  }
  read_positive(table, source, "eval_episodes", p.eval_episodes);
  read_positive(table, source, "batch_size", p.batch_size);
  read_positive(table, source, "bc_steps", p.bc_steps);
  read_positive(table, source, "dp_steps", p.dp_steps);
  read_positive(table, source, "dsp_stage1_steps", p.dsp_stage1_steps);
  read_positive(table, source, "dsp_stage2_steps", p.dsp_stage2_steps);
  read_positive(table, source, "filter_log_every", p.filter_log_every);
  read_positive(table, source, "perturb_share", p.perturb_share);
  read_positive(table, source, "hidden_dim", p.hidden_dim);
  read_positive(table, source, "emb_dim", p.emb_dim);
  read_positive(table, source, "ema_rate", p.ema_rate);
  read_positive(table, source, "bc_lr", p.bc_lr);
  DSP_DEMAND(p.perturb_share <= 1.0, source << ": 'perturb_share' must be in [0, 1], got " << p.perturb_share);
  DSP_DEMAND(p.ema_rate < 1.0, source << ": 'ema_rate' must be below 1, got " << p.ema_rate);
  if (auto schedule = table["schedule"].value<std::string>()) p.schedule = *schedule;
  DSP_DEMAND(p.schedule == "linear" || p.schedule == "cosine",
             source << ": 'schedule' must be 'linear' or 'cosine', got '" << p.schedule << "'");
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

Profile load_profile(const std::string& name_or_path) {
  const bool is_path = name_or_path.size() > 5 && name_or_path.substr(name_or_path.size() - 5) == ".toml";
  const std::string path = is_path ? name_or_path : profiles_directory() + "/" + name_or_path + ".toml";
  if (!is_path && !file_exists(path)) DSP_DEMAND(false, unknown_name_message("profile", name_or_path, profile_names()));
  DSP_DEMAND(file_exists(path), "cannot read profile '" << path << "': no such file");
  return parse_profile(file_format::read_input(path), path);
}

}  // namespace dspbench
