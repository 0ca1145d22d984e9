// Grid files (benchmark/grid.cpp): TOML, artefacts, cell blocks, names validated against the
// registries; then the report layout its [artefact.table], [[category]], [[figure]] and [[claim]]
// sections declare (benchmark/grid_tables.cpp), as page and compare build it.
#include "benchmark/grid.hpp"
#include "benchmark/grid_tables.hpp"
#include "fuzz/fuzz.hpp"

DSPBENCH_FUZZ_TARGET({
  const dspbench::Grid grid = dspbench::parse_grid(text, "fuzz.toml");
  for (const auto& a : grid.artefacts) (void)grid.artefact(a.name);
  (void)dspbench::report_layout(grid);
})
