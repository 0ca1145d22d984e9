// A plain multi-layer perceptron: Linear layers with one hidden activation and an
// optional output activation, with its own preallocated activation buffers.
#pragma once

#include <vector>

#include "nn/layers.hpp"

namespace dspbench::nn {

class Mlp {
 public:
  Mlp() = default;
  // dims = {in, hidden..., out}; registers its parameters in `store`.
  // precision: of every layer's products (nn/gemm.hpp).
  Mlp(ParameterStore& store, std::vector<int> dims, Activation hidden, Activation output,
      Precision precision = Precision::kFp32);
  void init(ParameterStore& store, Rng& rng) const;

  // Sizes the activation buffers; a no-op when the batch size is unchanged.
  void resize(Eigen::Index batch);
  Eigen::Index batch() const { return batch_; }

  // Returns the output (batch × out), valid until the next forward. x must have batch rows.
  const MatRM& forward(const ParameterStore& store, const ConstRefRM& x, bool training);
  // After a training-mode forward: writes all parameter gradients; dx (batch × in) if wanted.
  void backward(ParameterStore& store, const ConstRefRM& x, const ConstRefRM& dy);
  void backward(ParameterStore& store, const ConstRefRM& x, const ConstRefRM& dy, RefRM dx);

  int in_features() const { return dims_.front(); }
  int out_features() const { return dims_.back(); }
  const std::vector<Linear>& layers() const { return layers_; }

 private:
  void backward_impl(ParameterStore& store, const ConstRefRM& x, const ConstRefRM& dy, RefRM* dx);

  std::vector<int> dims_;
  std::vector<Linear> layers_;
  Activation hidden_ = Activation::kReLU;
  Activation output_ = Activation::kIdentity;
  Eigen::Index batch_ = 0;
  std::vector<MatRM> pre_;    // pre-activation of each layer
  std::vector<MatRM> post_;   // post-activation of each layer (post_.back() is the output)
  std::vector<MatRM> deriv_;  // f'(pre) of each layer
  MatRM grad_a_;              // gradient buffers, ping-ponged layer to layer
  MatRM grad_b_;
};

}  // namespace dspbench::nn
