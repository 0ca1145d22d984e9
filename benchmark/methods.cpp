// The method registry: a new method is one file plus one line here.
#include "core/error.hpp"
#include "core/method.hpp"
#include "core/provenance.hpp"

namespace dspbench {

std::unique_ptr<Method> make_bc_method();
std::unique_ptr<Method> make_dp_method();
std::unique_ptr<Method> make_dsp_method();

const std::vector<MethodEntry>& method_registry() {
  static const std::vector<MethodEntry> entries = {
      {"bc", "behaviour cloning: MLP regression of actions (MSE), on D+D~", &make_bc_method},
      {"dp", "diffusion policy on D+D~ unfiltered (the paper's 'Perturbed' column when N~>0)", &make_dp_method},
      {"dsp", "Diffusion Stabilizer Policy: stage 1 on D, stage 2 on D+D~ filtered by the action error", &make_dsp_method},
  };
  return entries;
}

std::unique_ptr<Method> make_method(const std::string& name) {
  std::vector<std::string> known;
  for (const auto& e : method_registry()) {
    if (e.name == name) return e.factory();
    known.push_back(e.name);
  }
  DSP_DEMAND(false, unknown_name_message("method", name, known));
  return nullptr;
}

}  // namespace dspbench
