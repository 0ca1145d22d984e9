// One contiguous buffer for every parameter of a model, with a parallel gradient buffer.
//
// Keeping parameters flat makes AdamW, EMA and finite-difference tests single loops over
// one array, and lets a whole model be copied (e.g. into an EMA copy) with one memcpy.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <vector>

#include "core/snapshot.hpp"
#include "core/tensor.hpp"
#include "nn/huge_page_allocator.hpp"

namespace dspbench::nn {

using MapRM = Eigen::Map<MatRM>;
using ConstMapRM = Eigen::Map<const MatRM>;
using FloatBuffer = std::vector<float, HugePageAllocator<float>>;

// Where one parameter tensor lives inside a ParameterStore (row-major rows × cols).
struct ParamSlot {
  std::ptrdiff_t offset = -1;
  Eigen::Index rows = 0;
  Eigen::Index cols = 0;
  Eigen::Index size() const { return rows * cols; }
};

class ParameterStore {
 public:
  // Reserves a rows × cols tensor (zero-initialised). Offsets are padded to 16 floats so
  // every tensor starts on a 64-byte boundary (full AVX-512 vectors).
  ParamSlot add(Eigen::Index rows, Eigen::Index cols);

  // Length of the buffers (including alignment padding, which stays 0).
  std::size_t size() const { return values_.size(); }
  // Number of real parameters (without padding).
  std::size_t num_parameters() const { return num_parameters_; }
  float* values() { return values_.data(); }
  const float* values() const { return values_.data(); }
  float* grads() { return grads_.data(); }
  const float* grads() const { return grads_.data(); }
  FloatBuffer& value_buffer() { return values_; }
  const FloatBuffer& value_buffer() const { return values_; }

  MapRM value(const ParamSlot& s) { return MapRM(values_.data() + s.offset, s.rows, s.cols); }
  ConstMapRM value(const ParamSlot& s) const {
    return ConstMapRM(values_.data() + s.offset, s.rows, s.cols);
  }
  MapRM grad(const ParamSlot& s) { return MapRM(grads_.data() + s.offset, s.rows, s.cols); }

  void zero_grads();
  // True when every value is finite.
  bool all_finite() const;

  // The values, for snapshots (core/snapshot.hpp); restore demands a store of the same layout.
  // Gradients are not kept: every backward pass writes all of them before the optimizer reads them.
  void save(SnapshotWriter& out) const { out(values_); }
  void restore(SnapshotReader& in) { in.same_size(values_, "a parameter store"); }

 private:
  FloatBuffer values_;
  FloatBuffer grads_;
  std::size_t num_parameters_ = 0;
};

}  // namespace dspbench::nn
