#include "nn/gemm.hpp"

#include <Eigen/Core>

#include "core/error.hpp"

namespace dspbench::nn {

namespace {

namespace ei = Eigen::internal;

// Blocking sizes as Eigen's own heuristic chooses them, over thread-local packing buffers.
class PersistentBlocking : public ei::level3_blocking<float, float> {
 public:
  PersistentBlocking(Eigen::Index rows, Eigen::Index cols, Eigen::Index depth) {
    this->m_mc = rows;
    this->m_nc = cols;
    this->m_kc = depth;
    ei::computeProductBlockingSizes<float, float, 1, Eigen::Index>(this->m_kc, this->m_mc, this->m_nc,
                                                                   Eigen::Index(1));
    thread_local FloatBuffer pack_a;
    thread_local FloatBuffer pack_b;
    const std::size_t size_a = static_cast<std::size_t>(this->m_mc * this->m_kc);
    const std::size_t size_b = static_cast<std::size_t>(this->m_kc * this->m_nc);
    if (pack_a.size() < size_a) pack_a.resize(size_a);
    if (pack_b.size() < size_b) pack_b.resize(size_b);
    this->m_blockA = pack_a.data();
    this->m_blockB = pack_b.data();
  }
};

template <int LhsOrder, int RhsOrder>
void run_colmajor(Eigen::Index rows, Eigen::Index cols, Eigen::Index depth, const float* lhs, Eigen::Index lhs_stride,
                  const float* rhs, Eigen::Index rhs_stride, float* res, Eigen::Index res_stride) {
  PersistentBlocking blocking(rows, cols, depth);
  ei::general_matrix_matrix_product<Eigen::Index, float, LhsOrder, false, float, RhsOrder, false, Eigen::ColMajor,
                                    1>::run(rows, cols, depth, lhs, lhs_stride, rhs, rhs_stride, res, 1, res_stride,
                                            1.0f, blocking, nullptr);
}

}  // namespace

void gemm(const ConstRefRM& a, Op op_a, const ConstRefRM& b, Op op_b, RefRM c, bool accumulate) {
  const bool ta = op_a == Op::kTranspose, tb = op_b == Op::kTranspose;
  const Eigen::Index m = ta ? a.cols() : a.rows();
  const Eigen::Index k = ta ? a.rows() : a.cols();
  const Eigen::Index n = tb ? b.rows() : b.cols();
  DSP_ASSERT((tb ? b.cols() : b.rows()) == k && c.rows() == m && c.cols() == n, "gemm shapes");
  if (!accumulate) c.setZero();
  if (m == 0 || n == 0 || k == 0) return;
  // The row-major C (m×n) is, in memory, the column-major Cᵀ (n×m) = op(b)ᵀ·op(a)ᵀ; a
  // row-major operand read column-major is its own transpose, hence the storage orders.
  const float* lhs = b.data();
  const float* rhs = a.data();
  const Eigen::Index ls = b.outerStride(), rs = a.outerStride(), cs = c.outerStride();
  if (!tb && !ta) {
    run_colmajor<Eigen::ColMajor, Eigen::ColMajor>(n, m, k, lhs, ls, rhs, rs, c.data(), cs);
  } else if (tb && !ta) {
    run_colmajor<Eigen::RowMajor, Eigen::ColMajor>(n, m, k, lhs, ls, rhs, rs, c.data(), cs);
  } else if (!tb && ta) {
    run_colmajor<Eigen::ColMajor, Eigen::RowMajor>(n, m, k, lhs, ls, rhs, rs, c.data(), cs);
  } else {
    run_colmajor<Eigen::RowMajor, Eigen::RowMajor>(n, m, k, lhs, ls, rhs, rs, c.data(), cs);
  }
}

}  // namespace dspbench::nn
