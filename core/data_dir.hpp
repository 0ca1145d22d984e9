// Where the files the suite ships live: profiles/, grids/ and paper/reported.csv.
//
// Never a compile-time path, so an installed, moved or packaged build finds them:
//   1. $DSPBENCH_DATA_DIR when set (it must be a directory holding those folders);
//   2. else relative to the running binary: <prefix>/bin/dspbench finds <prefix>/share/dspbench
//      (`cmake --install`, GNUInstallDirs), and build/dspbench or build/tests/*_tests find
//      build/share/dspbench, which the build fills.
#pragma once

#include <string>

namespace dspbench {

// The data directory; throws Error naming every place looked in when there is none.
std::string data_directory();
// data_directory() + "/" + relative.
std::string data_path(const std::string& relative);
// The directory of the running executable (/proc/self/exe).
std::string executable_directory();

}  // namespace dspbench
