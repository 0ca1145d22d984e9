#include "benchmark/grid_tables.hpp"

#include <algorithm>
#include <set>

#include "benchmark/grid_keys.hpp"
#include "core/error.hpp"
#include "core/method.hpp"
#include "core/text.hpp"
#include "envs/env.hpp"

namespace dspbench {

namespace {

using text::replace_all;
using grid_keys::demand_keys;
using grid_keys::for_each_table;
using grid_keys::tasks_of;

// The table cell of one declared cell (the grid's trajectory setting keeps its per-task types,
// so a trajectory column is one setting whatever type each task runs).
report::TableCell table_cell(const GridCell& g, const std::string& category) {
  report::TableCell c;
  c.setting = g.table_row;
  c.method_label = g.table_column;
  c.category = category;
  c.task = g.config.task;
  c.method = g.config.method;
  c.noise = g.trajectory_default.empty() ? g.config.noise : g.trajectory_default;
  c.task_noise = g.trajectory_by_task;
  c.clean = g.config.clean;
  c.perturbed = g.config.perturbed;
  c.paper_key = g.paper_key;
  c.threshold = g.config.threshold;
  c.mode = g.config.mode;
  c.filter_clean = g.config.filter_clean;
  return c;
}

// One (row, column) over several tasks: the cells must be the same setting but for the task.
report::TableCell pooled_cell(const std::vector<const GridCell*>& cells, const std::string& row, const std::string& category,
                              const std::vector<std::string>& tasks, const std::string& artefact) {
  report::TableCell c = table_cell(*cells.front(), category);
  const std::string first_task = c.task;
  c.setting = row;
  c.task.clear();
  c.tasks = tasks;
  for (const GridCell* g : cells) {
    const report::TableCell other = table_cell(*g, category);
    DSP_DEMAND(other.method == c.method && other.noise == c.noise && other.clean == c.clean && other.perturbed == c.perturbed &&
                   (!method_filters(c.method) ||
                    (other.threshold == c.threshold && other.mode == c.mode && other.filter_clean == c.filter_clean)),
               "artefact '" << artefact << "': row '" << row << "', column '" << c.method_label
                            << "' pools cells of different settings (" << first_task << " and " << other.task
                            << "): give them different columns");
  }
  return c;
}

}  // namespace

std::vector<report::TaskCategory> parse_categories(const toml::table& root, const std::string& source,
                                                   const std::map<std::string, std::vector<std::string>>& sets,
                                                   const std::vector<std::string>& known_tasks) {
  std::vector<report::TaskCategory> out;
  std::set<std::string> placed;
  for_each_table(root, "category", source, [&](const toml::table& t) {
    demand_keys(t, {"name", "tasks"}, "category", source);
    report::TaskCategory c;
    c.name = grid_keys::label_of(t, "name", source, "");
    DSP_DEMAND(!c.name.empty(), toml_line(source, t) << ": a [[category]] needs a 'name'");
    c.tasks = tasks_of(t, "tasks", source, sets, known_tasks);
    DSP_DEMAND(!c.tasks.empty(), toml_line(source, t) << ": category '" << c.name << "' needs 'tasks'");
    for (const auto& task : c.tasks)
      DSP_DEMAND(placed.insert(task).second, toml_line(source, t) << ": task '" << task << "' is in two categories");
    out.push_back(std::move(c));
  });
  return out;
}

TableLayout parse_table_layout(const toml::node& node, const std::string& source,
                               const std::map<std::string, std::vector<std::string>>& sets,
                               const std::vector<std::string>& known_tasks) {
  const auto* t = node.as_table();
  DSP_DEMAND(t, toml_line(source, node) << ": 'table' must be a table ([artefact.table])");
  demand_keys(*t, {"caption", "row", "column", "columns", "pool", "by_category", "paper_table", "bold_per_column", "aggregate", "note"},
              "table", source);
  TableLayout l;
  l.caption = grid_keys::caption_of(*t, "caption", source, "");
  DSP_DEMAND(!l.caption.empty(), toml_line(source, node) << ": a table needs a 'caption'");
  l.row = grid_keys::label_of(*t, "row", source, l.row);
  l.column = grid_keys::label_of(*t, "column", source, l.column);
  l.columns = grid_keys::labels_of(*t, "columns", source);
  l.pool = tasks_of(*t, "pool", source, sets, known_tasks);
  l.by_category = toml_bool(*t, "by_category", source, false);
  l.paper_table = toml_bool(*t, "paper_table", source, false);
  l.bold_per_column = toml_bool(*t, "bold_per_column", source, false);
  DSP_DEMAND(l.pool.empty() || (!l.by_category && !t->get("aggregate")),
             toml_line(source, node) << ": a pooled table ('pool') has no task rows to group or aggregate");
  for_each_table(*t, "aggregate", source, [&](const toml::table& a) {
    demand_keys(a, {"row", "category", "tasks", "paper"}, "aggregate", source);
    TableLayout::Aggregate agg;
    agg.row = grid_keys::label_of(a, "row", source, "");
    agg.category = grid_keys::label_of(a, "category", source, "");
    agg.paper = grid_keys::label_of(a, "paper", source, "");
    agg.tasks = tasks_of(a, "tasks", source, sets, known_tasks);
    DSP_DEMAND(!agg.row.empty() && !agg.tasks.empty(), toml_line(source, a) << ": an aggregate needs 'row' and 'tasks'");
    l.aggregates.push_back(std::move(agg));
  });
  for_each_table(*t, "note", source, [&](const toml::table& n) {
    demand_keys(n, {"row", "column", "text"}, "note", source);
    TableLayout::Note note{grid_keys::label_of(n, "row", source, ""), grid_keys::label_of(n, "column", source, ""),
                           grid_keys::caption_of(n, "text", source, "")};
    DSP_DEMAND(!note.row.empty() && !note.column.empty() && !note.text.empty(),
               toml_line(source, n) << ": a note needs 'row', 'column' and 'text'");
    l.notes.push_back(std::move(note));
  });
  return l;
}

report::TableSpec table_spec(const Artefact& artefact, const std::vector<report::TaskCategory>& categories) {
  DSP_DEMAND(artefact.table, "artefact '" << artefact.name << "' declares no [artefact.table]");
  const TableLayout& l = *artefact.table;
  report::TableSpec spec;
  spec.name = artefact.name;
  spec.caption = l.caption;
  spec.bold_per_column = l.bold_per_column;
  spec.paper_table = l.paper_table;

  // Where a task stands among the categories: (category index, index within it), or none.
  auto category_of = [&](const std::string& task) -> std::pair<int, int> {
    for (size_t i = 0; i < categories.size(); ++i)
      for (size_t j = 0; j < categories[i].tasks.size(); ++j)
        if (categories[i].tasks[j] == task) return {static_cast<int>(i), static_cast<int>(j)};
    return {-1, -1};
  };
  std::vector<const GridCell*> cells;
  std::vector<std::string> columns = l.columns;
  for (const auto& g : artefact.cells) {
    const bool shown = l.columns.empty() ||
                       std::find(l.columns.begin(), l.columns.end(), g.table_column) != l.columns.end();
    // A table grouped by category shows the tasks the categories list (the paper's), no others.
    if (!shown || (l.by_category && category_of(g.config.task).first < 0)) continue;
    cells.push_back(&g);
    if (l.columns.empty() && std::find(columns.begin(), columns.end(), g.table_column) == columns.end())
      columns.push_back(g.table_column);
  }
  auto in_column = [&](const std::string& column, const std::vector<std::string>* tasks, const std::string& row) {
    std::vector<const GridCell*> out;
    for (const GridCell* g : cells)
      if (g->table_column == column && (row.empty() || g->table_row == row) &&
          (!tasks || std::find(tasks->begin(), tasks->end(), g->config.task) != tasks->end()))
        out.push_back(g);
    return out;
  };
  auto note_of = [&](const std::string& row, const std::string& column) {
    for (const auto& n : l.notes)
      if (n.row == row && n.column == column) return n.text;
    return std::string();
  };

  // The rows: a task row per distinct filled-in row (in declaration order, or by category),
  // and the aggregates, each after its category's tasks or at the end.
  struct Row {
    std::string name, category;
    std::pair<int, int> order{-1, -1};
    const TableLayout::Aggregate* aggregate = nullptr;
  };
  std::vector<Row> rows;
  for (const GridCell* g : cells) {
    if (std::any_of(rows.begin(), rows.end(), [&](const Row& r) { return r.name == g->table_row; })) continue;
    Row r{g->table_row, "", category_of(g->config.task), nullptr};
    if (l.by_category) r.category = categories[r.order.first].name;
    rows.push_back(r);
  }
  if (l.by_category)
    std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.order < b.order; });
  for (const auto& agg : l.aggregates) {
    Row r{agg.row, agg.category, {-1, -1}, &agg};
    auto at = rows.end();
    for (size_t i = 0; l.by_category && i < categories.size(); ++i)
      if (categories[i].name == agg.category)
        at = std::find_if(rows.begin(), rows.end(), [&](const Row& x) { return x.order.first > static_cast<int>(i); });
    rows.insert(at, r);
  }

  for (const Row& row : rows)
    for (const auto& column : columns) {
      report::TableCell cell;
      if (row.aggregate) {
        const auto members = in_column(column, &row.aggregate->tasks, "");
        if (members.empty()) continue;
        cell = pooled_cell(members, row.name, row.category, row.aggregate->tasks, artefact.name);
        cell.paper_key = replace_all(replace_all(row.aggregate->paper, "{row}", row.name), "{column}", column);
      } else if (!l.pool.empty()) {
        const auto members = in_column(column, nullptr, row.name);
        if (members.empty()) continue;
        cell = pooled_cell(members, row.name, "", l.pool, artefact.name);
        cell.paper_key = members.front()->paper_key;
      } else {
        const auto members = in_column(column, nullptr, row.name);
        if (members.empty()) continue;
        DSP_DEMAND(members.size() == 1, "artefact '" << artefact.name << "': " << members.size() << " cells fill row '"
                                                     << row.name << "', column '" << column
                                                     << "' (" << members[0]->config.task << ", " << members[1]->config.task
                                                     << "): the table's row and column templates must tell them apart");
        cell = table_cell(*members.front(), row.category);
      }
      cell.paper_note = note_of(row.name, column);
      spec.cells.push_back(std::move(cell));
    }
  return spec;
}

report::ReportLayout report_layout(const Grid& grid) {
  report::ReportLayout out;
  out.names = result_names();
  out.categories = grid.categories;
  out.figures = grid.figures;
  out.claims = grid.claims;
  for (const auto& a : grid.artefacts)
    if (a.table) out.tables.push_back(table_spec(a, grid.categories));
  // The filter diagnosis names the jaw among the action dimensions; the report does not link the tasks.
  for (const auto& entry : task_registry()) out.jaw_dims[entry.name] = task_spec(entry.name).jaw_dims();
  return out;
}

}  // namespace dspbench
