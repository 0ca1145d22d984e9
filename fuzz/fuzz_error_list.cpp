// Error lists for `dspbench threshold` (dsp/thresholds/error_list.cpp), then every threshold on them.
#include "dsp/thresholds/error_list.hpp"
#include "dsp/thresholds/thresholds.hpp"
#include "fuzz/fuzz.hpp"

DSPBENCH_FUZZ_TARGET({
  const auto list = dspbench::thresholds::parse_error_list(text, "fuzz.txt");
  if (list.values.size() <= 512)
    for (const char* method : {"mean", "strict", "loose", "otsu", "gmm", "kmeans"}) {
      try {
        dspbench::thresholds::validate_for_threshold(list, method);
        (void)dspbench::thresholds::compute_threshold(method, list.values);
      } catch (const dspbench::Error&) {
      }
    }
})
