// The paper's checkable claims, tested as the paper states them, and what its own numbers say.
//
// Every claim names its data (the cells it needs), its test and its decision rule; which cells
// those are is declared by the grid ([[claim]], report/declarations.hpp). A claim about a set of
// tasks is only judged on the whole set ("inconclusive: k of n tasks run" otherwise).
// Relative gains are computed the way the paper's figures come out of its own noise_types table
// (ratio of means − 1, see paper_gain_notes), with stratified-bootstrap CIs (runs resampled
// within each task × setting stratum, the two methods independently).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/registry.hpp"
#include "core/rng.hpp"
#include "report/declarations.hpp"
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

// What a claim's check reads besides its declaration.
struct ClaimInputs {
  const std::vector<ResultRecord>& results;  // the paper's reading of DSP only (no rows that filter D too)
  const FilterLogs& logs;
  const Rng& root;  // every check draws from its own named child stream
  int reps;
  const std::map<std::string, PaperValue>& reported;
};

// A claim of the paper the page can check: its statement (ClaimCheck::claim), the [[claim]] keys
// its check reads besides `name`, and the check, whose decision rule is the claim's own. Which
// cells it reads (methods, mix, mode, threshold, tasks, noises) is the declaration's (ClaimSpec).
struct ClaimEntry {
  std::string name;
  std::string wording;
  std::vector<std::string> reads;
  size_t tasks = 0, noises = 0, clean = 0;  // how many the check needs exactly (0: one or more)
  // Its evidence lists the filter collapses (filter_collapses) among its method's cells at its
  // mix, mode and threshold: the claims resting on those cells say when a filter kept nothing.
  bool collapse_note = false;
  ClaimCheck (*check)(const ClaimSpec&, const ClaimInputs&) = nullptr;
};
// The checkable claims, in the paper's order; a [[claim]] names one.
const Registry<ClaimEntry>& claim_registry();

// The declared claims, checked in order (none declared: none checked). `reported` (reported.csv)
// supplies the paper's values a claim compares with (dex_gain's DEX); without it that claim is
// inconclusive.
std::vector<ClaimCheck> check_claims(const std::vector<ClaimSpec>& claims, const std::vector<ResultRecord>& results,
                                     const FilterLogs& logs, uint64_t seed, int reps,
                                     const std::map<std::string, PaperValue>& reported = {});

// The paper's internal inconsistencies, computed from reported.csv.
std::vector<std::string> paper_inconsistencies(const std::map<std::string, PaperValue>& reported);
// The PSM and Bi-PSM tasks the paper's claims and its tables 2-5 speak of (the rows of noise_types).
const std::vector<std::string>& paper_manipulation_tasks();

// Stratum → seed → score, and a rectangular matrix over `strata` on the seeds they all have
// (empty when they share none).
using StrataScores = std::map<std::string, std::map<uint64_t, double>>;
ScoreMatrix matrix_over(const StrataScores& groups, const std::vector<std::string>& strata);

}  // namespace dspbench::report
