#include "benchmark/experiment.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "benchmark/grid.hpp"
#include "core/atomic_file.hpp"
#include "core/data_dir.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"
#include "core/method.hpp"
#include "core/provenance.hpp"
#include "core/text.hpp"
#include "core/toml_check.hpp"

namespace dspbench {

namespace {
constexpr const char* kKnownKeys = "name, description, grid, profile, results, only, jobs, no_paper";

bool is_toml_path(const std::string& s) { return s.size() > 5 && s.substr(s.size() - 5) == ".toml"; }

// A required, non-empty string key.
std::string required_string(const toml::table& table, const char* key, const std::string& source) {
  const toml::node* node = table.get(key);
  DSP_DEMAND(node, source << ": no '" << key << "' (an experiment names its grid, profile and results directory)");
  const std::string value = toml_string(table, key, source, "");
  DSP_DEMAND(!value.empty(), toml_line(source, *node) << ": '" << key << "' must not be empty");
  return value;
}

// A .toml path relative to the data directory when it is there (grids/x.toml as shipped), else
// to the working directory, made absolute; a name as it is.
std::string resolve_file(const std::string& name_or_path) {
  if (!is_toml_path(name_or_path)) return name_or_path;
  const std::filesystem::path p(name_or_path);
  if (p.is_absolute()) return name_or_path;
  try {
    if (file_exists(data_path(name_or_path))) return name_or_path;  // stays relative: found the same way again
  } catch (const Error&) {
  }
  std::error_code ec;
  const auto absolute = std::filesystem::absolute(p, ec);
  return ec ? name_or_path : absolute.lexically_normal().string();
}

std::string quoted(const std::string& s) {
  std::ostringstream out;
  out << toml::value<std::string>(s);
  return out.str();
}
}  // namespace

Experiment parse_experiment(const std::string& text, const std::string& source) {
  toml::table table;
  try {
    table = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    DSP_FAIL(source << ":" << e.source().begin.line << ": " << e.description());
  }
  static const std::vector<std::string> known = {"name", "description", "grid", "profile", "results", "only", "jobs", "no_paper"};
  for (const auto& entry : table) {
    const std::string k(entry.first.str());
    const toml::node& node = entry.second;
    DSP_DEMAND(std::find(known.begin(), known.end(), k) != known.end(),
               toml_line(source, node) << ": unknown experiment key '" << k << "' (known: " << kKnownKeys << ")");
  }
  Experiment e;
  e.source = source;
  e.name = toml_string(table, "name", source, std::filesystem::path(source).stem().string());
  {
    const toml::node* node = table.get("name");
    DSP_DEMAND(text::is_plain_name(e.name), (node ? toml_line(source, *node) + ": 'name'" : source)
                                                << ": experiment name '" << text::printable(e.name) << "' must be "
                                                << text::kPlainNameRule);
  }
  e.description = toml_string(table, "description", source, "");
  e.grid = required_string(table, "grid", source);
  e.profile = required_string(table, "profile", source);
  e.grid_line = static_cast<int>(table.get("grid")->source().begin.line);
  e.profile_line = static_cast<int>(table.get("profile")->source().begin.line);
  e.results = required_string(table, "results", source);
  e.only = toml_strings(table, "only", source, {});
  if (const toml::node* node = table.get("only")) e.only_line = static_cast<int>(node->source().begin.line);
  for (const auto& a : e.only)
    DSP_DEMAND(!a.empty(), toml_line(source, *table.get("only")) << ": 'only' must name artefacts, got an empty string");
  if (const toml::node* node = table.get("jobs")) {
    const auto* integer = node->as_integer();
    DSP_DEMAND(integer, toml_line(source, *node) << ": 'jobs' must be an integer, got " << toml_type_name(*node));
    DSP_DEMAND(integer->get() >= 1 && integer->get() <= 256,
               toml_line(source, *node) << ": 'jobs' must be an integer in [1, 256], got " << integer->get());
    e.jobs = static_cast<int>(integer->get());
  }
  e.no_paper = toml_bool(table, "no_paper", source, false);
  return e;
}

std::string experiments_directory() { return data_path("experiments"); }

std::vector<std::string> experiment_names() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(experiments_directory(), ec))
    if (entry.path().extension() == ".toml") names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

Experiment load_experiment(const std::string& name_or_path) {
  const bool is_path = is_toml_path(name_or_path);
  const std::string path = is_path ? name_or_path : experiments_directory() + "/" + name_or_path + ".toml";
  if (!is_path && !file_exists(path)) DSP_FAIL(unknown_name_message("experiment", name_or_path, experiment_names()));
  std::error_code ec;
  DSP_DEMAND(file_exists(path), "cannot read experiment '" << path << "': "
                                                            << (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
  return parse_experiment(file_format::read_input(path), path);
}

Experiment resolve_experiment(Experiment e) {
  e.grid = resolve_file(e.grid);
  e.profile = resolve_file(e.profile);
  return e;
}

void check_experiment(const Experiment& e) {
  const auto at = [&](int line, const char* key) {
    return e.source + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + key;
  };
  Grid grid;
  try {
    grid = load_grid(e.grid);
  } catch (const Error& error) {
    DSP_FAIL(at(e.grid_line, "grid") << " '" << e.grid << "': " << error.what());
  }
  try {
    load_profile(e.profile);
  } catch (const Error& error) {
    DSP_FAIL(at(e.profile_line, "profile") << " '" << e.profile << "': " << error.what());
  }
  for (const auto& artefact : e.only) {
    try {
      grid.artefact(artefact);
    } catch (const Error& error) {
      DSP_FAIL(at(e.only_line, "only") << " '" << artefact << "': " << error.what());
    }
  }
}

std::string experiment_text(const Experiment& e) {
  std::ostringstream out;
  out << "name = " << quoted(e.name) << "\n";
  if (!e.description.empty()) out << "description = " << quoted(e.description) << "\n";
  out << "grid = " << quoted(e.grid) << "\n";
  out << "profile = " << quoted(e.profile) << "\n";
  out << "results = " << quoted(e.results) << "\n";
  if (!e.only.empty()) {
    out << "only = [";
    for (size_t i = 0; i < e.only.size(); ++i) out << (i ? ", " : "") << quoted(e.only[i]);
    out << "]\n";
  }
  out << "jobs = " << e.jobs << "\n";
  out << "no_paper = " << (e.no_paper ? "true" : "false") << "\n";
  return out.str();
}

bool same_cells(const Experiment& a, const Experiment& b) {
  return a.grid == b.grid && a.profile == b.profile && a.only == b.only;
}

std::string sealed_experiment_path(const std::string& results_dir) { return results_dir + "/experiment.toml"; }

bool has_sealed_experiment(const std::string& results_dir) { return file_exists(sealed_experiment_path(results_dir)); }

Experiment read_sealed_experiment(const std::string& results_dir) {
  const std::string path = sealed_experiment_path(results_dir);
  return parse_experiment(file_format::read_sealed(path, "experiment"), path);
}

namespace {
std::string summary(const Experiment& e) {
  std::string s = "'" + e.name + "' (grid " + e.grid + ", profile " + e.profile;
  if (!e.only.empty()) {
    s += ", only ";
    for (size_t i = 0; i < e.only.size(); ++i) s += (i ? "," : "") + e.only[i];
  }
  return s + ")";
}
}  // namespace

void seal_experiment(const std::string& results_dir, const Experiment& e) {
  const std::string path = sealed_experiment_path(results_dir);
  if (file_exists(path)) {
    const Experiment sealed = read_sealed_experiment(results_dir);
    DSP_DEMAND(same_cells(sealed, e), "results directory '" << results_dir << "' holds experiment " << summary(sealed)
                                                            << " (" << path << "), not experiment " << summary(e) << " from "
                                                            << e.source << "; give this one its own --results");
    return;
  }
  file_format::write_sealed(path, "experiment", experiment_text(e));
}

}  // namespace dspbench
