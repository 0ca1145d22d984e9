// Test hook for the divergence paths: DSPBENCH_FAULT="<site>@<step>" turns one value of that
// site non-finite at that (1-based) step, so tests can show what the suite does then. Sites:
//   bc.loss, bc.weights       a BC training step's loss / weights
//   dp.weights                the DP weights after that many steps (seen at the next step)
//   dsp.actions               the actions stage 2 samples to score its batch at that stage-2 step
//   eval.actions              the policy's actions at that evaluation time step
//   eval.physics              episode 0's physics state at that evaluation time step
//   demo.physics              perturbed demonstration 0's physics state at that time step
// Unset (always, outside tests) it costs one getenv per call site and changes nothing.
#pragma once

#include <cstdlib>
#include <cstring>
#include <string>

namespace dspbench {

// The step at which `site` is to fail, or -1.
inline int fault_step(const char* site) {
  const char* spec = std::getenv("DSPBENCH_FAULT");
  if (!spec) return -1;
  const char* at = std::strchr(spec, '@');
  if (!at || std::string(spec, at) != site) return -1;
  return std::atoi(at + 1);
}

}  // namespace dspbench
