// An experiment is one file: experiments/<name>.toml names the grid, the profile and the results
// directory of a sweep (and its options), so `dspbench run NAME` replaces the triple retyped for
// every command. `dspbench run` seals the resolved experiment into the results directory as
// DIR/experiment.toml; `page` and `report` read it there when no flag names a grid or profile.
//
//   description = "The README default: NeedlePick on the readme profile"
//   grid = "readme"              # a name (grids/<name>.toml) or a .toml path
//   profile = "readme"           # a name (profiles/<name>.toml) or a .toml path
//   results = "results/readme"   # the results directory (relative to where dspbench runs)
//   only = "readme"              # optional: an artefact, or a list of them
//   jobs = 2                     # optional (default 2)
//   no_paper = false             # optional: tables without the paper's numbers
//
// A relative .toml path is looked for in the data directory first (grids/x.toml as shipped),
// then where dspbench runs. Unknown keys and wrong types are errors naming the file and line.
#pragma once

#include <string>
#include <vector>

namespace dspbench {

struct Experiment {
  std::string name;  // 'name' in the file, else the file's stem
  std::string description;
  std::string grid, profile, results;
  std::vector<std::string> only;  // empty: every artefact
  int jobs = 2;
  bool no_paper = false;
  std::string source;  // the file it was read from
  int grid_line = 0, profile_line = 0, only_line = 0;  // where the file names them (0: not read from a file)
};

// Parses an experiment; errors name `source` and the line.
Experiment parse_experiment(const std::string& toml_text, const std::string& source);
// A name loads experiments/<name>.toml from the data directory; anything ending in .toml is a path.
Experiment load_experiment(const std::string& name_or_path);
std::string experiments_directory();
std::vector<std::string> experiment_names();

// The experiment with its grid and profile resolved (a path found relative to the working
// directory made absolute, so the sealed copy names the same files from anywhere).
Experiment resolve_experiment(Experiment e);
// Loads the grid and the profile `e` names (and checks its artefacts): an error names the
// experiment file and the line of the key as well as what is wrong with the grid or profile.
void check_experiment(const Experiment& e);
// The TOML text of `e` (parse_experiment reads it back to an equal experiment).
std::string experiment_text(const Experiment& e);
// The same cells: grid, profile and only agree (jobs, results and the description do not matter).
bool same_cells(const Experiment& a, const Experiment& b);

// DIR/experiment.toml.
std::string sealed_experiment_path(const std::string& results_dir);
bool has_sealed_experiment(const std::string& results_dir);
// The sealed experiment of `results_dir` (its checksum checked).
Experiment read_sealed_experiment(const std::string& results_dir);
// Writes `e` into `results_dir` as experiment.toml (atomically, sealed). When one is there
// already it must describe the same cells, else an Error names both; it is then left as it is.
void seal_experiment(const std::string& results_dir, const Experiment& e);

}  // namespace dspbench
