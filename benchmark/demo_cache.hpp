// Demonstrations generated once per sweep process: the cells of one (task, seed) train on prefixes
// of one clean set D, and those of one (task, noise, seed) on prefixes of one perturbed set D̃
// (attempt k always uses scene k: data/demonstrations.hpp demo_prefix). Each set is generated once,
// at the largest size its cells ask for; each cell gets its own prefix with that prefix's own
// statistics, the bytes generate_demonstrations gives it. A set is freed after its last cell, and
// past the byte budget the sets no cell is reading go first (one asked for again is regenerated).
#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "benchmark/cell.hpp"
#include "core/profile.hpp"
#include "data/demonstrations.hpp"

namespace dspbench {

class DemoCache {
 public:
  DemoCache(const Profile& profile, size_t max_bytes);

  // Every cell that will ask, each once, before the first demos().
  void expect(const CellConfig& config);
  // What run_cell generates for `config` (a cell that was not expected, or whose prefix the larger
  // set cannot give, generates its own: the same bytes, or the same error).
  DemoSet demos(const CellConfig& config, int threads);
  // `config` will not ask again: a set no expected cell still needs is freed.
  void done(const CellConfig& config);

  struct Counts {
    int generated = 0;  // sets generated (a regenerated set counts again)
    int served = 0;     // cells given a prefix of a cached set
    int own = 0;        // cells that generated their own
    int evicted = 0;    // sets dropped for the byte budget while a cell still needed them
  };
  Counts counts() const;
  size_t bytes() const;  // held now

 private:
  struct Entry {
    DemoOptions options;  // the set's, at the largest count expected
    int users = 0;        // expected cells that have not called done()
    std::mutex making;    // held while the set is generated
    std::shared_ptr<const DemoSet> set;
    bool failed = false;  // generating it stopped with an error: its cells generate their own
    size_t bytes = 0;
    unsigned long last_use = 0;
  };
  std::shared_ptr<const DemoSet> acquire(Entry& entry, int threads);
  void release_unused(const Entry& keep);  // with lock_ held

  Profile profile_;
  size_t max_bytes_;
  mutable std::mutex lock_;
  std::map<std::string, std::unique_ptr<Entry>> entries_;
  size_t bytes_ = 0;
  unsigned long clock_ = 0;
  Counts counts_;
};

}  // namespace dspbench
