// Filter diagnoses (cells/<key>.diagnosis.csv, `train --out`'s FILE.csv.diagnosis.csv) as the
// report reads them (report/filter_diagnosis.cpp). Inputs without a valid header are also parsed
// as a bare body, so the fuzzer reaches the row parser without having to forge a checksum.
#include "core/file_format.hpp"
#include "fuzz/fuzz.hpp"
#include "report/filter_diagnosis.hpp"

DSPBENCH_FUZZ_TARGET({
  std::string body = text;
  try {
    body = dspbench::file_format::unseal(text, "fuzz.diagnosis.csv", "filter_diagnosis");
  } catch (const dspbench::Error&) {
  }
  (void)dspbench::report::parse_filter_diagnosis(body, "fuzz.diagnosis.csv");
})
