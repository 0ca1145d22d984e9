#include "benchmark/grid.hpp"
#include "benchmark/grid_claims.hpp"
#include "benchmark/grid_figures.hpp"
#include "benchmark/grid_keys.hpp"
#include "benchmark/grid_tables.hpp"
#include "benchmark/shared_work.hpp"

#include <toml++/toml.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/data_dir.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"
#include "core/number_text.hpp"
#include "core/text.hpp"
#include "core/toml_check.hpp"
#include "data/action_noise.hpp"
#include "dsp/thresholds/thresholds.hpp"
#include "envs/env.hpp"

namespace dspbench {

namespace {

constexpr double kMaxCellsPerBlock = 20000;  // the paper's grid has a few hundred in all
// And over the whole grid: blocks that each pass would still plan millions of cells (gigabytes
// and minutes before --dry-run prints anything).
constexpr double kMaxCellsPerGrid = 50000;

// Every name of a list must be known, whether or not a cell of the block uses it (a noise
// with Ñ = 0, a mode for bc): a typo is never silently the default.
void demand_known(const std::vector<std::string>& names, const std::vector<std::string>& known, const char* what,
                  const std::string& at) {
  for (const auto& name : names)
    DSP_DEMAND(std::find(known.begin(), known.end(), name) != known.end(),
               at << ": " << unknown_name_message(what, name, known));
}

using text::capitalised;
using text::replace_all;

std::string default_label(const CellConfig& c) { return find_method(c.method).label_for(c.perturbed); }

// Everything that makes two declared cells the same run (the seed comes later).
std::string identity_text(const CellConfig& c) {
  CellConfig copy = c;
  copy.seed = 0;
  KeyValues all = copy.identity();
  all.emplace_back("filter_clean", c.filter_clean ? "true" : "false");
  return canonical_text(all);
}

// A block's `trajectory_type`: which trajectory-level type its noise "trajectory" means, per task
// (the paper's filter_modes and mixes tables do not name it; their numbers match noise_types'
// Type 1 for five tasks and Type 2 for PegTransfer).
struct TrajectoryTypes {
  bool declared = false;
  std::string fallback;
  std::map<std::string, std::string> by_task;
  const std::string& of(const std::string& task) const {
    const auto it = by_task.find(task);
    return it == by_task.end() ? fallback : it->second;
  }
};

TrajectoryTypes trajectory_types_of(const toml::table& block, const std::string& source) {
  TrajectoryTypes out;
  const toml::node* node = block.get("trajectory_type");
  if (!node) return out;
  const auto* table = node->as_table();
  DSP_DEMAND(table, toml_line(source, *node) << ": 'trajectory_type' must be a table, e.g. { default = \"type1\", PegTransfer = \"type2\" }");
  out.declared = true;
  for (const auto& [key, value] : *table) {
    const std::string name(key.str());
    const auto type = value.value_exact<std::string>();
    DSP_DEMAND(type && trajectory_type(*type) > 0,
               toml_line(source, value) << ": trajectory_type." << name << " must be \"type1\", \"type2\" or \"type3\"");
    if (name == "default") out.fallback = *type;
    else out.by_task[name] = *type;
  }
  DSP_DEMAND(!out.fallback.empty(), toml_line(source, *node) << ": 'trajectory_type' needs a 'default' type");
  return out;
}

bool is_registered(const std::string& task) { return task_registry().lookup(task) != nullptr; }

// The paper's ten tasks: a grid may name one before it is registered (the cell is skipped).
const std::vector<std::string>& paper_tasks() {
  static const std::vector<std::string> names = {"NeedleReach", "GauzeRetrieve", "NeedlePick", "PegTransfer",
                                                 "NeedleRegrasp", "BiPegTransfer", "ECMReach", "MisOrient",
                                                 "StaticTrack", "ActiveTrack"};
  return names;
}

// A registered task is validated as is; an unregistered one must be a paper task, and the rest
// of the cell is validated against a registered stand-in, so a typo never passes as a skip.
void validate_declared(const CellConfig& c, const std::string& at) {
  try {
    if (is_registered(c.task)) {
      c.validate();
      return;
    }
    DSP_DEMAND(std::find(paper_tasks().begin(), paper_tasks().end(), c.task) != paper_tasks().end(),
               unknown_name_message("task", c.task, paper_tasks()));
    if (task_registry().empty()) return;
    CellConfig probe = c;
    probe.task = task_registry().front().name;
    probe.validate();
  } catch (const Error& e) {
    DSP_FAIL(at << ": " << e.what());
  }
}

}  // namespace

const Artefact& Grid::artefact(const std::string& name) const {
  std::vector<std::string> names;
  for (const auto& a : artefacts) {
    if (a.name == name) return a;
    names.push_back(a.name);
  }
  DSP_FAIL(unknown_name_message("artefact", name, names) << " in grid " << source);
}

report::ResultNames result_names() {
  report::ResultNames n;
  n.tasks = paper_tasks();
  for (const auto& t : task_registry())
    if (std::find(n.tasks.begin(), n.tasks.end(), t.name) == n.tasks.end()) n.tasks.emplace_back(t.name);
  n.methods = method_registry().names();
  n.noises = noise_names();
  n.noises.push_back("none");
  n.thresholds = thresholds::threshold_names();
  n.thresholds.push_back("none");
  return n;
}

std::string skip_reason(const CellConfig& c) {
  if (!is_registered(c.task)) return "task " + c.task + " is not registered yet";
  const int type = c.perturbed > 0 ? trajectory_type(c.noise) : 0;
  if (type > 0) {
    bool has = false;
    for (const auto& p : task_spec(c.task).perturbations) has = has || p.number == type;
    if (!has) return c.task + " has no trajectory-level perturbation type " + std::to_string(type);
  }
  return "";
}

namespace {
// Where a grid name or path is read from; throws naming the grid (and the known names) when it is missing.
std::string grid_path(const std::string& name_or_path) {
  const bool is_path = name_or_path.size() > 5 && name_or_path.substr(name_or_path.size() - 5) == ".toml";
  const std::string path = is_path ? name_or_path : grids_directory() + "/" + name_or_path + ".toml";
  if (!file_exists(path)) {
    std::error_code ec;
    if (is_path)
      DSP_FAIL("cannot read grid '" << path << "': "
                                    << (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(grids_directory(), ec))
      if (entry.path().extension() == ".toml") names.push_back(entry.path().stem().string());
    DSP_FAIL(unknown_name_message("grid", name_or_path, names));
  }
  return path;
}

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  return std::filesystem::equivalent(a, b, ec);
}

Grid parse_grid_text(const std::string& text, const std::string& source, bool follow_page_from);
}  // namespace

Grid parse_grid(const std::string& text, const std::string& source) { return parse_grid_text(text, source, true); }

namespace {
Grid parse_grid_text(const std::string& text, const std::string& source, bool follow_page_from) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    DSP_FAIL(source << ":" << e.source().begin.line << ": " << e.description());
  }
  for (const auto& [key, node] : root)
    DSP_DEMAND(key.str() == "sets" || key.str() == "artefact" || key.str() == "category" || key.str() == "figure" ||
                   key.str() == "claim" || key.str() == "page_from",
               toml_line(source, node) << ": unknown grid key '" << key.str()
                                       << "' (known: sets, category, artefact, figure, claim, page_from)");
  std::map<std::string, std::vector<std::string>> sets;
  if (const toml::node* node = root.get("sets")) {
    const auto* table = node->as_table();
    DSP_DEMAND(table, toml_line(source, *node) << ": 'sets' must be a table of task lists");
    for (const auto& [name, list] : *table) sets[std::string(name.str())] = toml_strings(*table, std::string(name.str()).c_str(), source, {});
  }
  const auto* artefacts = root.get_as<toml::array>("artefact");
  DSP_DEMAND(artefacts && !artefacts->empty(), source << ": no [[artefact]] declared");

  Grid grid;
  grid.source = source;
  grid.categories = parse_categories(root, source, sets, paper_tasks());
  grid.figures = parse_figures(root, source, sets, paper_tasks());
  grid.claims = parse_claims(root, source, sets, paper_tasks());
  // page_from = "<grid>": the page draws that grid's figures and checks its claims, so a grid
  // that runs a subset of the paper's cells need not repeat the paper's declarations. Only one
  // step is followed (the named grid is read without following its own page_from), so a grid
  // naming itself, or two naming each other, is refused instead of recursing without end.
  if (const toml::node* node = root.get("page_from")) {
    const std::string at = toml_line(source, *node);
    const std::string from = toml_string(root, "page_from", source, "");
    DSP_DEMAND(grid.figures.empty() && grid.claims.empty(),
               at << ": 'page_from' takes the figures and claims of grid '" << from
                  << "'; this grid declares its own too (keep one of the two)");
    grid.page_from = from;
    if (follow_page_from) {
      Grid other;
      std::string other_path;
      try {
        other_path = grid_path(from);
        DSP_DEMAND(!same_file(other_path, source), "it names this grid itself");
        other = parse_grid_text(file_format::read_input(other_path), other_path, false);
      } catch (const Error& e) {
        DSP_FAIL(at << ": page_from: " << e.what());
      }
      if (!other.page_from.empty()) {
        std::string next;  // where the named grid's own page_from leads, if anywhere
        try {
          next = grid_path(other.page_from);
        } catch (const Error&) {
        }
        const bool cycle = !next.empty() && same_file(next, source);
        DSP_DEMAND(!cycle, at << ": page_from: a cycle: '" << source << "' takes its page from '" << from
                              << "', which takes its page from '" << other.page_from << "'");
        DSP_FAIL(at << ": grid '" << from << "' itself takes its page from '" << other.page_from
                    << "'; name that grid instead");
      }
      grid.figures = other.figures;
      grid.claims = other.claims;
    }
  }
  double declared = 0;  // cells of every block so far, before duplicates are merged
  for (const auto& node : *artefacts) {
    const auto* a = node.as_table();
    DSP_DEMAND(a, toml_line(source, node) << ": each [[artefact]] must be a table");
    for (const auto& [key, value] : *a) {
      static const std::set<std::string> known = {"name", "kind", "description", "cells", "table"};
      DSP_DEMAND(known.count(std::string(key.str())),
                 toml_line(source, value) << ": unknown artefact key '" << key.str() << "' (known: name, kind, description, cells, table)");
    }
    Artefact artefact;
    artefact.name = toml_string(*a, "name", source, "");
    DSP_DEMAND(!artefact.name.empty(), toml_line(source, node) << ": an artefact needs a 'name'");
    // The name becomes artefacts/<name>.csv: no separators, dots or anything a shell or a path
    // would read specially, checked now rather than after every cell has run.
    DSP_DEMAND(artefact.name.size() <= 64 && artefact.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz"
                                                                              "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") ==
                                                 std::string::npos && artefact.name[0] != '-',
               toml_line(source, node) << ": artefact name '" << artefact.name
                                   << "' must be 1-64 letters, digits, '_' or '-' (not starting with '-'): it names files");
    for (const auto& other : grid.artefacts)
      DSP_DEMAND(other.name != artefact.name, toml_line(source, node) << ": artefact '" << artefact.name << "' is declared twice");
    artefact.kind = toml_string(*a, "kind", source, "table");
    DSP_DEMAND(artefact.kind == "table" || artefact.kind == "figure",
               toml_line(source, node) << ": artefact kind must be 'table' or 'figure', got '" << artefact.kind << "'");
    artefact.description = grid_keys::caption_of(*a, "description", source, "");
    if (const toml::node* t = a->get("table")) artefact.table = parse_table_layout(*t, source, sets, paper_tasks());
    const TableLayout no_layout;
    const TableLayout& layout = artefact.table ? *artefact.table : no_layout;
    const auto* blocks = a->get_as<toml::array>("cells");
    DSP_DEMAND(blocks && !blocks->empty(), toml_line(source, node) << ": artefact '" << artefact.name << "' has no [[artefact.cells]]");
    std::set<std::string> seen;
    for (const auto& block_node : *blocks) {
      const auto* block = block_node.as_table();
      DSP_DEMAND(block, toml_line(source, block_node) << ": [[artefact.cells]] must be a table");
      const std::string at = toml_line(source, block_node);
      for (const auto& [key, value] : *block) {
        static const std::set<std::string> known = {"tasks", "mixes", "noise", "methods", "threshold", "mode",
                                                    "label", "paper", "filter_clean", "trajectory_type", "row"};
        DSP_DEMAND(known.count(std::string(key.str())),
                   toml_line(source, value) << ": unknown cell key '" << key.str()
                                        << "' (known: tasks, mixes, noise, methods, threshold, mode, label, paper, "
                                           "filter_clean, trajectory_type, row)");
      }
      std::vector<std::string> tasks = toml_strings(*block, "tasks", source, {});
      DSP_DEMAND(!tasks.empty(), at << ": a cell block needs 'tasks'");
      if (tasks.size() == 1 && sets.count(tasks[0])) tasks = sets[tasks[0]];
      std::vector<std::pair<int, int>> mixes;
      const auto* mix_array = block->get_as<toml::array>("mixes");
      DSP_DEMAND(mix_array && !mix_array->empty(), at << ": a cell block needs 'mixes' = [[N, Ñ], ...]");
      for (const auto& m : *mix_array) {
        const auto* pair = m.as_array();
        // as_integer, not value<int64_t>: toml++ converts floats (e.g. 3e22) with undefined behaviour.
        const auto* n = pair && pair->size() == 2 ? (*pair)[0].as_integer() : nullptr;
        const auto* n_tilde = pair && pair->size() == 2 ? (*pair)[1].as_integer() : nullptr;
        DSP_DEMAND(n && n_tilde, toml_line(source, m) << ": each mix must be [N, Ñ] (two integers)");
        constexpr int64_t kMaxEpisodes = 1000000;
        DSP_DEMAND(std::abs(n->get()) <= kMaxEpisodes && std::abs(n_tilde->get()) <= kMaxEpisodes,
                   toml_line(source, m) << ": episode counts above " << kMaxEpisodes << " are not supported");
        mixes.emplace_back(static_cast<int>(n->get()), static_cast<int>(n_tilde->get()));
      }
      const auto noises = toml_strings(*block, "noise", source, {"none"});
      std::vector<std::string> known_noises = noise_names();
      known_noises.push_back("none");
      known_noises.push_back("trajectory");  // resolved per task through trajectory_type
      demand_known(noises, known_noises, "noise", at);
      const auto methods = toml_strings(*block, "methods", source, {});
      DSP_DEMAND(!methods.empty(), at << ": a cell block needs 'methods'");
      const auto thresholds = toml_strings(*block, "threshold", source, {"paper"});
      std::vector<std::string> known_thresholds = thresholds::threshold_names();
      known_thresholds.push_back("paper");
      demand_known(thresholds, known_thresholds, "threshold", at);
      const auto modes = toml_strings(*block, "mode", source, {"online"});
      demand_known(modes, {"online", "offline"}, "mode", at);
      const std::string label = grid_keys::label_of(*block, "label", source, "");
      const std::string paper = grid_keys::label_of(*block, "paper", source, "");
      const std::string row = grid_keys::label_of(*block, "row", source, layout.row);
      DSP_DEMAND(artefact.table || !block->get("row"), at << ": 'row' places a cell in the artefact's table; declare [artefact.table] first");
      bool filter_clean = false;  // only D̃ is filtered, as the paper writes (TrainOptions::filter_clean)
      if (const toml::node* fc = block->get("filter_clean")) {
        DSP_DEMAND(fc->is_boolean(), toml_line(source, *fc) << ": 'filter_clean' must be true or false, got "
                                                            << toml_type_name(*fc));
        filter_clean = *fc->value<bool>();
      }
      const TrajectoryTypes trajectory = trajectory_types_of(*block, source);
      for (const auto& [task, type] : trajectory.by_task)
        DSP_DEMAND(std::find(paper_tasks().begin(), paper_tasks().end(), task) != paper_tasks().end(),
                   at << ": trajectory_type: " << unknown_name_message("task", task, paper_tasks()));
      if (std::find(noises.begin(), noises.end(), "trajectory") != noises.end())
        DSP_DEMAND(trajectory.declared, at << ": noise 'trajectory' needs 'trajectory_type' = { default = \"type1\", <task> = ... }");
      // A block expands to the product of its lists; a runaway one is a typo, not a plan.
      const double expanded = double(tasks.size()) * mixes.size() * noises.size() * methods.size() *
                              thresholds.size() * modes.size();
      DSP_DEMAND(expanded <= kMaxCellsPerBlock, at << ": this cell block expands to " << expanded
                                                   << " cells (tasks x mixes x noise x methods x threshold x mode); "
                                                   << "more than " << kMaxCellsPerBlock << " is surely a mistake");
      declared += expanded;
      DSP_DEMAND(declared <= kMaxCellsPerGrid, at << ": the grid's cell blocks expand to " << declared
                                                  << " cells up to this one; more than " << kMaxCellsPerGrid
                                                  << " in one grid is surely a mistake");
      for (const auto& task : tasks)
        for (const auto& [clean, perturbed] : mixes)
          for (const auto& noise : noises)
            for (const auto& method : methods)
              for (const auto& threshold : thresholds)
                for (const auto& mode : modes) {
                  GridCell cell;
                  CellConfig& c = cell.config;
                  c.task = task;
                  c.method = method;
                  c.clean = clean;
                  c.perturbed = perturbed;
                  c.noise = perturbed > 0 ? (noise == "trajectory" ? trajectory.of(task) : noise) : "none";
                  c.threshold = threshold == "paper" ? grid_keys::paper_threshold(c.noise) : threshold;
                  c.mode = mode;
                  c.filter_clean = filter_clean;
                  validate_declared(c, at);
                  const bool level_known = c.noise != "none";
                  const std::string level = trajectory_type(c.noise) > 0 ? "Trajectory" : "Action";
                  auto fill = [&](std::string t) {
                    t = replace_all(t, "{task}", c.task);
                    t = replace_all(t, "{noise}", capitalised(c.noise));
                    t = replace_all(t, "{level}", level_known ? level : "Clean");
                    t = replace_all(t, "{N}", std::to_string(c.clean));
                    t = replace_all(t, "{Ntilde}", std::to_string(c.perturbed));
                    t = replace_all(t, "{threshold}", find_method(c.method).filters ? c.threshold : "none");
                    t = replace_all(t, "{mode}", capitalised(c.mode));
                    return t;
                  };
                  cell.label = label.empty() ? default_label(c) : fill(label);
                  cell.paper_key = replace_all(fill(paper), "{label}", cell.label);
                  // {mix_label}: the method's name on a mix whatever the mix (dp: "Perturbed").
                  auto fill_table = [&](const std::string& t) {
                    return replace_all(replace_all(fill(t), "{label}", cell.label), "{mix_label}",
                                       find_method(c.method).label_for(/*perturbed_episodes=*/1));
                  };
                  cell.table_row = fill_table(row);
                  cell.table_column = fill_table(layout.column);
                  if (noise == "trajectory") {
                    cell.trajectory_default = trajectory.fallback;
                    cell.trajectory_by_task = trajectory.by_task;
                  }
                  cell.skip_reason = skip_reason(c);
                  cell.declared_noise = perturbed > 0 ? noise : "none";
                  if (seen.insert(identity_text(c)).second) artefact.cells.push_back(cell);
                }
    }
    grid.artefacts.push_back(std::move(artefact));
  }
  return grid;
}
}  // namespace

std::string grids_directory() { return data_path("grids"); }

Grid load_grid(const std::string& name_or_path) {
  const std::string path = grid_path(name_or_path);
  return parse_grid(file_format::read_input(path), path);
}

std::vector<PlannedCell> plan_cells(const Grid& grid, const Profile& profile, const std::string& only) {
  if (!only.empty()) grid.artefact(only);  // names the known artefacts on a typo
  std::map<std::string, PlannedCell> by_key;
  for (const auto& artefact : grid.artefacts) {
    if (!only.empty() && artefact.name != only) continue;
    for (const auto& cell : artefact.cells)
      for (uint64_t seed : profile.seeds) {
        CellConfig c = cell.config;
        c.seed = seed;
        const std::string key = cell_key(c, profile);
        auto [it, inserted] = by_key.try_emplace(key);
        PlannedCell& p = it->second;
        if (inserted) {
          p.config = c;
          p.key = key;
          p.skip_reason = cell.skip_reason;
          p.cost_seconds = estimated_cpu_seconds(c, profile);
        }
        if (std::find(p.artefacts.begin(), p.artefacts.end(), artefact.name) == p.artefacts.end())
          p.artefacts.push_back(artefact.name);
      }
  }
  std::vector<PlannedCell> out;
  for (auto& [key, p] : by_key) out.push_back(std::move(p));
  return out;
}

std::pair<int, int> parse_shard(const std::string& text) {
  const size_t slash = text.find('/');
  int index = 0, count = 0;
  try {
    DSP_DEMAND(slash != std::string::npos, "");
    size_t used = 0;
    index = std::stoi(text.substr(0, slash), &used);
    DSP_DEMAND(used == slash, "");
    count = std::stoi(text.substr(slash + 1), &used);
    DSP_DEMAND(used == text.size() - slash - 1, "");
  } catch (const std::exception&) {
    DSP_FAIL("--shard must be I/N (e.g. 2/4), got '" << text << "'");
  }
  DSP_DEMAND(count >= 1 && index >= 1 && index <= count, "--shard I/N needs 1 <= I <= N, got '" << text << "'");
  return {index, count};
}

std::vector<PlannedCell> shard_cells(const std::vector<PlannedCell>& cells, const Profile& profile, int index, int count) {
  std::vector<PlannedCell> runnable;
  for (const auto& c : cells)
    if (c.skip_reason.empty()) runnable.push_back(c);
  // `cells` is sorted by key and the jobs are a function of it, so the deal is the same on every node.
  std::vector<uint8_t> mine(runnable.size(), 0);
  int job_number = 0;
  for (const SharedJob& job : plan_jobs(runnable, profile)) {
    const bool ours = job_number++ % count == index - 1;
    for (size_t i : job.cells) mine[i] = ours;
    for (const auto& twin : job.twins) mine[twin.second] = ours;
  }
  std::vector<PlannedCell> out;
  size_t r = 0;
  for (const auto& c : cells) {
    if (!c.skip_reason.empty()) out.push_back(c);
    else if (mine[r++]) out.push_back(c);
  }
  return out;
}

// ---------------------------------------------------------------- cost model
// CPU-seconds on the development machine (2-vCPU Zen 5): a method's training and policy call
// come from its registry entry (benchmark/methods.cpp), a task's env step from its own
// (envs/registry.cpp). Training scales with batch × hidden² relative to batch 256, hidden 512;
// a policy call with hidden² and the share of 256 rows an evaluation batch fills.
namespace cost {
constexpr double kCellOverhead = 0.3;     // s per cell: process, normalisation, file writes
constexpr int kUnknownHorizon = 100;      // tasks not registered yet
constexpr double kUnknownEnvStep = 0.0005;
}  // namespace cost

namespace {
struct TaskCost {
  int horizon = cost::kUnknownHorizon;
  double env = cost::kUnknownEnvStep;
};
TaskCost task_cost(const std::string& name) {
  TaskCost t;
  if (const TaskEntry* task = task_registry().lookup(name)) {
    t.horizon = task_spec(name).horizon;
    t.env = task->step_seconds;
  }
  return t;
}
}  // namespace

double estimated_demo_seconds(const std::string& task, int clean, int perturbed) {
  const TaskCost t = task_cost(task);
  return (1.2 * clean + perturbed) * t.horizon * t.env;  // ~1.2 tries per kept clean episode
}

CostParts estimated_cost_parts(const CellConfig& c, const Profile& p) {
  const double width = (static_cast<double>(p.hidden_dim) / 512.0) * (static_cast<double>(p.hidden_dim) / 512.0);
  const double scale = (static_cast<double>(p.batch_size) / 256.0) * width;
  const TaskCost task = task_cost(c.task);
  const int horizon = task.horizon;
  const MethodEntry& method = find_method(c.method);
  TrainCost work;
  work.scored = c.perturbed > 0 || c.filter_clean;
  work.offline = c.mode == "offline";
  work.scored_rows = static_cast<long>(c.perturbed + (c.filter_clean ? c.clean : 0)) * horizon;
  CostParts parts;
  parts.overhead = cost::kCellOverhead;
  parts.train = method.train_seconds(p, work) * scale;
  // Evaluation: one policy call per time step for all episodes at once.
  const double inference_per_call = method.call_seconds * width * (static_cast<double>(p.eval_episodes) / 256.0);
  parts.demos = estimated_demo_seconds(c.task, c.clean, c.perturbed);
  // With eval_every, one evaluation per checkpoint; a checkpoint at the last step is the final
  // evaluation (benchmark/cell.cpp reuses it), else the final one comes on top.
  const int planned = method.planned_steps(p);
  const int checkpoints = p.eval_every > 0 ? planned / p.eval_every : 0;
  const int evaluations = checkpoints + (checkpoints > 0 && planned % p.eval_every == 0 ? 0 : 1);
  const double one_evaluation = p.eval_episodes * horizon * task.env + horizon * inference_per_call;
  parts.evaluation = evaluations * one_evaluation;
  if (method.stage1) {
    const int steps = method.stage1->steps(p);
    parts.stage1 = method.stage1->seconds(p) * scale + (p.eval_every > 0 ? steps / p.eval_every : 0) * one_evaluation;
  }
  return parts;
}

double estimated_cpu_seconds(const CellConfig& c, const Profile& p) { return estimated_cost_parts(c, p).total(); }

// ---------------------------------------------------------------- memory
double estimated_peak_bytes(const CellConfig& c, const Profile& p) {
  const double h = p.hidden_dim, e = p.emb_dim, batch = p.batch_size;
  const double workspaces = find_method(c.method).filters ? 2 : 1;
  const double workspace = batch * (28 * h + 17.5 * e + 64) * sizeof(float);
  const double parameters = (3 * e * h + 2 * h * h + 2 * e * e) * 5 * sizeof(float);  // value, gradient, 2 moments, EMA
  constexpr double kRest = 256.0 * 1024 * 1024;
  return workspaces * workspace + parameters + kRest;
}

double physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0;
}

double demand_memory_for(const std::vector<PlannedCell>& cells, const Profile& profile, int jobs,
                         const std::string& profile_flag) {
  double peak = 0;
  int runnable = 0;
  for (const auto& c : cells)
    if (c.skip_reason.empty()) peak = std::max(peak, estimated_peak_bytes(c.config, profile)), ++runnable;
  const int at_once = std::max(1, std::min(jobs, runnable));
  const double have = physical_memory_bytes();
  auto gb = [](double bytes) { return text::fixed(bytes / 1e9, 1); };
  DSP_DEMAND(have <= 0 || peak * at_once <= have,
             "--profile '" << profile_flag << "': a cell needs about " << gb(peak) << " GB at its peak (batch_size "
                           << profile.batch_size << ", hidden_dim " << profile.hidden_dim << ", emb_dim " << profile.emb_dim
                           << "); " << at_once << " at once (--jobs " << jobs << ") need about " << gb(peak * at_once)
                           << " GB, more than this machine's " << gb(have)
                           << " GB; lower batch_size, hidden_dim or emb_dim, or --jobs");
  return peak;
}

}  // namespace dspbench
