// The files a command is told to write (--out, --save): checked before any work is done.
#pragma once

#include <string>
#include <vector>

#include "core/profile.hpp"

namespace dspbench {

// Throws Error naming `flag` and `path` unless `path` can take a dspbench file of `kind`: it is
// not empty, not a directory, its directory is writable, it is none of `inputs` (the run's own
// input files), and, when something is already there, that is a regular file that a dspbench
// of this kind wrote (its header line or sidecar says so). A CSV's sidecar (<path>.meta.json),
// which is written too, passes the same rules. `force` allows replacing any other file (never an
// input, nor a directory). Also removes the temporaries that dead writers left of exactly these
// files, and nothing else in that directory.
void demand_output_path(const std::string& flag, const std::string& path, const std::string& kind, bool force,
                        const std::vector<std::string>& inputs = {});

// Dataset files do not record where the noise acted nor how D̃ was selected, so they hold the
// default readings only (action_noise = "executed", perturbed_kept = "all"); throws Error naming
// `flag` (--dataset, --save) and the profile otherwise.
void demand_dataset_file_reading(const std::string& flag, const Profile& profile);

}  // namespace dspbench
