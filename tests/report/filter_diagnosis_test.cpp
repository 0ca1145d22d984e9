// The filter diagnosis on the report side: reading cells/<key>.diagnosis.csv (as the method writes
// it), its errors, and the aggregation per setting over seeds.
#include "report/filter_diagnosis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/atomic_file.hpp"
#include "tests/error_text.hpp"
#include "tests/report/diagnosis_fixtures.hpp"

namespace dspbench::report {
namespace {

using dspbench::testing::error_text;

TEST(FilterDiagnosisReader, SpellsTheFileAsTheMethodDoes) {
  EXPECT_STREQ(kDiagnosisFileSuffix, dsp::kDiagnosisSuffix);
  EXPECT_EQ(std::string(dsp::FilterDiagnosis::kHeader), "step,section,key,value\n");
}

TEST(FilterDiagnosisReader, ReadsWhatTheMethodWrites) {
  const auto windows = parse_filter_diagnosis(testing::fake_diagnosis_csv({10, 20}, 0.6), "x.diagnosis.csv");
  ASSERT_EQ(windows.size(), 2u);
  const DiagnosisWindow& w = windows[0];
  EXPECT_EQ(w.step, 10);
  EXPECT_EQ(windows[1].step, 20);
  EXPECT_EQ(w.summary.at("n_droppable"), 6);
  EXPECT_EQ(w.summary.at("n_perturbed"), 2);
  EXPECT_EQ(w.summary.at("auroc"), 1);
  EXPECT_EQ(w.summary.at("gamma_recall"), 1);
  EXPECT_NEAR(w.summary.at("gamma_precision"), 2.0 / 3, 1e-5);
  EXPECT_NEAR(w.summary.at("gamma_mean"), 0.1, 1e-9);
  EXPECT_EQ(w.summary.at("best_f1_threshold"), 0.5);  // the cut lies between 0.5 and 0.6
  EXPECT_EQ(w.summary.at("best_accuracy_precision"), 1);
  EXPECT_EQ(w.delta.at("D").at("n"), 2);
  EXPECT_NEAR(w.delta.at("Dtilde_clean").at("q50"), 0.035, 1e-6);
  EXPECT_NEAR(w.delta.at("Dtilde_perturbed").at("mean"), 0.66, 1e-5);
  // log10 0.012 = −1.92: bin 1 + floor((−1.92 + 5) / 0.25) = 13; 0.5 → log10 −0.30 → bin 19; 0.6, 0.72 → bin 20.
  EXPECT_EQ(w.hist.at("D")[13], 2);
  EXPECT_EQ(w.hist.at("Dtilde_clean")[19], 1);
  EXPECT_EQ(w.hist.at("Dtilde_perturbed")[20], 2);
  EXPECT_EQ(w.scored_by_step, (std::vector<double>{1, 1, 1, 1}));
  EXPECT_EQ(w.dropped_by_step, (std::vector<double>{0, 1, 0, 0}));
  EXPECT_EQ(w.scored_by_event, (std::array<double, 4>{1, 1, 2, 0}));
  EXPECT_EQ(w.dropped_by_event, (std::array<double, 4>{1, 0, 0, 0}));
  ASSERT_EQ(w.dropped_by_dim.size(), 5u);
  EXPECT_NEAR(w.dropped_by_dim[4], 1.0, 1e-6);
  EXPECT_NEAR(w.scored_by_dim[4], 0.5 / 0.56, 1e-5);
}

TEST(FilterDiagnosisReader, BadBodiesAreErrorsNamingTheFileAndLine) {
  const std::string good = testing::fake_diagnosis_csv({10}, 0.6);
  const std::string rerun = "; rerun dspbench sweep to recompute the cell";
  EXPECT_EQ(error_text([] { parse_filter_diagnosis("step,recall\n", "c.diagnosis.csv"); }),
            "cannot read filter diagnosis 'c.diagnosis.csv': line 1: expected the header 'step,section,key,value'" + rerun);
  EXPECT_EQ(error_text([] { parse_filter_diagnosis("step,section,key,value\n", "c.diagnosis.csv"); }),
            "cannot read filter diagnosis 'c.diagnosis.csv': it has no window" + rerun);
  // An unknown section on line 2, a value that is no number, a step that is none (header_lines 1: a sealed-in-line file).
  EXPECT_EQ(error_text([] { parse_filter_diagnosis("step,section,key,value\n10,summery,auroc,0.5\n", "c.diagnosis.csv"); }),
            "cannot read filter diagnosis 'c.diagnosis.csv': line 2: unknown section 'summery'" + rerun);
  EXPECT_EQ(error_text([] { parse_filter_diagnosis("step,section,key,value\n10,summary,auroc,0.5x\n", "c.diagnosis.csv", 1); }),
            "cannot read filter diagnosis 'c.diagnosis.csv': line 3: value '0.5x' is not a number" + rerun);
  EXPECT_EQ(error_text([] { parse_filter_diagnosis("step,section,key,value\nten,summary,auroc,0.5\n", "c.diagnosis.csv"); }),
            "cannot read filter diagnosis 'c.diagnosis.csv': line 2: step 'ten' is not a non-negative integer" + rerun);
  EXPECT_EQ(error_text([] { parse_filter_diagnosis("step,section,key,value\n10,summary,auroc\n", "c.diagnosis.csv"); }),
            "cannot read filter diagnosis 'c.diagnosis.csv': line 2: expected 4 fields (step,section,key,value), got "
            "'10,summary,auroc'" + rerun);
  // A window without one of its rows.
  std::string lacking = good;
  const size_t auroc = lacking.find("10,summary,auroc,");
  lacking.erase(auroc, lacking.find('\n', auroc) + 1 - auroc);
  EXPECT_EQ(error_text([&] { parse_filter_diagnosis(lacking, "c.diagnosis.csv"); }),
            "cannot read filter diagnosis 'c.diagnosis.csv': the window at step 10 has no row 'summary,auroc'" + rerun);
  // A row twice; windows out of order; more clean samples dropped than scored at a step.
  const std::string first_row = good.substr(good.find('\n') + 1, good.find('\n', good.find('\n') + 1) - good.find('\n'));
  const auto next_line = [](const std::string& s) { return std::to_string(std::count(s.begin(), s.end(), '\n') + 1); };
  EXPECT_EQ(error_text([&] { parse_filter_diagnosis(good + first_row, "c.diagnosis.csv"); }),
            "cannot read filter diagnosis 'c.diagnosis.csv': line " + next_line(good) +
                ": a second row 'summary,n_droppable' in the window at step 10" + rerun);
  const std::string later = testing::fake_diagnosis_csv({20}, 0.6);
  EXPECT_EQ(error_text([&] { parse_filter_diagnosis(later + good.substr(good.find('\n') + 1), "c.diagnosis.csv"); }),
            "cannot read filter diagnosis 'c.diagnosis.csv': line " + next_line(later) +
                ": step 10 after step 20: windows must be in step order" + rerun);
  std::string overdropped = good;
  const std::string row = "10,clean_dropped.by_step,0,0\n";
  const size_t at = overdropped.find(row);
  ASSERT_NE(at, std::string::npos);
  overdropped.replace(at, row.size(), "10,clean_dropped.by_step,0,2\n");
  EXPECT_EQ(error_text([&] { parse_filter_diagnosis(overdropped, "c.diagnosis.csv"); }),
            "cannot read filter diagnosis 'c.diagnosis.csv': the window at step 10 dropped 2 clean samples at episode step 0 "
            "of 1 scored" + rerun);
}

// results.csv with one DSP row listing its diagnosis (or not: `logs`), and the method_logs column or not.
std::vector<ResultRecord> one_dsp_row(const std::string& dir, const std::string& logs, bool column = true) {
  std::string csv = std::string("task,method,clean,perturbed,noise,threshold,mode,seed,success_rate,status,config_hash") +
                    (column ? ",method_logs" : "") + "\nNeedlePick,dsp,25,25,gaussian,mean,online,1,0.5,ok,h1" +
                    (column ? "," + logs : "") + "\nNeedlePick,dsp,100,0,none,mean,online,1,0.5,ok,h2" + (column ? "," : "") + "\n";
  file_format::write_sealed(dir + "/results.csv", "results", csv);
  return read_results(dir + "/results.csv");
}

TEST(FilterDiagnosisReader, ReadsTheDiagnosesARowLists) {
  const std::string dir = testing::fresh_dir("diagnosis_read");
  const auto rows = one_dsp_row(dir, ".filter.csv=filter_log .diagnosis.csv=filter_diagnosis");
  testing::write_fake_diagnosis(dir, "h1", testing::fake_diagnosis_csv({10, 20, 30}, 0.6));
  const auto logs = read_method_logs(dir + "/results.csv");
  EXPECT_EQ(logs.at("h2"), "");
  const FilterDiagnoses d = read_filter_diagnoses(CellStore(dir), rows, logs);
  ASSERT_EQ(d.by_hash.count("h1"), 1u);
  EXPECT_EQ(d.by_hash.at("h1").size(), 3u);
  EXPECT_TRUE(d.missing.empty());  // h2 has no D̃: nothing to diagnose
}

TEST(FilterDiagnosisReader, MissingOrDamagedFilesAreErrorsNamingThem) {
  const std::string dir = testing::fresh_dir("diagnosis_damaged");
  const auto rows = one_dsp_row(dir, ".diagnosis.csv=filter_diagnosis");
  const auto logs = read_method_logs(dir + "/results.csv");
  const std::string path = testing::diagnosis_path(dir, "h1");
  EXPECT_EQ(error_text([&] { read_filter_diagnoses(CellStore(dir), rows, logs); }),
            "filter diagnosis '" + path + "' of result h1 is missing; rerun dspbench sweep to recompute the cell");
  testing::write_fake_diagnosis(dir, "h1", testing::fake_diagnosis_csv({10}, 0.6));
  std::string text = read_file(path);
  text[text.find("auroc,1") + 6] = '0';  // a changed byte: the sidecar's checksum no longer fits
  write_file_atomically(path, text);
  const std::string inner = error_text([&] { file_format::read_sealed(path, "filter_diagnosis"); });
  EXPECT_NE(inner.find("'" + path + "' is corrupt or changed"), std::string::npos) << inner;
  EXPECT_EQ(error_text([&] { read_filter_diagnoses(CellStore(dir), rows, logs); }),
            "cannot read the filter diagnosis of result h1: " + inner + "; rerun dspbench sweep to recompute the cell");
  // Sealed, but not a diagnosis inside.
  file_format::write_sealed(path, "filter_diagnosis", "step,section,key,value\n10,summary,auroc,high\n");
  EXPECT_EQ(error_text([&] { read_filter_diagnoses(CellStore(dir), rows, logs); }),
            "cannot read filter diagnosis '" + path + "': line 2: value 'high' is not a number; rerun dspbench sweep to "
            "recompute the cell");
  // A row that lists it under another name.
  const auto odd = one_dsp_row(dir, "../x.csv=filter_diagnosis");
  EXPECT_EQ(error_text([&] { read_filter_diagnoses(CellStore(dir), odd, read_method_logs(dir + "/results.csv")); }),
            "result h1 lists its filter diagnosis as '../x.csv', expected '.diagnosis.csv'");
}

TEST(FilterDiagnosisReader, RowsFromBeforeTheDiagnosisAreNotDiagnosed) {
  const std::string dir = testing::fresh_dir("diagnosis_before");
  for (bool column : {false, true}) {
    const auto rows = one_dsp_row(dir, "", column);
    const auto logs = read_method_logs(dir + "/results.csv");
    EXPECT_EQ(logs.empty(), !column);
    const FilterDiagnoses d = read_filter_diagnoses(CellStore(dir), rows, logs);
    EXPECT_TRUE(d.by_hash.empty());
    ASSERT_EQ(d.missing.size(), 1u);
    EXPECT_EQ(d.missing.at("h1"), kNoDiagnosisBefore);
    const auto groups = aggregate_diagnoses(rows, d, {});
    ASSERT_EQ(groups.size(), 1u);
    EXPECT_EQ(groups[0].runs, 0);
    EXPECT_EQ(groups[0].missing.at("no diagnosis (cells written before dspbench had one)"), 1);
  }
}

ResultRecord dsp_row(uint64_t seed, const std::string& hash) {
  ResultRecord r;
  r.task = "NeedlePick", r.method = "dsp", r.noise = "gaussian", r.threshold = "mean", r.mode = "online", r.status = "ok";
  r.clean = 25, r.perturbed = 25, r.seed = seed, r.config_hash = hash;
  return r;
}

TEST(FilterDiagnosisAggregate, PoolsSeedsPerWindowAndStage2PerSample) {
  // Seeds 1 and 2, two windows each; seed 2's perturbed samples lie below every clean one.
  FilterDiagnoses d;
  d.by_hash["a"] = parse_filter_diagnosis(testing::fake_diagnosis_csv({10, 20}, 0.6), "a");
  d.by_hash["b"] = parse_filter_diagnosis(testing::fake_diagnosis_csv({10, 20}, 0.01), "b");
  ResultRecord other = dsp_row(1, "c");
  other.noise = "type1";  // another group, with no diagnosis
  d.missing["c"] = kNoDiagnosisFailed;
  const std::vector<ResultRecord> rows = {dsp_row(2, "b"), dsp_row(1, "a"), other};
  const auto groups = aggregate_diagnoses(rows, d, {{"NeedlePick", {4}}});
  ASSERT_EQ(groups.size(), 2u);
  const DiagnosisGroup& g = groups[0];  // gaussian sorts before type1
  EXPECT_EQ(g.label(), "NeedlePick (25,25) gaussian, dsp mean online");
  EXPECT_EQ(g.runs, 2);
  EXPECT_TRUE(g.missing.empty());
  EXPECT_EQ(groups[1].runs, 0);
  EXPECT_EQ(groups[1].missing.at(kNoDiagnosisFailed), 1);
  ASSERT_EQ(g.windows.size(), 2u);
  const DiagnosisWindowSummary& w = g.windows[1];
  EXPECT_EQ(w.step, 20);
  EXPECT_EQ(w.runs, 2);
  const Spread auroc = w.summary.at("auroc");
  EXPECT_EQ(auroc.n, 2);
  EXPECT_DOUBLE_EQ(auroc.mean, 0.5);
  EXPECT_DOUBLE_EQ(auroc.min, 0);
  EXPECT_DOUBLE_EQ(auroc.max, 1);
  EXPECT_DOUBLE_EQ(w.summary.at("gamma_recall").mean, 0.5);          // 1 and 0
  EXPECT_NEAR(w.summary.at("gamma_precision").mean, 1.0 / 3, 1e-5);  // 2/3 and 0/1
  EXPECT_NEAR(w.summary.at("perturbed_share").mean, 1.0 / 3, 1e-9);
  EXPECT_DOUBLE_EQ(w.summary.at("best_f1_recall").min, 1);           // seed 2's best cut drops everything
  EXPECT_NEAR(w.summary.at("best_f1_precision").min, 1.0 / 3, 1e-5);
  EXPECT_EQ(w.summary.at("best_f1_threshold").min, -INFINITY);
  EXPECT_NEAR(g.last_delta.at("Dtilde_perturbed").at("q50").max, 0.66, 1e-5);
  EXPECT_NEAR(g.last_gamma.mean, 0.1, 1e-9);
  EXPECT_EQ(g.last_hist.at("D")[13], 4);  // two D samples per run, δ 0.012
  // Pooled over 2 runs × 2 windows: 16 clean droppable samples scored, the 4 jaw changes dropped.
  EXPECT_EQ(g.clean_scored, 16);
  EXPECT_EQ(g.clean_dropped, 4);
  ASSERT_EQ(g.by_event.size(), 4u);
  EXPECT_EQ(g.by_event[0].key, "jaw_change");
  EXPECT_DOUBLE_EQ(g.by_event[0].drop_rate, 1);
  EXPECT_DOUBLE_EQ(g.by_event[0].scored_share, 0.25);
  EXPECT_DOUBLE_EQ(g.by_event[0].dropped_share, 1);
  EXPECT_DOUBLE_EQ(g.by_event[0].ratio, 4);  // the enrichment
  EXPECT_DOUBLE_EQ(g.by_event[1].drop_rate, 0);
  EXPECT_DOUBLE_EQ(g.by_event[2].scored, 8);
  EXPECT_TRUE(std::isnan(g.by_event[3].drop_rate));  // no unknown events scored
  ASSERT_EQ(g.by_step.size(), 4u);
  EXPECT_DOUBLE_EQ(g.by_step[1].drop_rate, 1);
  EXPECT_DOUBLE_EQ(g.by_step[0].drop_rate, 0);
  ASSERT_EQ(g.by_dim.size(), 5u);
  EXPECT_EQ(g.by_dim[4].label, "jaw");
  EXPECT_EQ(g.by_dim[0].label, "");
  EXPECT_NEAR(g.by_dim[4].dropped_share, 1, 1e-6);
  EXPECT_NEAR(g.by_dim[4].scored_share, 0.5 / 0.56, 1e-5);
  EXPECT_NEAR(g.by_dim[4].ratio, 0.56 / 0.5, 1e-5);
  EXPECT_NEAR(g.by_dim[0].scored_share, 0.03 / 0.56, 1e-5);
  EXPECT_NEAR(g.by_dim[0].dropped_share, 0, 1e-9);
  EXPECT_TRUE(g.jaw_dims_known);
  // Without the task in the jaw table no dimension is named.
  EXPECT_EQ(aggregate_diagnoses(rows, d, {})[0].by_dim[4].label, "");
  EXPECT_FALSE(aggregate_diagnoses(rows, d, {})[0].jaw_dims_known);
}

TEST(FilterDiagnosisAggregate, DimensionSharesWeighEachWindowBySamples) {
  // Window 10: one clean sample, all its error in dimension 0, dropped. Window 20: three, all their
  // error in dimension 1, one dropped. The file keeps each window's shares; pooled, they weigh by
  // the window's samples: dimension 0 has 1/4 of the scored samples' error and 1/2 of the dropped's.
  dsp::FilterDiagnosis writer;
  writer.start(2, 3);
  const float dim0[2] = {1, 0}, dim1[2] = {0, 1};
  writer.add_threshold(0.5);
  writer.add({1.0, true, true, false, false, 0, 0, dim0});
  writer.add({2.0, true, true, false, true, 0, 0, dim0});
  writer.close(10);
  writer.add_threshold(0.5);
  for (int i = 0; i < 3; ++i) writer.add({1.0, true, i == 0, false, false, i, kWaypointSwitch, dim1});
  writer.add({2.0, true, true, false, true, 0, 0, dim1});
  writer.close(20);
  FilterDiagnoses d;
  d.by_hash["a"] = parse_filter_diagnosis(writer.csv(), "a");
  const auto groups = aggregate_diagnoses({dsp_row(1, "a")}, d, {{"NeedlePick", {1}}});
  ASSERT_EQ(groups.size(), 1u);
  const DiagnosisGroup& g = groups[0];
  ASSERT_EQ(g.by_dim.size(), 2u);
  EXPECT_DOUBLE_EQ(g.by_dim[0].scored_share, 0.25);
  EXPECT_DOUBLE_EQ(g.by_dim[0].dropped_share, 0.5);
  EXPECT_DOUBLE_EQ(g.by_dim[0].ratio, 2);
  EXPECT_DOUBLE_EQ(g.by_dim[1].scored_share, 0.75);
  EXPECT_EQ(g.by_dim[1].label, "jaw");
  // By step: step 0 scored twice (once a window), dropped twice; steps 1 and 2 scored once, kept.
  EXPECT_DOUBLE_EQ(g.by_step[0].drop_rate, 1);
  EXPECT_DOUBLE_EQ(g.by_step[1].drop_rate, 0);
  EXPECT_DOUBLE_EQ(g.by_event[1].scored, 3);  // the waypoint switches
  EXPECT_NEAR(g.by_event[1].drop_rate, 1.0 / 3, 1e-12);
  EXPECT_NEAR(g.by_event[1].ratio, (1.0 / 2) / (3.0 / 4), 1e-12);  // share of dropped / share of scored
}

TEST(FilterDiagnosisAggregate, CsvTablesHoldEveryWindowAndDrop) {
  FilterDiagnoses d;
  d.by_hash["a"] = parse_filter_diagnosis(testing::fake_diagnosis_csv({10, 20, 30}, 0.6), "a");
  const auto groups = aggregate_diagnoses({dsp_row(1, "a")}, d, {{"NeedlePick", {4}}});
  const std::string windows = diagnosis_windows_csv(groups);
  const std::string header = windows.substr(0, windows.find('\n'));
  EXPECT_EQ(header.rfind("task,method,clean,perturbed,noise,threshold,mode,filter_clean,runs,step,window_runs,n_droppable_mean,"
                         "n_droppable_min,n_droppable_max,n_perturbed_mean,n_perturbed_min,n_perturbed_max,perturbed_share_mean,",
                         0),
            0u)
      << header;
  EXPECT_NE(header.find(",auroc_mean,auroc_min,auroc_max,average_precision_mean,"), std::string::npos);
  EXPECT_NE(header.find(",delta_Dtilde_perturbed_q99"), std::string::npos);
  EXPECT_EQ(std::count(windows.begin(), windows.end(), '\n'), 4);  // header + 3 windows
  EXPECT_NE(windows.find("\nNeedlePick,dsp,25,25,gaussian,mean,online,false,1,20,1,6,6,6,2,2,2,0.333333,0.333333,0.333333,1,1,1,"),
            std::string::npos)
      << windows;
  const std::string drops = diagnosis_drops_csv(groups);
  EXPECT_EQ(drops.substr(0, drops.find('\n')),
            "task,method,clean,perturbed,noise,threshold,mode,filter_clean,runs,by,key,label,scored,dropped,drop_rate,"
            "scored_share,dropped_share,ratio");
  EXPECT_NE(drops.find("\nNeedlePick,dsp,25,25,gaussian,mean,online,false,1,event,jaw_change,,3,3,1,0.25,1,4\n"),
            std::string::npos)
      << drops;
  EXPECT_NE(drops.find("\nNeedlePick,dsp,25,25,gaussian,mean,online,false,1,dim,4,jaw,,,,0.892857,1,1.12\n"), std::string::npos)
      << drops;
  EXPECT_NE(drops.find("\nNeedlePick,dsp,25,25,gaussian,mean,online,false,1,step,1,,3,3,1,0.25,1,4\n"), std::string::npos);
}

TEST(FilterDiagnosisAggregate, ShowsFirstEveryFewAndLastWindow) {
  EXPECT_EQ(shown_windows(0), std::vector<size_t>{});
  EXPECT_EQ(shown_windows(4), (std::vector<size_t>{0, 1, 2, 3}));
  EXPECT_EQ(shown_windows(6), (std::vector<size_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(shown_windows(10), (std::vector<size_t>{0, 2, 4, 5, 7, 9}));
  EXPECT_EQ(shown_windows(101), (std::vector<size_t>{0, 20, 40, 60, 80, 100}));
}

TEST(FilterDiagnosisAggregate, TheLayoutNamesEveryTasksJaw) {
  const auto& jaw = testing::paper_layout().jaw_dims;
  EXPECT_EQ(jaw.at("NeedlePick"), std::vector<int>{4});
  EXPECT_EQ(jaw.at("BiPegTransfer"), (std::vector<int>{4, 9}));
  EXPECT_EQ(jaw.at("ECMReach"), std::vector<int>{});
}

}  // namespace
}  // namespace dspbench::report
