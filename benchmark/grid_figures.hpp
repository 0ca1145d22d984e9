// The grid's [[figure]] sections: what the page draws, with the cells each figure reads
// (grids/paper.toml's header documents the keys).
#pragma once

#include <toml++/toml.h>

#include <string>
#include <vector>

#include "benchmark/grid_keys.hpp"
#include "report/declarations.hpp"

namespace dspbench {

// Every [[figure]], in order; `sets` are the grid's task sets. Errors name the file and line.
std::vector<report::FigureSpec> parse_figures(const toml::table& root, const std::string& source, const grid_keys::Sets& sets,
                                              const std::vector<std::string>& known_tasks);

}  // namespace dspbench
