// The grid as the one declaration of the report: its [[category]] task groups and each
// artefact's [artefact.table] layout, parsed here and turned into the report's TableSpecs.
#pragma once

#include <toml++/toml.h>

#include <map>
#include <string>
#include <vector>

#include "benchmark/grid.hpp"
#include "report/results_table.hpp"

namespace dspbench {

// [[category]] name = "...", tasks = [...]: in order; every task must be one of `known_tasks`
// and in one category at most.
std::vector<report::TaskCategory> parse_categories(const toml::table& root, const std::string& source,
                                                   const std::map<std::string, std::vector<std::string>>& sets,
                                                   const std::vector<std::string>& known_tasks);

// An artefact's [artefact.table]; `sets` are the grid's task sets (an aggregate's or a pool's
// `tasks` may name one). Errors name the file and line.
TableLayout parse_table_layout(const toml::node& node, const std::string& source,
                               const std::map<std::string, std::vector<std::string>>& sets,
                               const std::vector<std::string>& known_tasks);

// The table of one artefact with a layout: a cell per (row, column) in row-major order, task
// rows first (grouped by category when the layout says so, each category's aggregates after its
// tasks), then the other aggregates. Errors name the artefact when two cells claim one place.
report::TableSpec table_spec(const Artefact& artefact, const std::vector<report::TaskCategory>& categories);

// Every table, figure and claim the grid declares, with its categories: what `dspbench page`,
// `report` and `compare` render and read.
report::ReportLayout report_layout(const Grid& grid);

}  // namespace dspbench
