#include "benchmark/output_file.hpp"

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/file_format.hpp"
#include "core/error.hpp"

namespace dspbench {

namespace {
// The kind in a CSV's sidecar or a dspbench header line ("# dspbench results v1 fnv1a64=..."),
// or "" when the file has neither. Only the first line is read: the file may be large.
std::string kind_of_existing(const std::string& path) {
  // A plain CSV's record is its sidecar (core/file_format.hpp).
  if (file_format::uses_sidecar(path) && file_exists(file_format::sidecar_path(path))) {
    try {
      const auto meta = nlohmann::json::parse(read_file(file_format::sidecar_path(path)));
      if (meta.value("format", "") == "dspbench") return meta.value("kind", "");
    } catch (const std::exception&) {
    }
    return "";
  }
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::getline(in, line);
  for (const char* lead : {"# ", "% ", "<!-- "}) {
    const std::string prefix = std::string(lead) + "dspbench ";
    if (line.rfind(prefix, 0) != 0) continue;
    const std::string rest = line.substr(prefix.size());
    return rest.substr(0, rest.find(' '));
  }
  return "";
}
}  // namespace

namespace {
namespace fs = std::filesystem;

// The kind a sidecar records, or "" when it is not a dspbench sidecar.
std::string kind_of_sidecar(const std::string& sidecar) {
  try {
    const auto meta = nlohmann::json::parse(read_file(sidecar));
    if (meta.is_object() && meta.value("format", "") == "dspbench") return meta.value("kind", "");
  } catch (const std::exception&) {
  }
  return "";
}

// The sidecar a CSV output gets (<path>.meta.json) under the same rules as the file: never a
// directory (found only at the rename, after the work), and a file there must be a dspbench
// sidecar of `kind` unless `force`.
void demand_sidecar_path(const std::string& flag, const std::string& path, const std::string& kind, bool force) {
  const std::string sidecar = file_format::sidecar_path(path);
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(sidecar, ec);
  if (!fs::exists(status)) return;
  DSP_DEMAND(!fs::is_directory(status),
             flag << " '" << path << "': its sidecar '" << sidecar << "' is a directory; write elsewhere");
  DSP_DEMAND(force || !fs::is_symlink(status),
             flag << " '" << path << "': its sidecar '" << sidecar << "' is a symbolic link; not replaced (--force replaces it)");
  DSP_DEMAND(force || fs::is_regular_file(status), flag << " '" << path << "': its sidecar '" << sidecar
                                                        << "' is not a regular file; not replaced (--force replaces it)");
  if (force) return;
  const std::string found = kind_of_sidecar(sidecar);
  DSP_DEMAND(found == kind, flag << " '" << path << "': its sidecar '" << sidecar << "' exists and is "
                                 << (found.empty() ? std::string("not a dspbench sidecar") : "the sidecar of a dspbench " + found + " file, not " + kind)
                                 << "; not replaced (--force replaces it)");
}
}  // namespace

void demand_output_path(const std::string& flag, const std::string& path, const std::string& kind, bool force,
                        const std::vector<std::string>& inputs) {
  DSP_DEMAND(!path.empty(), flag << " is empty: name the file to write");
  DSP_DEMAND(path.back() != '/', flag << " '" << path << "' names a directory; name a file in it");
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(path, ec);
  const std::string dir = directory_of(path);
  DSP_DEMAND(!fs::is_directory(status), flag << " '" << path << "' is a directory; name a file in it");
  for (const auto& input : inputs) {
    std::error_code eq;
    DSP_DEMAND(input.empty() || !fs::equivalent(path, input, eq),
               flag << " '" << path << "' is this run's input '" << input << "'; write elsewhere");
  }
  if (fs::exists(status)) {
    DSP_DEMAND(force || !fs::is_symlink(status),
               flag << " '" << path << "' is a symbolic link; not replaced (--force replaces it)");
    DSP_DEMAND(force || fs::is_regular_file(status),
               flag << " '" << path << "' exists and is not a regular file; not replaced (--force replaces it)");
    if (!force) {
      const std::string found = kind_of_existing(path);
      DSP_DEMAND(found == kind, flag << " '" << path << "' exists and is "
                                     << (found.empty() ? std::string("not a dspbench file")
                                                       : "a dspbench " + found + " file, not " + kind)
                                     << "; not replaced (--force replaces it)");
    }
  }
  if (file_format::uses_sidecar(path)) demand_sidecar_path(flag, path, kind, force);
  demand_writable_directory(dir);  // now, not after the work
  // Only this file's temporaries (and its sidecar's): the directory may hold anyone's files.
  const std::string name = fs::path(path).filename().string();
  const std::string sidecar = file_format::uses_sidecar(path) ? fs::path(file_format::sidecar_path(path)).filename().string() : "";
  remove_stale_temporaries(dir, [&](const std::string& target) { return target == name || (!sidecar.empty() && target == sidecar); });
}

void demand_dataset_file_reading(const std::string& flag, const Profile& profile) {
  DSP_DEMAND(profile.action_noise == "executed", flag << ": profile '" << profile.name << "' has action_noise = '"
                                                      << profile.action_noise
                                                      << "'; dataset files hold executed-noise demonstrations only");
  // A file does not record how its D̃ was selected, so it holds D̃ as generated, every episode.
  DSP_DEMAND(profile.perturbed_kept == "all", flag << ": profile '" << profile.name << "' has perturbed_kept = '"
                                                   << profile.perturbed_kept
                                                   << "'; dataset files hold every perturbed episode (perturbed_kept = 'all') only");
}

}  // namespace dspbench
