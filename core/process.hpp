// Running another program without a shell: an argument vector and a working directory, so no
// character of a path or name is ever interpreted (quotes, ';', '$', spaces).
#pragma once

#include <string>
#include <vector>

namespace dspbench {

// The full path of `program` found on $PATH (or `program` itself when it contains a '/' and is
// executable); "" when there is none.
std::string find_program(const std::string& program);

// Runs argv[0] (looked up on $PATH) with `argv` in `working_dir`, stdin from /dev/null, stdout
// and stderr into `log_path` (relative to `working_dir` unless absolute; never through a symlink).
// The program is killed when the calling process dies. Returns its exit status, or -1 when it
// could not be started or was killed by a signal (127: it could not be executed).
int run_program(const std::vector<std::string>& argv, const std::string& working_dir, const std::string& log_path);

}  // namespace dspbench
