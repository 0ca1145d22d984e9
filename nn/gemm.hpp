// Row-major float GEMM without per-call heap allocation.
//
// With AVX-512 (the -march=native build on the target machine) this is a packed,
// register-blocked SGEMM (nn/gemm.cpp): 8×32 micro-tiles of zmm FMAs over B panels packed
// into one thread-local buffer allocated on first use, plus a dot-product path for narrow
// Y = X·Wᵀ outputs (n ≤ 8). Without AVX-512 it falls back to Eigen's own blocked kernel
// (Eigen 3.4 internal API) over thread-local packing buffers that only grow.
// Either way every element of c sums its k products in a fixed order that depends only on
// the shapes: results are bit-identical across reruns and independent of thread settings.
#pragma once

#include "core/tensor.hpp"
#include "nn/layers.hpp"

namespace dspbench::nn {

enum class Op { kNone, kTranspose };

// c = op(a)·op(b) (accumulate = false) or c += op(a)·op(b) (accumulate = true).
// c must already have the product's shape and must not alias a or b.
// Uses the calling thread's compute threads (nn/compute_threads.hpp) when the product is
// large enough; the result does not depend on it.
void gemm(const ConstRefRM& a, Op op_a, const ConstRefRM& b, Op op_b, RefRM c, bool accumulate);

// Part `part` of `parts` of the same product, on the calling thread only: a contiguous range
// of C's column panels (or, for narrow C, of its rows). The parts together write all of C,
// each element exactly as gemm() does.
void gemm_part(const ConstRefRM& a, Op op_a, const ConstRefRM& b, Op op_b, RefRM c, bool accumulate, int part,
               int parts);

// op(B) (k×n) packed once into the panel layout gemm() builds on every call, for a B that
// several products reuse unchanged (the sampling pass: five denoising steps on one set of
// EMA weights). The buffer only grows, so repacking a same-sized B does not allocate.
class PackedB {
 public:
  void pack(const ConstRefRM& b, Op op_b);
  Eigen::Index k() const { return k_; }
  Eigen::Index n() const { return n_; }
  const float* data() const { return data_.data(); }

 private:
  Eigen::Index k_ = 0, n_ = 0;
  FloatBuffer data_;
};

// c (+)= op(a)·B for a packed B. For n > 8 every element of c is exactly what
// gemm(a, op_a, b, op_b, c, accumulate) gives (the same panels, summed in the same order);
// gemm's narrow path for n <= 8 is not used here.
void gemm_packed(const ConstRefRM& a, Op op_a, const PackedB& b, RefRM c, bool accumulate);

}  // namespace dspbench::nn
