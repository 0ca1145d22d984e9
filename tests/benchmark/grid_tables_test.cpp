// The grid's table layouts ([artefact.table], [[category]]): how cells become a table's rows and
// columns, and the errors a bad layout gets.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "benchmark/grid.hpp"
#include "benchmark/grid_tables.hpp"
#include "core/error.hpp"
#include "tests/error_text.hpp"

namespace dspbench {
namespace {

// Two categories, a table grouped by them with one aggregate per category and one over all.
const char* kGrid = R"(
[sets]
reach = ["NeedleReach"]
pick = ["NeedlePick", "GauzeRetrieve"]
both = ["NeedleReach", "NeedlePick", "GauzeRetrieve"]

[[category]]
name = "A"
tasks = "reach"
[[category]]
name = "B"
tasks = "pick"

[[artefact]]
name = "t"
  [artefact.table]
  caption = "a caption"
  column = "{noise}/{label}"
  columns = ["Gaussian/DSP", "Gaussian/Perturbed"]
  by_category = true
    [[artefact.table.aggregate]]
    row = "Agg-A"
    category = "A"
    tasks = "reach"
    [[artefact.table.aggregate]]
    row = "All"
    tasks = "both"
    paper = "tbl|{row}|{column}"
    [[artefact.table.note]]
    row = "NeedlePick"
    column = "Gaussian/DSP"
    text = "a note"
  [[artefact.cells]]
  tasks = ["GauzeRetrieve", "NeedlePick", "NeedleReach", "ECMReach"]
  mixes = [[25, 25]]
  noise = ["gaussian"]
  methods = ["bc", "dp", "dsp"]
  paper = "tbl|{task}|{noise}/{label}"
)";

TEST(GridTables, RowsFollowTheCategoriesAndAggregatesFollowTheirCategory) {
  const Grid grid = parse_grid(kGrid, "g.toml");
  ASSERT_EQ(grid.categories.size(), 2u);
  EXPECT_EQ(grid.categories[1].tasks, (std::vector<std::string>{"NeedlePick", "GauzeRetrieve"}));
  const report::TableSpec t = table_spec(grid.artefact("t"), grid.categories);
  EXPECT_EQ(t.caption, "a caption");
  std::vector<std::string> places;
  for (const auto& c : t.cells) places.push_back(c.setting + " " + c.method_label + " " + c.category);
  // BC's column is not listed and ECMReach is in no category: both run, neither is shown. The
  // columns keep the declared order; rows follow the categories, not the block's task order.
  EXPECT_EQ(places, (std::vector<std::string>{
                        "NeedleReach Gaussian/DSP A", "NeedleReach Gaussian/Perturbed A", "Agg-A Gaussian/DSP A",
                        "Agg-A Gaussian/Perturbed A", "NeedlePick Gaussian/DSP B", "NeedlePick Gaussian/Perturbed B",
                        "GauzeRetrieve Gaussian/DSP B", "GauzeRetrieve Gaussian/Perturbed B", "All Gaussian/DSP ",
                        "All Gaussian/Perturbed "}));
  EXPECT_EQ(t.cells[0].paper_key, "tbl|NeedleReach|Gaussian/DSP");
  EXPECT_EQ(t.cells[4].paper_note, "a note");
  EXPECT_EQ(t.cells[8].tasks, (std::vector<std::string>{"NeedleReach", "NeedlePick", "GauzeRetrieve"}));
  EXPECT_TRUE(t.cells[8].task.empty());
  EXPECT_EQ(t.cells[8].paper_key, "tbl|All|Gaussian/DSP");
  EXPECT_EQ(t.cells[2].paper_key, "");  // an aggregate without `paper` has no paper value
}

TEST(GridTables, APooledTableHasOneCellPerRowAndColumn) {
  const Grid grid = parse_grid(R"(
[[artefact]]
name = "p"
  [artefact.table]
  caption = "c"
  row = "{label}"
  column = "{N}epi"
  pool = ["NeedleReach", "NeedlePick"]
  [[artefact.cells]]
  tasks = ["NeedleReach", "NeedlePick"]
  mixes = [[10, 0], [25, 0]]
  methods = ["bc", "dsp"]
  paper = "d|{label}|{N}epi"
)", "p.toml");
  const report::TableSpec t = report_layout(grid).tables.at(0);
  ASSERT_EQ(t.cells.size(), 4u);
  EXPECT_EQ(t.cells[0].setting + " " + t.cells[0].method_label, "BC 10epi");
  EXPECT_EQ(t.cells[3].setting + " " + t.cells[3].method_label, "DSP 25epi");
  EXPECT_EQ(t.cells[3].tasks, (std::vector<std::string>{"NeedleReach", "NeedlePick"}));
  EXPECT_EQ(t.cells[3].paper_key, "d|DSP|25epi");
}

std::string error_of(const std::string& grid) {
  return testing::error_text([&] { report_layout(parse_grid(grid, "bad.toml")); });
}

const std::string kArtefact = "[[artefact]]\nname = \"a\"\n";
const std::string kCells = "  [[artefact.cells]]\n  tasks = [\"NeedleReach\", \"NeedlePick\"]\n  mixes = [[4, 0]]\n  methods = [\"bc\"]\n";

TEST(GridTables, BadLayoutsAreErrorsNamingTheFileAndLine) {
  EXPECT_EQ(error_of(kArtefact + "  [artefact.table]\n  caption = \"c\"\n  colour = \"red\"\n" + kCells),
            "bad.toml:5: unknown table key 'colour' (known: aggregate, bold_per_column, by_category, caption, column, "
            "columns, note, paper_table, pool, row)");
  EXPECT_EQ(error_of(kArtefact + "  [artefact.table]\n  row = \"{task}\"\n" + kCells), "bad.toml:3: a table needs a 'caption'");
  EXPECT_EQ(error_of(kArtefact + "  [artefact.table]\n  caption = \"c\"\n    [[artefact.table.aggregate]]\n    row = \"x\"\n" + kCells),
            "bad.toml:5: an aggregate needs 'row' and 'tasks'");
  EXPECT_EQ(error_of(kArtefact + "  [artefact.table]\n  caption = \"c\"\n    [[artefact.table.aggregate]]\n    row = \"x\"\n"
                                 "    tasks = [\"NeedlePik\"]\n" + kCells),
            "bad.toml:7: unknown task 'NeedlePik'; did you mean 'NeedlePick'? (known: NeedleReach, GauzeRetrieve, "
            "NeedlePick, PegTransfer, NeedleRegrasp, BiPegTransfer, ECMReach, MisOrient, StaticTrack, ActiveTrack)");
  EXPECT_EQ(error_of(kArtefact + kCells + "  row = \"r\"\n"),
            "bad.toml:3: 'row' places a cell in the artefact's table; declare [artefact.table] first");
  EXPECT_EQ(error_of("[[category]]\nname = \"A\"\ntasks = [\"NeedleReach\"]\n[[category]]\nname = \"B\"\n"
                     "tasks = [\"NeedleReach\"]\n" + kArtefact + kCells),
            "bad.toml:4: task 'NeedleReach' is in two categories");
}

TEST(GridTables, TwoCellsInOnePlaceOrAPoolOfDifferentSettingsAreErrorsNamingTheArtefact) {
  // The row template has no {task}: both tasks' cells claim row "BC", column "BC".
  EXPECT_EQ(error_of(kArtefact + "  [artefact.table]\n  caption = \"c\"\n  row = \"{label}\"\n" + kCells),
            "artefact 'a': 2 cells fill row 'BC', column 'BC' (NeedleReach, NeedlePick): the table's row and column "
            "templates must tell them apart");
  EXPECT_EQ(error_of(kArtefact + "  [artefact.table]\n  caption = \"c\"\n  row = \"x\"\n  column = \"y\"\n"
                                 "  pool = [\"NeedleReach\", \"NeedlePick\"]\n" + kCells +
                     "  [[artefact.cells]]\n  tasks = [\"NeedlePick\"]\n  mixes = [[8, 0]]\n  methods = [\"bc\"]\n"),
            "artefact 'a': row 'x', column 'y' pools cells of different settings (NeedleReach and NeedlePick): give them "
            "different columns");
}

}  // namespace
}  // namespace dspbench
