// Result CSVs (results.csv, `train --out`, cell files): the dspbench header line, then the rows
// (report/results_table.cpp). Inputs without a valid header are also parsed as bare CSV, so the
// fuzzer reaches the row parser without having to forge a checksum.
#include "core/file_format.hpp"
#include "fuzz/fuzz.hpp"
#include "report/results_table.hpp"

DSPBENCH_FUZZ_TARGET({
  try {
    (void)dspbench::file_format::unseal(text, "fuzz.csv", "");
  } catch (const dspbench::Error&) {
  }
  (void)dspbench::report::parse_results(text, "fuzz.csv", 0);
})
