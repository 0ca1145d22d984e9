// dataset → method (trainer) → policy: the interface every learning method implements.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/dataset.hpp"
#include "core/profile.hpp"
#include "core/provenance.hpp"
#include "core/tensor.hpp"

namespace dspbench {

class Rng;

// Choices a cell makes beyond the profile (the filter of DSP; ignored by the baselines).
struct TrainOptions {
  std::string threshold = "mean";   // a name from the threshold registry
  std::string mode = "online";      // "online" or "offline"
  // Whether clean samples of a mixed stage-2 batch are scored and can be dropped too. The paper
  // filters the whole mixed batch, so the default is true.
  bool filter_clean = true;
};

// Filter quality over a window of stage-2 steps (or the single offline pass).
struct FilterMetrics {
  int step = 0;               // last stage-2 step of the window (0 for the offline pass)
  long seen = 0;
  long perturbed_seen = 0;
  long dropped = 0;
  long perturbed_dropped = 0;
  double recall = 0;          // perturbed dropped / perturbed seen
  double accuracy = 0;        // (perturbed dropped + clean kept) / seen
  double precision = 0;       // perturbed dropped / dropped
  double kept_fraction = 0;
  double threshold = 0;       // mean threshold value over the window's batches
};

struct TrainOutcome {
  KeyValues options;                       // every choice the method made, for provenance
  std::vector<FilterMetrics> filter_log;   // online: one row per window; offline: the pass
  bool has_filter = false;
  FilterMetrics final_filter;              // last window (online) or the pass (offline)
  double final_loss = 0;
  int steps = 0;
  bool diverged = false;                   // NaN/Inf in loss or weights
  int diverged_at_step = -1;
  std::string divergence_cause;
};

// A trained policy maps raw policy inputs (observation ⊕ goal, one per row) to raw actions.
class Policy {
 public:
  virtual ~Policy() = default;
  virtual void act(const MatRM& inputs, MatRM& actions, Rng& rng) = 0;
};

class Method {
 public:
  virtual ~Method() = default;
  // `clean` is D, `perturbed` is D̃ (possibly empty). Returns the policy; fills `outcome`.
  virtual std::unique_ptr<Policy> train(const Dataset& clean, const Dataset& perturbed, const Profile& profile,
                                        const TrainOptions& options, Rng& rng, TrainOutcome& outcome) = 0;
};

struct MethodEntry {
  std::string name;
  std::string description;
  std::unique_ptr<Method> (*factory)();
};

const std::vector<MethodEntry>& method_registry();
// Throws Error naming the unknown method and suggesting the nearest name.
std::unique_ptr<Method> make_method(const std::string& name);

}  // namespace dspbench
