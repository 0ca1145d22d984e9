// Compiled twice: into dspbench_core without DSPBENCH_TEST_HOOKS (every hook off) and, with it,
// into the tests' dspbench_test_hooks executable, whose object file takes precedence over this
// archive member (the linker pulls an archive member only for a symbol still undefined). Keep
// this file holding nothing but the hooks, or the two would clash.
#include "core/fault.hpp"

#include <cstdio>
#include <cstdlib>
#include <mutex>

#include "core/error.hpp"

namespace dspbench {

#ifdef DSPBENCH_TEST_HOOKS

namespace {
std::string env(const char* variable) {
  const char* value = std::getenv(variable);
  return value ? value : "";
}
}  // namespace

int fault_step(const char* site) {
  const std::string spec = env("DSPBENCH_FAULT");
  if (spec.empty()) return -1;
  const size_t at = spec.find('@');
  DSP_DEMAND(at != std::string::npos && at > 0, "DSPBENCH_FAULT='" << spec << "' is not <site>@<step>");
  const std::string step = spec.substr(at + 1);
  // Exact: "bc.loss@1x" or "@0" are refused, not read as 1 or ignored.
  DSP_DEMAND(!step.empty() && step.size() <= 9 && step.find_first_not_of("0123456789") == std::string::npos &&
                 step[0] != '0',
             "DSPBENCH_FAULT='" << spec << "': the step must be a positive integer, got '" << step << "'");
  if (spec.compare(0, at, site) != 0 || std::string(site).size() != at) return -1;
  return std::stoi(step);
}

std::string test_hook(const char* variable) { return env(variable); }

std::string active_test_hooks() {
  std::string out;
  for (const char* variable : {"DSPBENCH_FAULT", "DSPBENCH_SWEEP_FAIL"}) {
    const std::string value = env(variable);
    const bool interrupt_only = std::string(variable) == "DSPBENCH_FAULT" && value.rfind("cell.interrupt@", 0) == 0;
    const bool changes_results = !interrupt_only;  // see fault.hpp
    if (!value.empty() && changes_results) out += std::string(out.empty() ? "" : " ") + variable + "=" + value;
  }
  return out;
}

#else

namespace {
// Once per process: the variable is set but this binary has no hooks.
void warn_if_set() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (const char* variable : {"DSPBENCH_FAULT", "DSPBENCH_SWEEP_FAIL", "DSPBENCH_SWEEP_UNSHARED"})
      if (std::getenv(variable))
        std::fprintf(stderr, "dspbench: warning: %s is set but ignored: fault injection exists only in test builds "
                             "(dspbench_test_hooks)\n", variable);
  });
}
// At start-up, so a run that never reaches a hook still says it.
[[maybe_unused]] const bool warned_at_start = (warn_if_set(), true);
}  // namespace

int fault_step(const char*) {
  warn_if_set();
  return -1;
}

std::string test_hook(const char*) {
  warn_if_set();
  return "";
}

std::string active_test_hooks() { return ""; }

#endif

}  // namespace dspbench
