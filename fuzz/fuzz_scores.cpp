// Tidy score CSVs for `dspbench stats` (report/scores.cpp), with or without a dspbench header.
#include "fuzz/fuzz.hpp"
#include "report/scores.hpp"

DSPBENCH_FUZZ_TARGET({
  const auto scores = dspbench::report::parse_scores(text, "fuzz.csv");
  if (!scores.empty()) (void)dspbench::report::summarise_scores(scores, 1, 20, 0.9);
})
