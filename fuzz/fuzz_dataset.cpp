// Dataset files (core/dataset_file.cpp): header line, metadata, transitions. The body is also
// parsed without the header line, so the fuzzer reaches the content checks.
#include "core/dataset_file.hpp"
#include "core/file_format.hpp"
#include "fuzz/fuzz.hpp"

DSPBENCH_FUZZ_TARGET({
  try {
    (void)dspbench::file_format::unseal(text, "fuzz.dataset", "dataset");
  } catch (const dspbench::Error&) {
  }
  const dspbench::DatasetFile d = dspbench::parse_dataset_body(text, "fuzz.dataset");
  (void)dspbench::first_episodes(d.clean, d.clean.episodes, "--clean", "fuzz.dataset");
  (void)dspbench::dataset_file_body(d);
})
