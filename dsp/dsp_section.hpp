// DSP's profile section, [method.dsp]: the two stages' lengths and how often stage 2 writes a
// filter-log row. dsp_oracle (the same two stages with a perfect filter) reads it too.
#pragma once

#include "core/profile.hpp"

namespace dspbench::dsp {

const MethodSection& dsp_section();  // stage1_steps, stage2_steps, filter_log_every

}  // namespace dspbench::dsp
