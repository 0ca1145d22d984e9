#include "nn/mlp.hpp"

#include <algorithm>
#include <utility>

#include "core/error.hpp"

namespace dspbench::nn {

Mlp::Mlp(ParameterStore& store, std::vector<int> dims, Activation hidden, Activation output, Precision precision)
    : dims_(std::move(dims)), hidden_(hidden), output_(output) {
  DSP_DEMAND(dims_.size() >= 2, "Mlp needs at least input and output sizes");
  for (std::size_t l = 0; l + 1 < dims_.size(); ++l) layers_.emplace_back(store, dims_[l], dims_[l + 1], precision);
}

void Mlp::init(ParameterStore& store, Rng& rng) const {
  for (const Linear& layer : layers_) layer.init(store, rng);
}

void Mlp::resize(Eigen::Index batch) {
  if (batch == batch_) return;
  DSP_DEMAND(batch > 0, "Mlp batch must be positive, got " << batch);
  batch_ = batch;
  const std::size_t n = layers_.size();
  pre_.resize(n);
  post_.resize(n);
  deriv_.resize(n);
  int widest = 0;
  for (std::size_t l = 0; l < n; ++l) {
    const int w = layers_[l].out_features();
    pre_[l].resize(batch, w);
    post_[l].resize(batch, w);
    deriv_[l].resize(batch, w);
    widest = std::max({widest, w, layers_[l].in_features()});
  }
  grad_a_.resize(batch, widest);
  grad_b_.resize(batch, widest);
}

const MatRM& Mlp::forward(const ParameterStore& store, const ConstRefRM& x, bool training) {
  DSP_DEMAND(x.rows() == batch_ && x.cols() == in_features(),
             "Mlp::forward expects " << batch_ << "x" << in_features() << ", got " << x.rows() << "x" << x.cols());
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    const Activation act = (l + 1 == layers_.size()) ? output_ : hidden_;
    if (l == 0) {
      layers_[l].forward(store, x, pre_[l]);
    } else {
      layers_[l].forward(store, post_[l - 1], pre_[l]);
    }
    if (training) {
      activation_forward_train(act, pre_[l], post_[l], deriv_[l]);
    } else {
      activation_forward(act, pre_[l], post_[l]);
    }
  }
  return post_.back();
}

void Mlp::backward(ParameterStore& store, const ConstRefRM& x, const ConstRefRM& dy) {
  backward_impl(store, x, dy, nullptr);
}

void Mlp::backward(ParameterStore& store, const ConstRefRM& x, const ConstRefRM& dy, RefRM dx) {
  backward_impl(store, x, dy, &dx);
}

void Mlp::backward_impl(ParameterStore& store, const ConstRefRM& x, const ConstRefRM& dy, RefRM* dx) {
  DSP_DEMAND(dy.rows() == batch_ && dy.cols() == out_features(), "Mlp::backward: dy has the wrong shape");
  MatRM* cur = &grad_a_;
  MatRM* next = &grad_b_;
  const std::size_t last = layers_.size() - 1;
  activation_backward(deriv_[last], dy, cur->leftCols(out_features()));
  for (std::size_t l = last + 1; l-- > 0;) {
    const Linear& layer = layers_[l];
    const auto g = cur->leftCols(layer.out_features());
    if (l == 0) {
      layer.backward_params(store, x, g);
      if (dx != nullptr) layer.backward_input(store, g, *dx);
    } else {
      layer.backward_params(store, post_[l - 1], g);
      auto gin = next->leftCols(layer.in_features());
      layer.backward_input(store, g, gin);
      activation_backward(deriv_[l - 1], gin, gin);
      std::swap(cur, next);
    }
  }
}

}  // namespace dspbench::nn
