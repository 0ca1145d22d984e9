// Running the dspbench executable from a test, as a user would.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

namespace dspbench::test_support {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr together
};

// A shell command line; the output of its last command, stdout and stderr together.
inline CommandResult run_command(const std::string& shell_command) {
  const std::string command = shell_command + " 2>&1";
  CommandResult r;
  FILE* pipe = ::popen(command.c_str(), "r");
  std::array<char, 4096> buffer{};
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;  // -1: killed by a signal (a crash)
  return r;
}

// `env` is prepended to the command ("NAME=value ..." or empty).
inline CommandResult run_dspbench(const std::string& args, const std::string& env = "") {
  return run_command(env + (env.empty() ? "" : " ") + DSPBENCH_BINARY + " " + args);
}

// A fresh, empty directory under the system temporary directory.
inline std::string fresh_temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace dspbench::test_support
