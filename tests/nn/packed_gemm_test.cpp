// The packed AVX-512 GEMM against a double-precision reference on odd shapes, on blocks
// with outer strides, and for bit-identical reruns.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <tuple>

#include "core/rng.hpp"
#include "nn/compute_threads.hpp"
#include "nn/gemm.hpp"
#include "tests/error_text.hpp"

namespace dspbench::nn {
namespace {

MatRM random_matrix(Rng& rng, Eigen::Index rows, Eigen::Index cols) {
  MatRM m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.normal());
  return m;
}

// op(a)·op(b) in double, element by element.
Eigen::MatrixXd reference(const MatRM& a, Op oa, const MatRM& b, Op ob) {
  const Eigen::MatrixXd ad = a.cast<double>(), bd = b.cast<double>();
  const Eigen::MatrixXd ea = oa == Op::kNone ? ad : Eigen::MatrixXd(ad.transpose());
  const Eigen::MatrixXd eb = ob == Op::kNone ? bd : Eigen::MatrixXd(bd.transpose());
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(ea.rows(), eb.cols());
  for (Eigen::Index i = 0; i < ea.rows(); ++i)
    for (Eigen::Index j = 0; j < eb.cols(); ++j)
      for (Eigen::Index p = 0; p < ea.cols(); ++p) r(i, j) += ea(i, p) * eb(p, j);
  return r;
}

TEST(PackedGemm, MatchesDoubleReferenceOnOddShapes) {
  Rng rng(7);
  const std::tuple<int, int, int> shapes[] = {
      {1, 1, 1},    {1, 1, 7},     {7, 1, 3},    {9, 17, 5},    {8, 32, 16},   {15, 33, 17},  {256, 5, 518},
      {256, 19, 5}, {5, 518, 256}, {128, 19, 256}, {256, 512, 5}, {33, 47, 257}, {17, 64, 513}, {256, 1, 512},
      {3, 100, 31}, {64, 16, 300}};
  for (auto [m, n, k] : shapes) {
    for (Op oa : {Op::kNone, Op::kTranspose}) {
      for (Op ob : {Op::kNone, Op::kTranspose}) {
        const MatRM a = oa == Op::kNone ? random_matrix(rng, m, k) : random_matrix(rng, k, m);
        const MatRM b = ob == Op::kNone ? random_matrix(rng, k, n) : random_matrix(rng, n, k);
        const Eigen::MatrixXd expected = reference(a, oa, b, ob);
        const float tol = 1e-5f * static_cast<float>(k) + 1e-5f;
        MatRM c = random_matrix(rng, m, n);
        const MatRM c0 = c;
        gemm(a, oa, b, ob, c, false);
        EXPECT_LT((c.cast<double>() - expected).cwiseAbs().maxCoeff(), tol) << m << "x" << n << "x" << k;
        c = c0;
        gemm(a, oa, b, ob, c, true);
        EXPECT_LT(((c - c0).cast<double>() - expected).cwiseAbs().maxCoeff(), 2 * tol) << m << "x" << n << "x" << k;
      }
    }
  }
}

TEST(PackedGemm, StridedBlocksLeaveNeighboursUntouched) {
  Rng rng(8);
  for (Op oa : {Op::kNone, Op::kTranspose}) {
    for (Op ob : {Op::kNone, Op::kTranspose}) {
      const int m = 21, n = 35, k = 270;
      MatRM big_a = random_matrix(rng, 300, 300), big_b = random_matrix(rng, 300, 300);
      MatRM big_c = MatRM::Constant(40, 60, 3.0f);
      const auto a = oa == Op::kNone ? big_a.block(2, 3, m, k) : big_a.block(2, 3, k, m);
      const auto b = ob == Op::kNone ? big_b.block(1, 4, k, n) : big_b.block(1, 4, n, k);
      gemm(a, oa, b, ob, big_c.block(5, 7, m, n), false);
      const Eigen::MatrixXd expected = reference(MatRM(a), oa, MatRM(b), ob);
      EXPECT_LT((big_c.block(5, 7, m, n).cast<double>() - expected).cwiseAbs().maxCoeff(), 1e-3);
      MatRM outside = big_c;
      outside.block(5, 7, m, n).setConstant(3.0f);
      EXPECT_EQ((outside.array() != 3.0f).count(), 0);
    }
  }
}

TEST(PackedGemm, RerunsAreBitIdentical) {
  Rng rng(9);
  const MatRM a = random_matrix(rng, 256, 518), w = random_matrix(rng, 512, 518);
  MatRM c1(256, 512), c2(256, 512);
  gemm(a, Op::kNone, w, Op::kTranspose, c1, false);
  // Something else in between, to change the packing buffers' contents.
  MatRM other(7, 9);
  gemm(random_matrix(rng, 7, 3), Op::kNone, random_matrix(rng, 3, 9), Op::kNone, other, false);
  gemm(a, Op::kNone, w, Op::kTranspose, c2, false);
  EXPECT_EQ(std::memcmp(c1.data(), c2.data(), sizeof(float) * c1.size()), 0);
}


// A pre-packed B gives exactly gemm's bits (the same panels, summed in the same order), on
// strided blocks, for one and two compute threads, and after repacking another matrix.
TEST(PackedGemm, PrepackedBGivesGemmsBits) {
  Rng rng(10);
  const std::tuple<int, int, int> shapes[] = {{256, 512, 518}, {1, 512, 518}, {37, 45, 300}, {8, 9, 600}};
  for (auto [m, n, k] : shapes) {
    for (Op ob : {Op::kNone, Op::kTranspose}) {
      MatRM big_a = random_matrix(rng, m + 3, k + 5), big_b = random_matrix(rng, k + n + 2, k + n + 2);
      const auto a = big_a.block(1, 2, m, k);
      const auto b = ob == Op::kNone ? big_b.block(2, 1, k, n) : big_b.block(2, 1, n, k);
      MatRM expected = random_matrix(rng, m, n);
      const MatRM start = expected;
      gemm(a, Op::kNone, b, ob, expected, true);
      PackedB packed;
      packed.pack(random_matrix(rng, 20, 40), Op::kNone);  // a different, smaller matrix first
      packed.pack(b, ob);
      ASSERT_EQ(packed.k(), k);
      ASSERT_EQ(packed.n(), n);
      for (int threads : {1, 2}) {
        const ScopedComputeThreads scoped(threads);
        MatRM c = start;
        gemm_packed(a, Op::kNone, packed, c, true);
        EXPECT_EQ(std::memcmp(c.data(), expected.data(), sizeof(float) * c.size()), 0)
            << m << "x" << n << "x" << k << " threads " << threads;
      }
    }
  }
}

TEST(PackedGemm, PrepackedEmptyDepthGivesZerosOrKeepsC) {
  PackedB packed;
  packed.pack(MatRM(0, 7), Op::kNone);  // B is 0x7
  MatRM c = MatRM::Constant(3, 7, 2.0f);
  gemm_packed(MatRM(3, 0), Op::kNone, packed, c, true);
  EXPECT_TRUE((c.array() == 2.0f).all());
  gemm_packed(MatRM(3, 0), Op::kNone, packed, c, false);
  EXPECT_TRUE((c.array() == 0.0f).all());
}

TEST(PackedGemm, PrepackedShapeMismatchIsNamed) {
  Rng rng(11);
  PackedB packed;
  packed.pack(random_matrix(rng, 16, 40), Op::kTranspose);  // B is 40x16
  MatRM c(4, 16);
  EXPECT_EQ(testing::error_text([&] { gemm_packed(random_matrix(rng, 4, 39), Op::kNone, packed, c, false); }),
            "gemm_packed: op(a) is 4x39, B 40x16, c 4x16");
}

}  // namespace
}  // namespace dspbench::nn
