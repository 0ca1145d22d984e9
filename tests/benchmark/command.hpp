// Running the dspbench executable from a test, as a user would.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace dspbench::test_support {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr together
};

// `env` is prepended to the command ("NAME=value ..." or empty). Test hooks (DSPBENCH_FAULT)
// work only in `binary` DSPBENCH_HOOKS_BINARY.
inline CommandResult run_dspbench(const std::string& args, const std::string& env = "",
                                  const std::string& binary = DSPBENCH_BINARY) {
  const std::string command = env + (env.empty() ? "" : " ") + binary + " " + args + " 2>&1";
  CommandResult r;
  FILE* pipe = ::popen(command.c_str(), "r");
  std::array<char, 4096> buffer{};
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;  // -1: killed by a signal (a crash)
  return r;
}

// `binary` with `args` as its argument vector (no shell: any character in an argument is passed as
// is), `env` ("NAME=value") added to the environment, stdout and stderr together.
inline CommandResult run_argv(const std::string& binary, const std::vector<std::string>& args,
                              const std::vector<std::string>& env = {}) {
  int fds[2];
  CommandResult r;
  if (::pipe(fds) != 0) return r;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fds[1], 1);
    ::dup2(fds[1], 2);
    ::close(fds[0]);
    ::close(fds[1]);
    for (const auto& e : env) ::putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> argv = {const_cast<char*>(binary.c_str())};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(binary.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  std::array<char, 4096> buffer{};
  ssize_t n;
  while ((n = ::read(fds[0], buffer.data(), buffer.size())) > 0) r.out.append(buffer.data(), static_cast<size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// dspbench itself, and its test build whose fault injection (DSPBENCH_FAULT) works.
inline CommandResult run_dspbench_argv(const std::vector<std::string>& args, const std::vector<std::string>& env = {}) {
  return run_argv(DSPBENCH_BINARY, args, env);
}
inline CommandResult run_hooks_argv(const std::vector<std::string>& args, const std::vector<std::string>& env = {}) {
  return run_argv(DSPBENCH_HOOKS_BINARY, args, env);
}

// A fresh, empty directory under the system temporary directory.
inline std::string fresh_temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace dspbench::test_support
