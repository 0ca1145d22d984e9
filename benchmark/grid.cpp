#include "benchmark/grid.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/data_dir.hpp"
#include "core/error.hpp"
#include "core/file_format.hpp"
#include "data/action_noise.hpp"
#include "envs/env.hpp"

namespace dspbench {

namespace {

constexpr double kMaxCellsPerBlock = 20000;  // the paper's grid has a few hundred in all

std::string where(const std::string& source, const toml::node& node) {
  std::ostringstream out;
  out << source << ":" << node.source().begin.line;
  return out.str();
}

std::vector<std::string> strings_of(const toml::table& block, const char* key, const std::string& source,
                                    std::vector<std::string> fallback) {
  const toml::node* node = block.get(key);
  if (!node) return fallback;
  if (auto s = node->value<std::string>()) return {*s};
  const auto* array = node->as_array();
  DSP_DEMAND(array, where(source, *node) << ": '" << key << "' must be a string or a list of strings");
  std::vector<std::string> out;
  for (const auto& item : *array) {
    auto s = item.value<std::string>();
    DSP_DEMAND(s, where(source, item) << ": '" << key << "' must list strings");
    out.push_back(*s);
  }
  DSP_DEMAND(!out.empty(), where(source, *node) << ": '" << key << "' must not be empty");
  return out;
}

std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

std::string capitalised(std::string s) {
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

std::string default_label(const CellConfig& c) {
  if (c.method == "bc") return "BC";
  if (c.method == "dp") return c.perturbed > 0 ? "Perturbed" : "DP";
  return "DSP";
}

// Everything that makes two declared cells the same run (the seed comes later).
std::string identity_text(const CellConfig& c) {
  CellConfig copy = c;
  copy.seed = 0;
  KeyValues all = copy.identity();
  all.emplace_back("filter_clean", c.filter_clean ? "true" : "false");
  return canonical_text(all);
}

bool is_registered(const std::string& task) {
  for (const auto& entry : task_registry())
    if (entry.name == task) return true;
  return false;
}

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
    DSP_DEMAND(false, at << ": " << e.what());
  }
}

}  // namespace

const Artefact& Grid::artefact(const std::string& name) const {
  std::vector<std::string> names;
  for (const auto& a : artefacts) {
    if (a.name == name) return a;
    names.push_back(a.name);
  }
  DSP_DEMAND(false, unknown_name_message("artefact", name, names) << " in grid " << source);
  return artefacts.front();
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

Grid parse_grid(const std::string& text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    DSP_DEMAND(false, source << ":" << e.source().begin.line << ": " << e.description());
  }
  for (const auto& [key, node] : root)
    DSP_DEMAND(key.str() == "sets" || key.str() == "artefact",
               where(source, node) << ": unknown grid key '" << key.str() << "' (known: sets, artefact)");
  std::map<std::string, std::vector<std::string>> sets;
  if (const toml::node* node = root.get("sets")) {
    const auto* table = node->as_table();
    DSP_DEMAND(table, where(source, *node) << ": 'sets' must be a table of task lists");
    for (const auto& [name, list] : *table) sets[std::string(name.str())] = strings_of(*table, std::string(name.str()).c_str(), source, {});
  }
  const auto* artefacts = root.get_as<toml::array>("artefact");
  DSP_DEMAND(artefacts && !artefacts->empty(), source << ": no [[artefact]] declared");

  Grid grid;
  grid.source = source;
  for (const auto& node : *artefacts) {
    const auto* a = node.as_table();
    DSP_DEMAND(a, where(source, node) << ": each [[artefact]] must be a table");
    for (const auto& [key, value] : *a) {
      static const std::set<std::string> known = {"name", "kind", "description", "cells"};
      DSP_DEMAND(known.count(std::string(key.str())),
                 where(source, value) << ": unknown artefact key '" << key.str() << "' (known: name, kind, description, cells)");
    }
    Artefact artefact;
    auto name = (*a)["name"].value<std::string>();
    DSP_DEMAND(name && !name->empty(), where(source, node) << ": an artefact needs a 'name'");
    artefact.name = *name;
    for (const auto& other : grid.artefacts)
      DSP_DEMAND(other.name != artefact.name, where(source, node) << ": artefact '" << artefact.name << "' is declared twice");
    artefact.kind = (*a)["kind"].value_or(std::string("table"));
    DSP_DEMAND(artefact.kind == "table" || artefact.kind == "figure",
               where(source, node) << ": artefact kind must be 'table' or 'figure', got '" << artefact.kind << "'");
    artefact.description = (*a)["description"].value_or(std::string());
    const auto* blocks = a->get_as<toml::array>("cells");
    DSP_DEMAND(blocks && !blocks->empty(), where(source, node) << ": artefact '" << artefact.name << "' has no [[artefact.cells]]");
    std::set<std::string> seen;
    for (const auto& block_node : *blocks) {
      const auto* block = block_node.as_table();
      DSP_DEMAND(block, where(source, block_node) << ": [[artefact.cells]] must be a table");
      const std::string at = where(source, block_node);
      for (const auto& [key, value] : *block) {
        static const std::set<std::string> known = {"tasks", "mixes", "noise", "methods", "threshold",
                                                    "mode", "label", "paper", "filter_clean"};
        DSP_DEMAND(known.count(std::string(key.str())),
                   where(source, value) << ": unknown cell key '" << key.str()
                                        << "' (known: tasks, mixes, noise, methods, threshold, mode, label, paper, filter_clean)");
      }
      std::vector<std::string> tasks = strings_of(*block, "tasks", source, {});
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
        DSP_DEMAND(n && n_tilde, where(source, m) << ": each mix must be [N, Ñ] (two integers)");
        constexpr int64_t kMaxEpisodes = 1000000;
        DSP_DEMAND(std::abs(n->get()) <= kMaxEpisodes && std::abs(n_tilde->get()) <= kMaxEpisodes,
                   where(source, m) << ": episode counts above " << kMaxEpisodes << " are not supported");
        mixes.emplace_back(static_cast<int>(n->get()), static_cast<int>(n_tilde->get()));
      }
      const auto noises = strings_of(*block, "noise", source, {"none"});
      const auto methods = strings_of(*block, "methods", source, {});
      DSP_DEMAND(!methods.empty(), at << ": a cell block needs 'methods'");
      const auto thresholds = strings_of(*block, "threshold", source, {"paper"});
      const auto modes = strings_of(*block, "mode", source, {"online"});
      const std::string label = (*block)["label"].value_or(std::string());
      const std::string paper = (*block)["paper"].value_or(std::string());
      const bool filter_clean = (*block)["filter_clean"].value_or(true);
      // A block expands to the product of its lists; a runaway one is a typo, not a plan.
      const double expanded = double(tasks.size()) * mixes.size() * noises.size() * methods.size() *
                              thresholds.size() * modes.size();
      DSP_DEMAND(expanded <= kMaxCellsPerBlock, at << ": this cell block expands to " << expanded
                                                   << " cells (tasks x mixes x noise x methods x threshold x mode); "
                                                   << "more than " << kMaxCellsPerBlock << " is surely a mistake");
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
                  c.noise = perturbed > 0 ? noise : "none";
                  c.threshold = threshold == "paper" ? (trajectory_type(c.noise) > 0 ? "strict" : "mean") : threshold;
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
                    t = replace_all(t, "{threshold}", c.method == "dsp" ? c.threshold : "none");
                    t = replace_all(t, "{mode}", capitalised(c.mode));
                    return t;
                  };
                  cell.label = label.empty() ? default_label(c) : fill(label);
                  cell.paper_key = replace_all(fill(paper), "{label}", cell.label);
                  cell.skip_reason = skip_reason(c);
                  if (seen.insert(identity_text(c)).second) artefact.cells.push_back(cell);
                }
    }
    grid.artefacts.push_back(std::move(artefact));
  }
  return grid;
}

std::string grids_directory() { return data_path("grids"); }

Grid load_grid(const std::string& name_or_path) {
  const bool is_path = name_or_path.size() > 5 && name_or_path.substr(name_or_path.size() - 5) == ".toml";
  const std::string path = is_path ? name_or_path : grids_directory() + "/" + name_or_path + ".toml";
  if (!file_exists(path)) {
    if (is_path) DSP_DEMAND(false, "cannot read grid '" << path << "': no such file");
    std::vector<std::string> names;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(grids_directory(), ec))
      if (entry.path().extension() == ".toml") names.push_back(entry.path().stem().string());
    DSP_DEMAND(false, unknown_name_message("grid", name_or_path, names));
  }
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
    DSP_DEMAND(false, "--shard must be I/N (e.g. 2/4), got '" << text << "'");
  }
  DSP_DEMAND(count >= 1 && index >= 1 && index <= count, "--shard I/N needs 1 <= I <= N, got '" << text << "'");
  return {index, count};
}

std::vector<PlannedCell> shard_cells(const std::vector<PlannedCell>& cells, int index, int count) {
  std::vector<PlannedCell> out;
  int runnable = 0;
  for (const auto& c : cells) {  // `cells` is sorted by key, so the deal is the same on every node
    if (!c.skip_reason.empty()) {
      out.push_back(c);
      continue;
    }
    if (runnable++ % count == index - 1) out.push_back(c);
  }
  return out;
}

// ---------------------------------------------------------------- cost model
// CPU-seconds on the development machine (2-vCPU Zen 5): the diffusion cases are
// dspbench_micro's medians with two processes side by side, one thread each, as the sweep runs
// its cells (stage 1 7.5–8.0 ms, stage 2 14.6–15.4 ms; the sampling pass alone on one thread);
// `dspbench train` at 200 vs 1200 BC steps for the BC slope; BM_EnvStep for the env steps. At the
// paper's network (hidden 512, emb 128) and batch 256; a step scales with batch × hidden²
// relative to that.
namespace cost {
constexpr double kDiffusionStep = 0.0078;  // s per stage-1 / DP step, one core of two busy
constexpr double kStage2Step = 0.0150;     // s per DSP stage-2 step (5-step sampling of the batch + kept-row update)
constexpr double kBcStep = 0.0062;        // s per BC step (train slope)
constexpr double kSamplePass = 0.0103;     // s per 5-step sampling pass on 256 samples
constexpr double kCellOverhead = 0.3;     // s per cell: process, normalisation, file writes
// s per env step (physics + expert), BM_EnvStep CPU time; tasks not measured yet get 0.5 ms.
double env_step(const std::string& task) {
  if (task == "NeedleReach") return 0.00030;
  if (task == "GauzeRetrieve") return 0.00018;
  if (task == "NeedlePick") return 0.00042;
  if (task == "PegTransfer") return 0.0026;
  if (task == "NeedleRegrasp") return 0.00023;
  if (task == "BiPegTransfer") return 0.00525;  // six 6-hull blocks
  return 0.0005;
}
constexpr int kUnknownHorizon = 100;      // tasks not registered yet
}  // namespace cost

double estimated_cpu_seconds(const CellConfig& c, const Profile& p) {
  const double scale = (static_cast<double>(p.batch_size) / 256.0) *
                       (static_cast<double>(p.hidden_dim) / 512.0) * (static_cast<double>(p.hidden_dim) / 512.0);
  const double width = (static_cast<double>(p.hidden_dim) / 512.0) * (static_cast<double>(p.hidden_dim) / 512.0);
  int horizon = cost::kUnknownHorizon;
  for (const auto& entry : task_registry())
    if (entry.name == c.task) horizon = task_spec(c.task).horizon;
  // Evaluation: one policy call per time step for all episodes at once.
  const double eval_share = static_cast<double>(p.eval_episodes) / 256.0;
  double train = 0, inference_per_call = 0;
  if (c.method == "bc") {
    train = p.bc_steps * cost::kBcStep * scale;
    inference_per_call = cost::kBcStep / 3 * width * eval_share;  // forward only
  } else if (c.method == "dp") {
    train = p.dp_steps * cost::kDiffusionStep * scale;
    inference_per_call = cost::kSamplePass * width * eval_share;
  } else {
    train = (p.dsp_stage1_steps * cost::kDiffusionStep + p.dsp_stage2_steps * cost::kStage2Step) * scale;
    inference_per_call = cost::kSamplePass * width * eval_share;
  }
  const double env = cost::env_step(c.task);
  const double demos = (1.2 * c.clean + c.perturbed) * horizon * env;  // ~1.2 tries per kept clean episode
  const double eval = p.eval_episodes * horizon * env + horizon * inference_per_call;
  return cost::kCellOverhead + train + demos + eval;
}

}  // namespace dspbench
