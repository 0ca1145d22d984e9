// Demonstrations on disk: `dspbench expert --save FILE` writes them, `dspbench train --dataset
// FILE` trains on the first --clean / --perturbed episodes of them.
//
// A dspbench "dataset" file (core/file_format.hpp), text:
//   # dspbench dataset v1 fnv1a64=<checksum of the rest>
//   # task=NeedleReach
//   # noise=gaussian                      (none when there are no perturbed episodes)
//   # seed=1
//   # perturb_share=0.2
//   # clean_episodes=10
//   # perturbed_episodes=5
//   # clean_attempts=12
//   # perturbed_success_rate=0.4
//   # non_finite_episodes=0
//   # clean_attempt_ends=1,2,...          (per clean episode: attempts used up to and with it)
//   # perturbed_final_success=0,1,...     (per perturbed episode: successful at its final step)
//   # input_dim=10
//   # act_dim=5
//   set,episode,perturbed,in0,...,in9,act0,...,act4
//   clean,0,0,0.123,...
// One row per transition; `set` is clean (D) or perturbed (D̃); episodes are numbered from 0
// within their set, in order; `perturbed` is the ground-truth label (0/1); floats are written
// with 9 significant digits, so they read back bit-identical. The last three metadata lines came
// later: a file without them still reads, and then the statistics of a subset of its episodes
// are unknown (demos_from_file).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/dataset.hpp"

namespace dspbench {

struct DatasetFile {
  std::string task;
  std::string noise = "none";
  uint64_t seed = 1;
  double perturb_share = 0.2;
  int clean_attempts = 0;
  double perturbed_success_rate = 0;
  int non_finite_episodes = -1;                  // -1: the file does not say
  std::vector<int> clean_attempt_ends;           // empty: the file does not say
  std::vector<uint8_t> perturbed_final_success;  // empty: the file does not say
  Dataset clean, perturbed;
  std::string digest;  // fnv1a64 of the body (the header's checksum); set by read_dataset_file
};

std::string dataset_file_body(const DatasetFile& data);
// Parses a body (after the header line); errors name `path` and the line.
DatasetFile parse_dataset_body(const std::string& body, const std::string& path);

void write_dataset_file(const std::string& path, const DatasetFile& data);
// Checks the header (kind, version, checksum) and the content; errors name the file.
DatasetFile read_dataset_file(const std::string& path);

// The first `episodes` episodes of `data`; asking more than it holds is an Error naming `path`
// and `flag` (e.g. "--clean").
Dataset first_episodes(const Dataset& data, int episodes, const std::string& flag, const std::string& path);

}  // namespace dspbench
