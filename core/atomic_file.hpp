// Files are written whole or not at all: an exclusive temporary beside the target, fsync, rename,
// fsync of the directory. A crash (or kill -9) leaves either the old file or the new one, and at
// worst a temporary that the next run removes (remove_stale_temporaries).
#pragma once

#include <functional>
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
// gone) for a target file `ours(name)` accepts: the files the calling command writes there, and
// nothing else of a directory that may be the user's. Only regular files go (a symlink named
// like a temporary was not written by us), and scratch directories (ScratchDirectory, target
// ".scratch") with the regular files in them; temporaries of live processes and of other hosts
// stay. Returns how many it removed.
int remove_stale_temporaries(const std::string& dir, const std::function<bool(const std::string& target)>& ours);

// A directory inside `parent` that only this process writes into (mode 0700, a fresh unpredictable
// name <parent>/.scratch.tmp.<host>.<pid>.<16 hex>), for a program that opens its output files
// itself (gnuplot's `set output`): nothing planted in `parent` is ever opened by it. publish()
// renames a finished file into `parent` (rename replaces a planted symlink instead of following
// it). The directory and whatever is left in it are removed when this is destroyed.
class ScratchDirectory {
 public:
  explicit ScratchDirectory(const std::string& parent);
  ~ScratchDirectory();
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;
  const std::string& path() const { return path_; }
  // Moves <path>/name to <parent>/name; false (and nothing changed) when it is not a regular file
  // there or cannot be moved.
  bool publish(const std::string& name) const;

 private:
  std::string parent_, path_;
};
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
