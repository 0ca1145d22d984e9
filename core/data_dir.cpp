#include "core/data_dir.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "core/error.hpp"

namespace dspbench {

namespace fs = std::filesystem;

#ifndef DSPBENCH_INSTALL_DATA_FROM_BIN
#define DSPBENCH_INSTALL_DATA_FROM_BIN "../share/dspbench"  // CMakeLists.txt defines it from GNUInstallDirs
#endif

namespace {
// A data directory is recognised by its profiles/ folder: every command needs a profile.
bool holds_data(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir / "profiles", ec);
}
}  // namespace

std::string executable_directory() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  DSP_DEMAND(!ec, "cannot locate the running executable through /proc/self/exe: " << ec.message()
                      << " (set DSPBENCH_DATA_DIR to the folder holding profiles/, grids/ and paper/)");
  return exe.parent_path().string();
}

std::string data_directory() {
  if (const char* env = std::getenv("DSPBENCH_DATA_DIR"); env && *env) {
    DSP_DEMAND(holds_data(env), "DSPBENCH_DATA_DIR='" << env
                                    << "' is not a dspbench data directory (it has no profiles/ folder)");
    return env;
  }
  const fs::path exe_dir = executable_directory();
  // Installed: the binary directory's path to the data directory as `cmake --install` lays it
  // out (../share/dspbench by default); in the build tree: build/share/dspbench beside
  // build/dspbench, or one level up from build/tests/*_tests.
  const std::vector<fs::path> candidates = {exe_dir / DSPBENCH_INSTALL_DATA_FROM_BIN, exe_dir / "share" / "dspbench",
                                            exe_dir.parent_path() / "share" / "dspbench"};
  std::vector<fs::path> tried;
  for (const auto& c : candidates) {
    const fs::path candidate = c.lexically_normal();
    if (holds_data(candidate)) return candidate.string();
    if (std::find(tried.begin(), tried.end(), candidate) == tried.end()) tried.push_back(candidate);
  }
  std::string list;
  for (const auto& t : tried) list += (list.empty() ? "" : ", ") + t.string();
  DSP_FAIL("cannot find dspbench's data (profiles/, grids/, paper/) for the executable in "
               << exe_dir.string() << ": looked in " << list
               << "; install with `cmake --install`, or set DSPBENCH_DATA_DIR");
}

std::string data_path(const std::string& relative) { return data_directory() + "/" + relative; }

}  // namespace dspbench
