// The paper's checkable claims, tested as the paper states them, and what its own numbers say.
//
// Every claim names its data (the cells it needs), its test and its decision rule; a claim about
// a set of tasks is only judged on the whole set ("inconclusive: k of n tasks run" otherwise).
// Relative gains are computed the way the paper's figures come out of its own noise_types table
// (ratio of means − 1, see paper_gain_notes), with stratified-bootstrap CIs (runs resampled
// within each task × setting stratum, the two methods independently).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "report/results_table.hpp"
#include "report/stats.hpp"

namespace dspbench::report {

struct ClaimCheck {
  std::string claim;     // the paper's wording, shortened, with where it says it
  std::string data;      // the cells the claim needs
  std::string test;      // statistic, interval and decision rule
  std::string verdict;   // "reproduced", "not reproduced", "inconclusive" or "inconclusive: k of n tasks run"
  std::string evidence;  // our numbers with their CIs (or what is missing)
};

// A filter log row (DIR/cells/<config_hash>.filter.csv).
struct FilterPoint {
  double step = 0, recall = 0, accuracy = 0;
};
// config_hash → log; rows without a log are absent.
using FilterLogs = std::map<std::string, std::vector<FilterPoint>>;

// `reported` (reported.csv) supplies the paper's DEX value for the +355 % claim; without it that
// claim is inconclusive.
std::vector<ClaimCheck> check_claims(const std::vector<ResultRecord>& results, const FilterLogs& logs, uint64_t seed,
                                     int reps, const std::map<std::string, PaperValue>& reported = {});

// The paper's internal inconsistencies, computed from reported.csv.
std::vector<std::string> paper_inconsistencies(const std::map<std::string, PaperValue>& reported);
// The PSM and Bi-PSM tasks the paper's claims and its tables 2-5 speak of (the rows of noise_types).
const std::vector<std::string>& paper_manipulation_tasks();

// Stratum → seed → score, and a rectangular matrix over `strata` on the seeds they all have
// (empty when they share none).
using StrataScores = std::map<std::string, std::map<uint64_t, double>>;
ScoreMatrix matrix_over(const StrataScores& groups, const std::vector<std::string>& strata);

}  // namespace dspbench::report
