// Test hook for the divergence paths: DSPBENCH_FAULT="<site>@<step>" turns one value of that
// site non-finite at that (1-based) step, so tests can show what the suite does then. Sites:
//   bc.loss, bc.weights       a BC training step's loss / weights
//   dp.weights                the DP weights after that many steps (seen at the next step)
//   dsp.actions               the actions stage 2 samples to score its batch at that stage-2 step
//   eval.actions              the policy's actions at that evaluation time step
//   eval.physics              episode 0's physics state at that evaluation time step
//   demo.physics              perturbed demonstration 0's physics state at that time step
//   cell.interrupt            not a value: the process ends (std::_Exit, as if killed) right after
//                             the cell's snapshot at that training step is written (core/snapshot.hpp)
// DSPBENCH_SWEEP_FAIL=<text> makes the sweep's cells whose label contains <text> throw.
// DSPBENCH_SWEEP_UNSHARED=1 makes the sweep run every cell on its own, sharing no work
// (benchmark/shared_work.hpp); it changes no result, so it is not in active_test_hooks().
//
// The hooks exist only in the test build of the executable (dspbench_test_hooks, built when the
// tests are: core/fault.cpp compiled a second time with DSPBENCH_TEST_HOOKS). In `dspbench`
// itself every function below answers "no fault", and a set variable is reported once on stderr
// as ignored, so a real run can never be steered or its cache poisoned by them.
#pragma once

#include <string>

namespace dspbench {

// The step at which `site` is to fail, or -1.
int fault_step(const char* site);
// The value of a test-hook variable (DSPBENCH_SWEEP_FAIL), or "" (always "" outside test builds).
std::string test_hook(const char* variable);
// What the active hooks are, for the cache key and the row ("" when none; always "" outside
// test builds): a cell computed under a fault is never reused by a run without it. Except
// cell.interrupt: it changes no result (the killed cell writes no row), and the run after it,
// without the hook, must find the killed cell's snapshot under the same key.
std::string active_test_hooks();

}  // namespace dspbench
