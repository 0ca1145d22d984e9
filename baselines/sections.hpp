// The profile sections of the baselines: [method.bc] and [method.dp] (dp's section also sets the
// schedule of the filter's bounds, clean_only and oracle, which are dp on a subset).
#pragma once

#include "core/profile.hpp"

namespace dspbench::baselines {

const MethodSection& bc_section();  // steps, lr
const MethodSection& dp_section();  // steps

}  // namespace dspbench::baselines
