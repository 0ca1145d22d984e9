#include <gtest/gtest.h>

#include "core/rng.hpp"
#include "nn/gemm.hpp"

namespace dspbench::nn {
namespace {

MatRM random_matrix(Rng& rng, Eigen::Index rows, Eigen::Index cols) {
  MatRM m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.normal());
  return m;
}

TEST(Gemm, MatchesEigenProductForAllTranspositions) {
  Rng rng(1);
  for (auto [m, n, k] : {std::tuple{3, 4, 5}, std::tuple{256, 37, 518}, std::tuple{70, 300, 129}}) {
    for (Op oa : {Op::kNone, Op::kTranspose}) {
      for (Op ob : {Op::kNone, Op::kTranspose}) {
        const MatRM a = oa == Op::kNone ? random_matrix(rng, m, k) : random_matrix(rng, k, m);
        const MatRM b = ob == Op::kNone ? random_matrix(rng, k, n) : random_matrix(rng, n, k);
        const MatRM ea = oa == Op::kNone ? a : MatRM(a.transpose());
        const MatRM eb = ob == Op::kNone ? b : MatRM(b.transpose());
        const MatRM expected = ea * eb;
        MatRM c = random_matrix(rng, m, n);
        const MatRM c0 = c;
        gemm(a, oa, b, ob, c, false);
        const float tol = 1e-4f * static_cast<float>(k);
        EXPECT_LT((c - expected).cwiseAbs().maxCoeff(), tol);
        c = c0;
        gemm(a, oa, b, ob, c, true);
        EXPECT_LT((c - c0 - expected).cwiseAbs().maxCoeff(), tol);
      }
    }
  }
}

TEST(Gemm, WorksOnBlocksWithOuterStride) {
  Rng rng(2);
  MatRM big_a = random_matrix(rng, 20, 30), big_b = random_matrix(rng, 25, 40), big_c = MatRM::Zero(20, 50);
  gemm(big_a.leftCols(12), Op::kNone, big_b.block(3, 5, 12, 17), Op::kNone, big_c.middleCols(4, 17), false);
  const MatRM expected = big_a.leftCols(12) * big_b.block(3, 5, 12, 17);
  EXPECT_LT((big_c.middleCols(4, 17) - expected).cwiseAbs().maxCoeff(), 1e-4f);
  EXPECT_EQ(big_c.leftCols(4).cwiseAbs().maxCoeff(), 0.0f);
  EXPECT_EQ(big_c.rightCols(29).cwiseAbs().maxCoeff(), 0.0f);
}

}  // namespace
}  // namespace dspbench::nn
