// The method registry: a new method is one file plus one line here.
#include <cstdlib>

#include "core/error.hpp"
#include "core/method.hpp"
#include "core/provenance.hpp"

namespace dspbench {

std::unique_ptr<Method> make_bc_method();
std::unique_ptr<Method> make_dp_method();
std::unique_ptr<Method> make_dsp_method();
std::unique_ptr<Method> make_clean_only_method();
std::unique_ptr<Method> make_oracle_method();

namespace {
int bc_steps(const Profile& p) { return p.bc_steps; }
int dp_steps(const Profile& p) { return p.dp_steps; }
int dsp_steps(const Profile& p) { return p.dsp_stage1_steps + p.dsp_stage2_steps; }
}  // namespace

const std::vector<MethodEntry>& method_registry() {
  static const std::vector<MethodEntry> entries = {
      {"bc", "behaviour cloning: MLP regression of actions (MSE), on D+D~", &make_bc_method, &bc_steps, "BC"},
      {"dp", "diffusion policy on D+D~ unfiltered (the paper's 'Perturbed' column when N~>0)", &make_dp_method, &dp_steps, "DP"},
      {"dsp", "Diffusion Stabilizer Policy: stage 1 on D, stage 2 on D+D~ filtered by the action error", &make_dsp_method,
       &dsp_steps, "DSP"},
      {"clean_only", "bound: the diffusion policy of dp on D alone (D~ thrown away)", &make_clean_only_method, &dp_steps, "Clean only"},
      {"oracle", "bound: the diffusion policy of dp on D+D~ less the transitions labelled perturbed (a perfect filter)",
       &make_oracle_method, &dp_steps, "Oracle"},
  };
  return entries;
}

const MethodEntry& find_method(const std::string& name) {
  std::vector<std::string> known;
  for (const auto& e : method_registry()) {
    if (e.name == name) return e;
    known.push_back(e.name);
  }
  DSP_DEMAND(false, unknown_name_message("method", name, known));
  std::abort();  // not reached: DSP_DEMAND(false, …) throws
}

std::unique_ptr<Method> make_method(const std::string& name) { return find_method(name).factory(); }

}  // namespace dspbench
