// The method registry: a new method is one file plus one line here.
#include "core/method.hpp"

#include <algorithm>

#include "baselines/sections.hpp"
#include "dsp/dsp_section.hpp"
#include "dsp/filter_diagnosis.hpp"

namespace dspbench {

std::unique_ptr<Method> make_bc_method();
std::unique_ptr<Method> make_dp_method();
std::unique_ptr<Method> make_dsp_method();
std::unique_ptr<Method> make_clean_only_method();
std::unique_ptr<Method> make_oracle_method();
std::unique_ptr<Method> make_dsp_oracle_method();

namespace {
using baselines::bc_section;
using baselines::dp_section;
using dsp::dsp_section;
int bc_steps(const Profile& p) { return p.integer_option(bc_section(), "steps"); }
int dp_steps(const Profile& p) { return p.integer_option(dp_section(), "steps"); }
int dsp_stage1(const Profile& p) { return p.integer_option(dsp_section(), "stage1_steps"); }
int dsp_stage2(const Profile& p) { return p.integer_option(dsp_section(), "stage2_steps"); }
int dsp_steps(const Profile& p) { return dsp_stage1(p) + dsp_stage2(p); }

// CPU-seconds on the development machine (2-vCPU Zen 5), at batch 256 and hidden 512: the
// diffusion steps are dspbench_micro's medians with two processes side by side, one thread each,
// as the sweep runs its cells (stage 1 7.5–8.0 ms, stage 2 14.6–15.4 ms; the sampling pass alone
// on one thread); the BC slope is `dspbench train` at 200 vs 1200 BC steps.
constexpr double kDiffusionStep = 0.0078;  // s per stage-1 / DP step, one core of two busy
constexpr double kStage2Step = 0.0150;     // s per DSP stage-2 step (5-step sampling of the batch + kept-row update)
constexpr double kBcStep = 0.0062;         // s per BC step (train slope)
constexpr double kSamplePass = 0.0103;     // s per 5-step sampling pass on 256 samples
constexpr double kBcCall = kBcStep / 3;    // forward only

double bc_seconds(const Profile& p, const TrainCost&) { return bc_steps(p) * kBcStep; }
double dp_seconds(const Profile& p, const TrainCost&) { return dp_steps(p) * kDiffusionStep; }
// With nothing droppable (no D̃, only D̃ filtered) stage 2 is plain training: no scoring pass.
// Online, every stage-2 step scores its batch (kStage2Step − kDiffusionStep), once per policy
// sample of δ ([method.dsp] error_samples); offline, one pass scores the droppable rows once and
// stage 2 then trains unfiltered.
double dsp_seconds(const Profile& p, const TrainCost& c) {
  const int samples = p.integer_option(dsp_section(), "error_samples");
  const double stages = (dsp_stage1(p) + dsp_stage2(p)) * kDiffusionStep;
  if (!c.scored) return stages;
  if (c.offline) return stages + samples * kSamplePass * static_cast<double>(c.scored_rows) / 256.0;
  return stages + dsp_stage2(p) * samples * (kStage2Step - kDiffusionStep);
}
double dsp_unscored_seconds(const Profile& p, const TrainCost&) { return dsp_seconds(p, TrainCost{}); }
double dsp_stage1_seconds(const Profile& p) { return dsp_stage1(p) * kDiffusionStep; }
// dsp and dsp_oracle: the normalisers on the same set, the model from the same init stream, the
// clean set D drawn from the same train stream (dsp/dsp_method.cpp train_stage1).
const MethodEntry::SharedStage1 kDspStage1{"dsp", &dsp_stage1, &dsp_stage1_seconds};
}  // namespace

Registry<MethodEntry>& method_registry() {
  static Registry<MethodEntry> registry("method", {
      {"bc", "behaviour cloning: MLP regression of actions (MSE), on D+D~", &make_bc_method, &bc_steps, "BC", "",
       false, &bc_seconds, kBcCall, &bc_section},
      {"dp", "diffusion policy on D+D~ unfiltered (the paper's 'Perturbed' column when N~>0)", &make_dp_method,
       &dp_steps, "DP", "Perturbed", false, &dp_seconds, kSamplePass, &dp_section},
      {"dsp", "Diffusion Stabilizer Policy: stage 1 on D, stage 2 on D+D~ filtered by the action error",
       &make_dsp_method, &dsp_steps, "DSP", "", true, &dsp_seconds, kSamplePass, &dsp_section,
       {{dsp::kDiagnosisSuffix, "filter_diagnosis"}}, &kDspStage1},
      {"clean_only", "bound: the diffusion policy of dp on D alone (D~ thrown away)", &make_clean_only_method,
       &dp_steps, "Clean only", "", false, &dp_seconds, kSamplePass, &dp_section},
      {"oracle", "bound: the diffusion policy of dp on D+D~ less the transitions labelled perturbed (a perfect filter)",
       &make_oracle_method, &dp_steps, "Oracle", "", false, &dp_seconds, kSamplePass, &dp_section},
      {"dsp_oracle", "not the paper's: DSP's two stages with a perfect filter (stage 2 leaves out D~'s samples labelled perturbed)",
       &make_dsp_oracle_method, &dsp_steps, "DSP, oracle filter", "", false, &dsp_unscored_seconds, kSamplePass,
       &dsp_section, {}, &kDspStage1},
  });
  return registry;
}

MethodSections method_sections() {
  MethodSections out;
  for (const auto& m : method_registry()) {
    if (!m.section) continue;
    const MethodSection* s = &m.section();
    if (std::find(out.begin(), out.end(), s) == out.end()) out.push_back(s);
  }
  return out;
}

const MethodEntry& find_method(const std::string& name) { return method_registry().find(name); }

std::unique_ptr<Method> make_method(const std::string& name) { return find_method(name).factory(); }

}  // namespace dspbench
