#include "nn/layers.hpp"

#include <unsupported/Eigen/SpecialFunctions>

#include <cmath>

#include "core/error.hpp"
#include "nn/gemm.hpp"

namespace dspbench::nn {

Linear::Linear(ParameterStore& store, int in_features, int out_features)
    : in_(in_features), out_(out_features) {
  DSP_DEMAND(in_features > 0 && out_features > 0,
             "Linear needs positive sizes, got " << in_features << "->" << out_features);
  weight_ = store.add(out_features, in_features);
  bias_ = store.add(1, out_features);
}

void Linear::init(ParameterStore& store, Rng& rng) const {
  const double bound = 1.0 / std::sqrt(static_cast<double>(in_));
  float* w = store.values() + weight_.offset;
  for (Eigen::Index i = 0; i < weight_.size(); ++i) w[i] = static_cast<float>(rng.uniform(-bound, bound));
  float* b = store.values() + bias_.offset;
  for (Eigen::Index i = 0; i < bias_.size(); ++i) b[i] = static_cast<float>(rng.uniform(-bound, bound));
}

void Linear::forward(const ParameterStore& store, const ConstRefRM& x, RefRM y) const {
  DSP_ASSERT(x.cols() == in_ && y.cols() == out_ && y.rows() == x.rows(), "Linear::forward shapes");
  const auto w = store.value(weight_);
  const auto b = store.value(bias_);
  // Bias first, then accumulate the product: one pass less over y.
  y.rowwise() = b.row(0);
  gemm(x, Op::kNone, w, Op::kTranspose, y, true);
}

void Linear::backward_params(ParameterStore& store, const ConstRefRM& x, const ConstRefRM& dy) const {
  DSP_ASSERT(x.cols() == in_ && dy.cols() == out_ && dy.rows() == x.rows(), "Linear::backward shapes");
  auto dw = store.grad(weight_);
  gemm(dy, Op::kTranspose, x, Op::kNone, dw, false);
  // Row-by-row accumulation keeps memory access contiguous for the row-major dy.
  Eigen::Map<Eigen::RowVectorXf> db(store.grads() + bias_.offset, out_);
  db.setZero();
  for (Eigen::Index r = 0; r < dy.rows(); ++r) db += dy.row(r);
}

void Linear::backward_input(const ParameterStore& store, const ConstRefRM& dy, RefRM dx) const {
  DSP_ASSERT(dy.cols() == out_ && dx.rows() == dy.rows() && dx.cols() <= in_, "Linear::backward_input shapes");
  const auto w = store.value(weight_);
  gemm(dy, Op::kNone, w.leftCols(dx.cols()), Op::kNone, dx, false);
}

GroupNorm1d::GroupNorm1d(ParameterStore& store, int features, int groups, float eps)
    : features_(features), groups_(groups), eps_(eps) {
  DSP_DEMAND(groups > 0 && features > 0 && features % groups == 0,
             "GroupNorm1d: " << features << " features do not split into " << groups << " groups");
  weight_ = store.add(1, features);
  bias_ = store.add(1, features);
}

void GroupNorm1d::init(ParameterStore& store) const {
  store.value(weight_).setOnes();
  store.value(bias_).setZero();
}

void GroupNorm1d::forward(const ParameterStore& store, const ConstRefRM& x, RefRM x_hat, RefRM rstd,
                          RefRM y) const {
  DSP_ASSERT(x.cols() == features_ && rstd.cols() == groups_, "GroupNorm1d::forward shapes");
  const Eigen::Index gs = features_ / groups_;
  const auto gamma = store.value(weight_).row(0).array();
  const auto beta = store.value(bias_).row(0).array();
  const float inv_gs = 1.0f / static_cast<float>(gs);
  for (Eigen::Index r = 0; r < x.rows(); ++r) {
    for (Eigen::Index g = 0; g < groups_; ++g) {
      const auto seg = x.row(r).segment(g * gs, gs).array();
      const float mean = seg.sum() * inv_gs;
      const float var = (seg - mean).square().sum() * inv_gs;
      const float rs = 1.0f / std::sqrt(var + eps_);
      rstd(r, g) = rs;
      x_hat.row(r).segment(g * gs, gs).array() = (seg - mean) * rs;
    }
    y.row(r).array() = x_hat.row(r).array() * gamma + beta;
  }
}

void GroupNorm1d::backward(ParameterStore& store, const ConstRefRM& x_hat, const ConstRefRM& rstd,
                           const ConstRefRM& dy, RefRM dx) const {
  const Eigen::Index gs = features_ / groups_;
  const auto gamma = store.value(weight_).row(0).array();
  Eigen::Map<Eigen::RowVectorXf> dgamma(store.grads() + weight_.offset, features_);
  Eigen::Map<Eigen::RowVectorXf> dbeta(store.grads() + bias_.offset, features_);
  dgamma.setZero();
  dbeta.setZero();
  const float inv_gs = 1.0f / static_cast<float>(gs);
  for (Eigen::Index r = 0; r < dy.rows(); ++r) {
    const auto dyr = dy.row(r).array();
    const auto xhr = x_hat.row(r).array();
    dgamma.array() += dyr * xhr;
    dbeta.array() += dyr;
    // dx here first holds d(x_hat) = dy·γ; the group-wise projection then removes the
    // components along the mean and along x_hat (the normalisation's Jacobian).
    dx.row(r).array() = dyr * gamma;
    for (Eigen::Index g = 0; g < groups_; ++g) {
      auto dseg = dx.row(r).segment(g * gs, gs).array();
      const auto xseg = xhr.segment(g * gs, gs);
      const float m1 = dseg.sum() * inv_gs;
      const float m2 = (dseg * xseg).sum() * inv_gs;
      dseg = (dseg - m1 - xseg * m2) * rstd(r, g);
    }
  }
}

void activation_forward(Activation a, const ConstRefRM& x, RefRM y) {
  const auto xa = x.array();
  switch (a) {
    case Activation::kIdentity:
      if (y.data() != x.data()) y = x;
      break;
    case Activation::kReLU:
      y.array() = xa.max(0.0f);
      break;
    case Activation::kLeakyReLU:
      y.array() = (xa > 0.0f).select(xa, kLeakySlope * xa);
      break;
    case Activation::kGELU:
      y.array() = 0.5f * xa * (1.0f + (xa * static_cast<float>(M_SQRT1_2)).erf());
      break;
    case Activation::kTanh:
      y.array() = xa.tanh();
      break;
  }
}

void activation_forward_train(Activation a, const ConstRefRM& x, RefRM y, RefRM dydx) {
  // f'(x) needs x after y is written, so training mode does not run in place.
  DSP_ASSERT(dydx.data() != x.data() && dydx.data() != y.data() && y.data() != x.data(),
             "activation_forward_train buffers must not alias");
  const auto xa = x.array();
  switch (a) {
    case Activation::kIdentity:
      dydx.setOnes();
      y = x;
      break;
    case Activation::kReLU:
      dydx.array() = (xa > 0.0f).cast<float>();
      y.array() = xa.max(0.0f);
      break;
    case Activation::kLeakyReLU:
      dydx.array() = (xa > 0.0f).cast<float>() * (1.0f - kLeakySlope) + kLeakySlope;
      y.array() = (xa > 0.0f).select(xa, kLeakySlope * xa);
      break;
    case Activation::kGELU: {
      // gelu(x) = x·Φ(x); gelu'(x) = Φ(x) + x·φ(x). Φ is kept in dydx, then completed.
      const float inv_sqrt_2pi = 0.3989422804014327f;
      dydx.array() = 0.5f * (1.0f + (xa * static_cast<float>(M_SQRT1_2)).erf());
      y.array() = xa * dydx.array();
      dydx.array() += xa * inv_sqrt_2pi * (-0.5f * xa * xa).exp();
      break;
    }
    case Activation::kTanh:
      y.array() = xa.tanh();
      dydx.array() = 1.0f - y.array().square();
      break;
  }
}

void activation_backward(const ConstRefRM& dydx, const ConstRefRM& dy, RefRM dx) {
  dx.array() = dy.array() * dydx.array();
}

}  // namespace dspbench::nn
