#include "nn/parameter_store.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace dspbench::nn {

ParamSlot ParameterStore::add(Eigen::Index rows, Eigen::Index cols) {
  DSP_DEMAND(rows > 0 && cols > 0, "parameter shape must be positive, got " << rows << "x" << cols);
  constexpr std::size_t kAlign = 16;
  const std::size_t offset = (values_.size() + kAlign - 1) / kAlign * kAlign;
  const std::size_t end = offset + static_cast<std::size_t>(rows * cols);
  values_.resize(end, 0.0f);
  grads_.resize(end, 0.0f);
  num_parameters_ += static_cast<std::size_t>(rows * cols);
  return ParamSlot{static_cast<std::ptrdiff_t>(offset), rows, cols};
}

void ParameterStore::zero_grads() { std::fill(grads_.begin(), grads_.end(), 0.0f); }

bool ParameterStore::all_finite() const {
  // x*0 is 0 for finite x and NaN for NaN/Inf, so one vectorised sum checks everything
  // without the overflow a plain sum of large values could cause.
  const Eigen::Map<const Eigen::ArrayXf> v(values_.data(), static_cast<Eigen::Index>(values_.size()));
  return (v * 0.0f).sum() == 0.0f;
}

}  // namespace dspbench::nn
