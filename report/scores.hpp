// Tidy score files (method, task, seed, score; other columns ignored) → one ScoreMatrix per
// method, and the per-method IQM summary that `dspbench stats` prints.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "report/stats.hpp"

namespace dspbench::report {

struct MethodScores {
  std::vector<std::string> tasks;  // column order of `scores` (sorted by name)
  ScoreMatrix scores;              // runs × tasks; runs ordered by seed within each task
};

// Reads a tidy CSV. Errors (dspbench::Error) name the file and, where there is one, the line:
// missing or empty file, a missing column, a non-numeric or non-finite score, a seed that is
// not an integer, a repeated (method, task, seed), unequal run counts over one method's tasks.
std::map<std::string, MethodScores> read_scores(const std::string& path);
// The same from the file's text (`path` only names it in messages).
std::map<std::string, MethodScores> parse_scores(const std::string& text, const std::string& path);

struct MethodSummary {
  std::string method;
  IntervalEstimate iqm;
  int n_runs = 0, n_tasks = 0;
};

// IQM with a stratified-bootstrap percentile CI per method (each method on its own child
// stream of `seed`, so adding a method does not change another's interval).
std::vector<MethodSummary> summarise_scores(const std::map<std::string, MethodScores>& scores, uint64_t seed,
                                            std::size_t reps = 50000, double confidence = 0.95);

std::string summary_text(const std::vector<MethodSummary>& summary);
std::string summary_json(const std::vector<MethodSummary>& summary);

}  // namespace dspbench::report
