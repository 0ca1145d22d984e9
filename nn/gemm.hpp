// Row-major float GEMM without per-call heap allocation.
//
// With AVX-512 (the -march=native build on the target machine) this is a packed,
// register-blocked SGEMM (nn/gemm.cpp): 8×32 micro-tiles of zmm FMAs over B panels packed
// into one thread-local buffer allocated on first use, plus a dot-product path for narrow
// Y = X·Wᵀ outputs (n ≤ 8). Without AVX-512 it falls back to Eigen's own blocked kernel
// (Eigen 3.4 internal API) over thread-local packing buffers that only grow.
// Either way every element of c sums its k products in a fixed order that depends only on
// the shapes: results are bit-identical across reruns and independent of thread settings.
//
// Precision::kBf16 (AVX-512 BF16 only): op(A) and op(B) are rounded to bfloat16 (round to
// nearest even, VCVTNE2PS2BF16) and their products accumulated in fp32 by VDPBF16PS, two k
// per instruction, in the same fixed, shape-only order: bit-identical across reruns and
// threads within the precision. C stays fp32, and so does everything outside the products.
#pragma once

#include <string>

#include "core/tensor.hpp"
#include "nn/layers.hpp"

namespace dspbench::nn {

enum class Op { kNone, kTranspose };

// "fp32" | "bf16", the profile's `precision`; parse_precision throws on anything else.
const char* precision_name(Precision precision);
Precision parse_precision(const std::string& name);
// Whether this build and this CPU can run Precision::kBf16 (built with AVX-512 BF16 and the CPU
// reports avx512_bf16).
bool bf16_available();
// "" when `precision` can run here, else why not (the text require_precision throws).
// cpu_has_bf16: what the CPU reports (a parameter so that the text can be tested anywhere).
std::string precision_unavailable(Precision precision, bool cpu_has_bf16);
// Throws Error with precision_unavailable's text when `precision` cannot run here: a bf16
// profile on a CPU without AVX-512 BF16 is refused, never silently run in fp32.
void require_precision(Precision precision);

// c = op(a)·op(b) (accumulate = false) or c += op(a)·op(b) (accumulate = true).
// c must already have the product's shape and must not alias a or b.
// Uses the calling thread's compute threads (nn/compute_threads.hpp) when the product is
// large enough; the result does not depend on it.
void gemm(const ConstRefRM& a, Op op_a, const ConstRefRM& b, Op op_b, RefRM c, bool accumulate,
          Precision precision = Precision::kFp32);

// Part `part` of `parts` of the same product, on the calling thread only: a contiguous range
// of C's column panels (or, for narrow C, of its rows). The parts together write all of C,
// each element exactly as gemm() does.
void gemm_part(const ConstRefRM& a, Op op_a, const ConstRefRM& b, Op op_b, RefRM c, bool accumulate, int part,
               int parts, Precision precision = Precision::kFp32);

// op(B) (k×n) packed once into the panel layout gemm() builds on every call, for a B that
// several products reuse unchanged (the sampling pass: five denoising steps on one set of
// EMA weights). The buffer only grows, so repacking a same-sized B does not allocate.
// With Precision::kBf16 the panels hold bf16 pairs (gemm's bf16 layout) and gemm_packed
// gives gemm's bf16 bits.
class PackedB {
 public:
  void pack(const ConstRefRM& b, Op op_b, Precision precision = Precision::kFp32);
  Eigen::Index k() const { return k_; }
  Eigen::Index n() const { return n_; }
  Precision precision() const { return precision_; }
  const float* data() const { return data_.data(); }

 private:
  Eigen::Index k_ = 0, n_ = 0;
  Precision precision_ = Precision::kFp32;
  FloatBuffer data_;
};

// c (+)= op(a)·B for a packed B. For n > 8 every element of c is exactly what
// gemm(a, op_a, b, op_b, c, accumulate) gives (the same panels, summed in the same order);
// gemm's narrow path for n <= 8 is not used here.
void gemm_packed(const ConstRefRM& a, Op op_a, const PackedB& b, RefRM c, bool accumulate);

}  // namespace dspbench::nn
