// Grid files (benchmark/grid.cpp): TOML, artefacts, cell blocks, names validated against the registries.
#include "benchmark/grid.hpp"
#include "fuzz/fuzz.hpp"

DSPBENCH_FUZZ_TARGET({
  const dspbench::Grid grid = dspbench::parse_grid(text, "fuzz.toml");
  for (const auto& a : grid.artefacts) (void)grid.artefact(a.name);
})
