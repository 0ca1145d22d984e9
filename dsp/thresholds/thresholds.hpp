// Per-batch filtering thresholds for the Diffusion Stabilizer Policy.
//
// The policy predicts â for every (o', a') in a batch, computes δ = ‖â − a'‖² and keeps the
// samples with δ ≤ γ; a sample with δ > γ is left out of that batch's loss (paper, Method and
// appendix "Implementation Details of Adaptive Thresholding Methods"). γ is one of the
// functions below, selected by name through the registry.
//
// Shared conventions (every function):
//  - an empty batch is an error (dspbench::Error): there is no threshold to define;
//  - a single value, or a batch whose values are all equal, returns that value, so with the
//    δ ≤ γ rule every sample is kept;
//  - the result is never NaN.
// The adaptive methods (otsu, gmm, kmeans) work on log δ, as the paper does because δ is
// heavily concentrated near zero, and map the cut back with exp; they therefore demand every
// δ > 0 and finite. mean/strict/loose accept any finite δ.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "core/registry.hpp"
#include <vector>

namespace dspbench::thresholds {

using ThresholdFunction = double (*)(std::span<const double> errors);

struct ThresholdEntry {
  std::string_view name;
  std::string_view description;
  ThresholdFunction compute;
  bool log_space;  // true ⇒ needs every error > 0 (see demand_log_space_ready)
};

// ---- The thresholds ---------------------------------------------------------------------

// μ̂, the batch mean (paper default for action-level perturbation).
double mean_threshold(std::span<const double> errors);
// μ̂ − σ̂ with σ̂² = Σ(δ − μ̂)²/(M − 1) (paper, trajectory-level perturbation). It may lie below
// every δ and then drops the whole batch; that is the paper's definition, not clamped here.
// M = 1 uses σ̂ = 0.
double strict_threshold(std::span<const double> errors);
// μ̂ − σ̂², the second reading of "strict": the paper defines σ̂ through σ̂² = the sample variance
// but calls σ̂ "the empirical variance" in words, and its LaTeX comment on the filter-modes table
// reads "thr=mean-var(strict)". Above μ̂ − σ̂ when σ̂ < 1 (δ is small in normalised units), so it
// lies below zero less often.
double strict_variance_threshold(std::span<const double> errors);
// μ̂ + σ̂ (same σ̂).
double loose_threshold(std::span<const double> errors);
// Otsu on log δ: 40 equal bins over [min, max]; the cut at the inner bin edge that maximises
// the between-class variance w₀w₁(m₀ − m₁)² of the two groups of values (class means from the
// values themselves, not bin centres); the first edge wins ties. Returns exp(edge).
double otsu_threshold(std::span<const double> errors);
// Two-component 1-D Gaussian mixture on log δ, fitted by EM: means start at the 10th and 90th
// percentiles (NumPy linear; min and max if those coincide), equal weights, the pooled variance
// for both; variances get +1e-6 each M-step; at most 500 iterations, stopping when the mean
// log-likelihood changes by less than 1e-3 (scikit-learn's defaults). Returns exp(x) for the x
// between the two means where the weighted densities are equal; if no such point exists (one
// component dominates the whole interval) the midpoint of the means is used.
double gmm_threshold(std::span<const double> errors);
// Two-means (Lloyd) on log δ, centres initialised at min and max, iterated until the
// assignment stops changing (at most 300 rounds). Returns exp(midpoint of the centres).
double kmeans_threshold(std::span<const double> errors);

// ---- Registry ---------------------------------------------------------------------------

// Every threshold the suite knows, in presentation order (mutable only for add() at start-up).
Registry<ThresholdEntry>& threshold_registry();
std::vector<std::string> threshold_names();
// Unknown name → dspbench::Error that names it, suggests the nearest known name and lists all.
const ThresholdEntry& find_threshold(std::string_view name);
// find_threshold(name) + its log-space precondition + compute.
double compute_threshold(std::string_view name, std::span<const double> errors);

// The filtering rule shared by every caller: keep iff δ ≤ γ.
inline bool keeps(double error, double threshold) { return error <= threshold; }

// Throws unless every error is > 0 and finite, naming the method and the first bad index.
void demand_log_space_ready(std::string_view method, std::span<const double> errors);

}  // namespace dspbench::thresholds
