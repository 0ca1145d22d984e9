// The paper's reported numbers (table,row,column,value,ci; report/results_table.cpp), with or
// without a dspbench header line, then the page's consistency checks that read their values.
#include "core/file_format.hpp"
#include "fuzz/fuzz.hpp"
#include "report/page.hpp"
#include "report/results_table.hpp"

DSPBENCH_FUZZ_TARGET({
  const auto reported =
      dspbench::report::parse_reported(dspbench::file_format::unseal_input(text, "fuzz.csv"), "fuzz.csv");
  (void)dspbench::report::paper_inconsistencies(reported);
})
