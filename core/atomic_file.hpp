// Files are written whole or not at all: an exclusive temporary beside the target, fsync, rename,
// fsync of the directory. A crash (or kill -9) leaves either the old file or the new one, and at
// worst a temporary that the next run removes (remove_stale_temporaries).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace dspbench {

// Throws Error naming the path (and the OS reason) when the file cannot be written.
void write_file_atomically(const std::string& path, const std::string& content);
// Several files as one unit: every temporary is written and synced first, then they are renamed
// in the given order, so a failure while writing (a full disk) leaves none of them changed; put
// the file whose presence implies the others last.
void write_files_atomically(const std::vector<std::pair<std::string, std::string>>& files);
// Removes the temporaries in `dir` that writers on this host left when they died (their pid is
// gone); temporaries of live processes and of other hosts stay. Returns how many it removed.
int remove_stale_temporaries(const std::string& dir);
// Reads a whole file; throws Error naming the path when it is missing or unreadable.
std::string read_file(const std::string& path);
bool file_exists(const std::string& path);
// Creates a directory and its parents; throws Error naming it when that fails.
void make_directories(const std::string& path);
// Fails early, naming `dir`, when a file cannot be created in it (missing, not a directory,
// read-only, no space): creates and removes a probe file.
void demand_writable_directory(const std::string& dir);
// The directory a file path is in ("." for a bare name).
std::string directory_of(const std::string& path);

}  // namespace dspbench
