// Filter logs (cells/<key>.filter.csv, `train --out`'s FILE.csv.filter.csv) as the report reads
// them (report/page.cpp). Inputs without a valid header are also parsed as a bare body, so the
// fuzzer reaches the row parser without having to forge a checksum.
#include "core/file_format.hpp"
#include "fuzz/fuzz.hpp"
#include "report/page.hpp"

DSPBENCH_FUZZ_TARGET({
  std::string body = text;
  try {
    body = dspbench::file_format::unseal(text, "fuzz.filter.csv", "filter_log");
  } catch (const dspbench::Error&) {
  }
  (void)dspbench::report::parse_filter_log(body, "fuzz.filter.csv");
})
