// The value readers of the grid's report sections ([artefact.table], [[category]], [[figure]],
// [[claim]]): each checks its value and names the file, the line and the key in errors.
#pragma once

#include <toml++/toml.h>

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "core/method.hpp"
#include "core/toml_check.hpp"
#include "report/declarations.hpp"

namespace dspbench::grid_keys {

using Sets = std::map<std::string, std::vector<std::string>>;

// Every key of `table` must be in `known`; `what` names the section ("table", "figure", ...).
void demand_keys(const toml::table& table, const std::set<std::string>& known, const std::string& what, const std::string& source);

// A `tasks` value: the name of a set of the grid, or a list of tasks; each must be known (absent: none).
std::vector<std::string> tasks_of(const toml::table& table, const char* key, const std::string& source, const Sets& sets,
                                  const std::vector<std::string>& known_tasks);

// Each element of an array of tables under `key` (absent: none).
template <class Each>
void for_each_table(const toml::table& table, const char* key, const std::string& source, Each each) {
  const toml::node* node = table.get(key);
  if (!node) return;
  const auto* array = node->as_array();
  DSP_DEMAND(array && array->is_array_of_tables(), toml_line(source, *node) << ": '" << key << "' must be an array of tables ([[...]])");
  for (const auto& item : *array) each(*item.as_table());
}

// `what` ("a thresholds figure", "claim 'x'") needs `key`: an error at `table`'s line when it is absent.
void demand_present(const toml::table& table, const char* key, const std::string& what, const std::string& source);

// [N, Ñ]: two episode counts.
std::pair<int, int> mix_of(const toml::table& table, const char* key, const std::string& source);
// A non-empty list of episode counts.
std::vector<int> counts_of(const toml::table& table, const char* key, const std::string& source);
// A registered method.
const MethodEntry& method_of(const toml::table& table, const char* key, const std::string& source);
// Names from `known` (one string or a list); absent: `fallback`.
std::vector<std::string> names_of(const toml::table& table, const char* key, const std::string& source,
                                  const std::vector<std::string>& known, const char* what, std::vector<std::string> fallback);
// One name from `known`; absent: `fallback`.
std::string name_of(const toml::table& table, const char* key, const std::string& source, const std::vector<std::string>& known,
                    const char* what, const std::string& fallback);

// Text a grid gives for display, which reaches gnuplot legends, CSV, LaTeX and HTML: a label
// (a legend, a table's row or column, a category) holds no quote and no control character; a
// caption or note no control character (a newline included). Refused at its file:line, naming
// the key; absent: `fallback` (labels_of: none).
std::string label_of(const toml::table& table, const char* key, const std::string& source, const std::string& fallback);
std::vector<std::string> labels_of(const toml::table& table, const char* key, const std::string& source);
std::string caption_of(const toml::table& table, const char* key, const std::string& source, const std::string& fallback);

// The two filter modes.
const std::vector<std::string>& modes_known();
// The paper's threshold for rows of `noise`: μ̂−σ̂ ("strict") for trajectory-level noise, μ̂
// ("mean") otherwise, clean data included. What "paper" means in cells, figures and claims.
std::string paper_threshold(const std::string& noise);

// A threshold per noise: a name, "paper" (the default: μ̂, and μ̂−σ̂ for trajectory-level noise, as
// a cell block's "paper" resolves) or a table { default = "mean", type1 = "strict" }.
report::ThresholdChoice threshold_of(const toml::table& table, const char* key, const std::string& source);

// How a legend names a noise: "Gaussian", "Type 1".
std::string noise_label(const std::string& noise);

}  // namespace dspbench::grid_keys
