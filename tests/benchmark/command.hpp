// Running the dspbench executable from a test, as a user would.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

extern char** environ;

namespace dspbench::test_support {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr together
};

// `binary` with `args` as its argument vector (no shell: any character in an argument is passed as
// is), `env` ("NAME=value") added to the environment, stdout and stderr together.
inline CommandResult run_argv(const std::string& binary, const std::vector<std::string>& args,
                              const std::vector<std::string>& env = {}) {
  // Everything the child needs is built before fork: only async-signal-safe calls after it.
  std::vector<std::string> environment = env;
  for (char** e = environ; *e; ++e) {
    const std::string entry(*e);
    bool overridden = false;
    for (const auto& mine : env) overridden = overridden || entry.substr(0, entry.find('=') + 1) == mine.substr(0, mine.find('=') + 1);
    if (!overridden) environment.push_back(entry);
  }
  std::vector<char*> argv = {const_cast<char*>(binary.c_str())}, envp;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  for (const auto& e : environment) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  int fds[2];
  CommandResult r;
  if (::pipe(fds) != 0) return r;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fds[1], 1);
    ::dup2(fds[1], 2);
    ::close(fds[0]);
    ::close(fds[1]);
    ::execve(binary.c_str(), argv.data(), envp.data());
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

// "a 'b c' \"\"" → {a, b c, ""}: words split at spaces, '...' and "..." quote (no other shell
// syntax: the words go to the executable as its argument vector).
inline std::vector<std::string> words(const std::string& text) {
  std::vector<std::string> out;
  std::string word;
  bool in_word = false;
  char quote = 0;
  for (char c : text) {
    if (quote) {
      if (c == quote) quote = 0;
      else word += c;
    } else if (c == '\'' || c == '"') {
      quote = c;
      in_word = true;
    } else if (c == ' ' || c == '\t' || c == '\n') {
      if (in_word) out.push_back(word);
      word.clear();
      in_word = false;
    } else {
      word += c;
      in_word = true;
    }
  }
  if (in_word) out.push_back(word);
  return out;
}

// `args` and `env` ("NAME=value ...") as words (see words()); no shell. Test hooks
// (DSPBENCH_FAULT) work only in `binary` DSPBENCH_HOOKS_BINARY.
inline CommandResult run_dspbench(const std::string& args, const std::string& env = "",
                                  const std::string& binary = DSPBENCH_BINARY) {
  return run_argv(binary, words(args), words(env));
}

// A shell command line, for the install test alone (it installs with cmake and runs the installed
// binary from another directory); the output of its last command, stdout and stderr together.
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

// A fresh, empty directory under the system temporary directory.
inline std::string fresh_temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace dspbench::test_support
