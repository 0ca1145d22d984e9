// Row-major float GEMM without per-call heap allocation.
//
// Eigen's product operator mallocs its packing buffers (hundreds of KB) on every call; with
// glibc that can become an mmap/munmap pair per product, which costs up to 3x on the layer
// sizes here, and a training step is meant not to allocate at all. This wrapper calls
// Eigen's own blocked kernel (Eigen 3.4 internal API, the version Debian ships) with packing
// buffers that are kept per thread and only grow.
#pragma once

#include "core/tensor.hpp"
#include "nn/layers.hpp"

namespace dspbench::nn {

enum class Op { kNone, kTranspose };

// c = op(a)·op(b) (accumulate = false) or c += op(a)·op(b) (accumulate = true).
// c must already have the product's shape and must not alias a or b.
void gemm(const ConstRefRM& a, Op op_a, const ConstRefRM& b, Op op_b, RefRM c, bool accumulate);

}  // namespace dspbench::nn
