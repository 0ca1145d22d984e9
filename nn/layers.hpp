// Layers with hand-written forward and backward passes on batches (one sample per row).
//
// Layers hold only parameter slots; activations live in buffers the caller owns and sizes
// once per batch size, so a training step does no heap allocation. Backward passes write
// (not accumulate) parameter gradients: every parameter is used once per forward pass.
#pragma once

#include <Eigen/Core>

#include "core/rng.hpp"
#include "core/tensor.hpp"
#include "nn/parameter_store.hpp"

namespace dspbench::nn {

using RefRM = Eigen::Ref<MatRM>;
using ConstRefRM = Eigen::Ref<const MatRM>;

class PackedB;  // nn/gemm.hpp

// The operands of a layer's matrix products (nn/gemm.hpp): fp32, or bf16 rounded operands with
// fp32 accumulation. Parameters, gradients and activations are fp32 either way.
enum class Precision { kFp32, kBf16 };

// y = x·Wᵀ + b with W stored out × in (PyTorch layout).
class Linear {
 public:
  Linear() = default;
  Linear(ParameterStore& store, int in_features, int out_features, Precision precision = Precision::kFp32);

  // PyTorch default: weight then bias, each U(±1/sqrt(in_features)), drawn row-major.
  void init(ParameterStore& store, Rng& rng) const;

  void forward(const ParameterStore& store, const ConstRefRM& x, RefRM y) const;
  // The same with Wᵀ already packed (PackedB of weight(), Op::kTranspose, at precision()): the same bits.
  void forward(const ParameterStore& store, const PackedB& weight_t, const ConstRefRM& x, RefRM y) const;
  // Writes dW = dyᵀ·x and db = Σ dy into the store's gradients.
  void backward_params(ParameterStore& store, const ConstRefRM& x, const ConstRefRM& dy) const;
  // Part `part` of `parts` of backward_params on the calling thread (a range of dW's columns
  // and of db); the parts together give exactly backward_params' result.
  void backward_params_part(ParameterStore& store, const ConstRefRM& x, const ConstRefRM& dy, int part,
                            int parts) const;
  // dx = dy·W. dx may be narrower than in_features: then only the gradient of the leading
  // input columns is computed (the rest, e.g. re-injected raw inputs, is not needed).
  void backward_input(const ParameterStore& store, const ConstRefRM& dy, RefRM dx) const;

  int in_features() const { return in_; }
  int out_features() const { return out_; }
  Precision precision() const { return precision_; }
  const ParamSlot& weight() const { return weight_; }
  const ParamSlot& bias() const { return bias_; }

 private:
  int in_ = 0;
  int out_ = 0;
  Precision precision_ = Precision::kFp32;
  ParamSlot weight_;
  ParamSlot bias_;
};

// Per-sample group normalisation over contiguous feature groups, with per-feature affine
// (weight 1, bias 0 at init), biased variance, as torch.nn.GroupNorm on (B, C).
class GroupNorm1d {
 public:
  GroupNorm1d() = default;
  GroupNorm1d(ParameterStore& store, int features, int groups, float eps = 1e-5f);
  void init(ParameterStore& store) const;

  // x_hat (B×C) and rstd (B×groups) are kept for backward.
  void forward(const ParameterStore& store, const ConstRefRM& x, RefRM x_hat, RefRM rstd, RefRM y) const;
  // y = GELU(GroupNorm(x)), with the bits of forward() followed by activation_forward(_train)
  // with kGELU, in one pass per row where the group size allows (AVX-512, multiple of 16).
  // With dydx (training) x_hat, rstd and gelu' are stored for the backward pass; without it
  // they are not needed and x_hat, rstd and gn_out are only scratch for the unfused path.
  void forward_gelu(const ParameterStore& store, const ConstRefRM& x, RefRM x_hat, RefRM rstd, RefRM gn_out, RefRM y,
                    RefRM* dydx) const;
  // dγ, dβ and dx; dx may alias dy.
  void backward(ParameterStore& store, const ConstRefRM& x_hat, const ConstRefRM& rstd,
                const ConstRefRM& dy, RefRM dx) const;
  // dx only (dx may alias dy): rows are independent, so a caller may split them.
  void backward_input(const ParameterStore& store, const ConstRefRM& x_hat, const ConstRefRM& rstd,
                      const ConstRefRM& dy, RefRM dx) const;
  // dγ and dβ of features in part `part` of `parts` (a contiguous range), summed over rows in order.
  void backward_params_part(ParameterStore& store, const ConstRefRM& x_hat, const ConstRefRM& dy, int part,
                            int parts) const;

  int features() const { return features_; }
  int groups() const { return groups_; }

 private:
  int features_ = 0;
  int groups_ = 0;
  float eps_ = 1e-5f;
  ParamSlot weight_;
  ParamSlot bias_;
};

enum class Activation { kIdentity, kReLU, kLeakyReLU, kGELU, kTanh };

constexpr float kLeakySlope = 0.01f;

// y = f(x). y may alias x.
void activation_forward(Activation a, const ConstRefRM& x, RefRM y);
// Also stores f'(x) for the backward pass (for GELU this saves recomputing erf there).
// No aliasing between x, y and dydx.
void activation_forward_train(Activation a, const ConstRefRM& x, RefRM y, RefRM dydx);
// dx = dy ⊙ f'(x) given the f'(x) saved by the forward pass. dx may alias dy.
void activation_backward(const ConstRefRM& dydx, const ConstRefRM& dy, RefRM dx);

}  // namespace dspbench::nn
