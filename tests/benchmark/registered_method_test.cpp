// A method registered only in this file reaches the grid, the sweep, results.csv and an artefact
// table with no edit anywhere else: adding a method is one file plus one registry line.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>

#include "benchmark/grid.hpp"
#include "benchmark/sweep.hpp"
#include "core/file_format.hpp"
#include "core/method.hpp"
#include "core/profile.hpp"
#include "core/rng.hpp"
#include "tests/benchmark/command.hpp"

namespace dspbench {
namespace {

// The mean of the training actions, whatever the observation: trains in no time, and no real
// method is likely to be mistaken for it.
class MeanActionPolicy : public Policy {
 public:
  explicit MeanActionPolicy(Eigen::RowVectorXf mean) : mean_(std::move(mean)) {}
  void act(const MatRM& inputs, MatRM& actions, Rng&) override { actions = mean_.replicate(inputs.rows(), 1); }

 private:
  Eigen::RowVectorXf mean_;
};

// Its own profile section, [method.mean_action]: the mean is scaled by `shrink`.
const MethodSection& mean_action_section() {
  static const MethodSection section{"mean_action", {{"shrink", "mean_action_shrink", false, 1.0, 0, 1}}};
  return section;
}

class MeanAction : public Method {
 public:
  std::unique_ptr<Policy> train(const Dataset& clean, const Dataset& perturbed, const Profile& profile,
                                const TrainOptions&, Rng&, TrainOutcome& outcome) override {
    const Dataset all = clean.concatenated(perturbed);
    const double shrink = profile.option(mean_action_section(), "shrink");
    outcome.options.emplace_back("mean_action.rows", std::to_string(all.actions.rows()));
    outcome.options.emplace_back("mean_action.shrink", std::to_string(shrink));
    return std::make_unique<MeanActionPolicy>(static_cast<float>(shrink) * all.actions.colwise().mean());
  }
};

std::unique_ptr<Method> make_mean_action() { return std::make_unique<MeanAction>(); }
int no_steps(const Profile&) { return 0; }
double no_seconds(const Profile&, const TrainCost&) { return 0; }

// The one registry line.
const MethodEntry& kMeanAction = method_registry().add(
    {"mean_action", "test only: the mean training action", &make_mean_action, &no_steps, "Mean action", "", false,
     &no_seconds, 0, &mean_action_section});

const char* kGrid = R"(
[[artefact]]
name = "with_test_method"
kind = "table"
  [[artefact.cells]]
  tasks = ["NeedleReach"]
  mixes = [[3, 0]]
  methods = ["bc", "mean_action"]
)";

const char* kProfile = R"(
name = "registered_method"
description = "a test's own profile"
seeds = [1]
eval_episodes = 2
batch_size = 16
hidden_dim = 32
emb_dim = 16
[method.bc]
steps = 10
[method.dp]
steps = 10
[method.dsp]
stage1_steps = 10
stage2_steps = 10
filter_log_every = 5
[method.mean_action]
shrink = 0.5
)";

TEST(RegisteredMethod, AppearsInResultsAndInAnArtefactTable) {
  ASSERT_EQ(find_method("mean_action").label, kMeanAction.label);
  const Grid grid = parse_grid(kGrid, "with_test_method.toml");
  const Profile profile = parse_profile(kProfile, "registered_method.toml");
  const std::vector<PlannedCell> cells = plan_cells(grid, profile);
  ASSERT_EQ(cells.size(), 2u);
  for (const auto& c : cells) EXPECT_EQ(c.skip_reason, "");
  SweepOptions options;
  options.results_dir = test_support::fresh_temp_dir("dspbench_registered_method");
  options.quiet = true;
  const SweepSummary summary = run_sweep(cells, cells, profile, options);
  EXPECT_EQ(summary.computed, 2);
  EXPECT_EQ(summary.failed, 0);

  const std::string results = file_format::read_sealed(options.results_dir + "/results.csv", "results");
  EXPECT_NE(results.find("\nNeedleReach,mean_action,3,0,none,none,none,1,"), std::string::npos) << results;
  EXPECT_NE(results.find("mean_action.rows=150"), std::string::npos) << "NeedleReach: 3 episodes of 50 steps";
  // Its profile section reached it, and its option is a results column like the built-in ones'.
  EXPECT_NE(results.find("mean_action.shrink=0.500000"), std::string::npos) << results;
  EXPECT_NE(results.find(",profile.mean_action_shrink,"), std::string::npos) << results.substr(0, 2000);

  int missing = 0;
  write_artefact(grid, "with_test_method", options.results_dir, profile, missing, /*compare_paper=*/false);
  EXPECT_EQ(missing, 0);
  const std::string table =
      file_format::read_sealed(options.results_dir + "/artefacts/with_test_method.csv", "artefact");
  std::istringstream lines(table);
  std::string line;
  int rows_with_label = 0;
  while (std::getline(lines, line)) rows_with_label += line.find(",Mean action,") != std::string::npos;
  EXPECT_GE(rows_with_label, 1) << table;
  EXPECT_NE(table.find(",BC,"), std::string::npos) << table;
  std::filesystem::remove_all(options.results_dir);
}

TEST(RegisteredMethod, ANameCannotBeRegisteredTwice) {
  try {
    method_registry().add({"mean_action", "again", &make_mean_action, &no_steps, "Again", "", false, &no_seconds, 0});
    FAIL() << "a second 'mean_action' was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "internal: method 'mean_action' is registered twice");
  }
}

}  // namespace
}  // namespace dspbench
