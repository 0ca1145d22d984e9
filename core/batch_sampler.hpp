// Uniform minibatches with replacement (CleanDiffuser's tutorial draws indices the same way).
#pragma once

#include <vector>

#include "core/dataset.hpp"
#include "core/rng.hpp"

namespace dspbench {

// Holds normalised copies of a dataset and fills preallocated batch buffers.
class BatchSampler {
 public:
  // `perturbed` is the ground-truth label, `from_perturbed` whether the row belongs to D̃.
  BatchSampler(const MatRM& inputs, const MatRM& actions, const std::vector<uint8_t>& perturbed,
               const std::vector<uint8_t>& from_perturbed, int batch_size)
      : inputs_(inputs), actions_(actions), perturbed_(perturbed), from_perturbed_(from_perturbed),
        batch_inputs_(batch_size, inputs.cols()), batch_actions_(batch_size, actions.cols()),
        batch_perturbed_(batch_size, 0), batch_from_perturbed_(batch_size, 0), batch_rows_(batch_size, 0) {}

  void draw(Rng& rng) {
    const uint64_t n = static_cast<uint64_t>(inputs_.rows());
    for (int b = 0; b < batch_inputs_.rows(); ++b) {
      const auto i = static_cast<Eigen::Index>(rng.below(n));
      batch_inputs_.row(b) = inputs_.row(i);
      batch_actions_.row(b) = actions_.row(i);
      batch_perturbed_[b] = perturbed_[i];
      batch_from_perturbed_[b] = from_perturbed_[i];
      batch_rows_[b] = static_cast<int>(i);
    }
  }
  const MatRM& inputs() const { return batch_inputs_; }
  const MatRM& actions() const { return batch_actions_; }
  const std::vector<uint8_t>& perturbed() const { return batch_perturbed_; }
  bool from_perturbed(int row) const { return batch_from_perturbed_[row] != 0; }
  // The dataset row that batch row `b` was drawn from.
  int source_row(int b) const { return batch_rows_[b]; }
  int batch_size() const { return static_cast<int>(batch_inputs_.rows()); }

 private:
  const MatRM& inputs_;
  const MatRM& actions_;
  const std::vector<uint8_t>& perturbed_;
  const std::vector<uint8_t>& from_perturbed_;
  MatRM batch_inputs_, batch_actions_;
  std::vector<uint8_t> batch_perturbed_, batch_from_perturbed_;
  std::vector<int> batch_rows_;
};

}  // namespace dspbench
