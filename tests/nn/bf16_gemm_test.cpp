// The bf16 GEMM (Precision::kBf16): against a double reference computed on the bf16-rounded
// inputs (exact where the sums are exact, within the fp32 accumulation bound otherwise), with
// round-to-nearest-even rounding, bit-identical reruns, parts, packed B and 1 and 2 threads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <tuple>

#include "core/rng.hpp"
#include "nn/compute_threads.hpp"
#include "nn/gemm.hpp"
#include "tests/error_text.hpp"

namespace dspbench::nn {
namespace {

#define SKIP_WITHOUT_BF16() \
  if (!bf16_available()) GTEST_SKIP() << "this build or CPU has no AVX-512 BF16"

MatRM random_matrix(Rng& rng, Eigen::Index rows, Eigen::Index cols) {
  MatRM m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.normal());
  return m;
}

// fp32 → bf16 → fp32 with round-to-nearest-even (finite, normal inputs).
float bf16_round(float x) {
  uint32_t u;
  std::memcpy(&u, &x, sizeof u);
  u += 0x7FFFu + ((u >> 16) & 1u);
  u &= 0xFFFF0000u;
  float r;
  std::memcpy(&r, &u, sizeof r);
  return r;
}

MatRM rounded(const MatRM& m) { return m.unaryExpr([](float x) { return bf16_round(x); }); }

Eigen::MatrixXd op_of(const MatRM& m, Op op) {
  const Eigen::MatrixXd d = m.cast<double>();
  return op == Op::kNone ? d : Eigen::MatrixXd(d.transpose());
}

// The exact product of the bf16-rounded operands (each product of two bf16 is exact in double,
// and so is a sum of a few thousand of them at these magnitudes, to far below fp32's ulp), and
// Σ|a||b| for the accumulation bound.
struct Reference {
  Eigen::MatrixXd value, magnitude;
};
Reference reference(const MatRM& a, Op oa, const MatRM& b, Op ob) {
  const Eigen::MatrixXd ea = op_of(rounded(a), oa), eb = op_of(rounded(b), ob);
  return {ea * eb, ea.cwiseAbs() * eb.cwiseAbs()};
}

// |c − exact| ≤ (k + 1)·u·Σ|a||b| (u = 2⁻²⁴): k rounded fp32 additions, one per product.
void expect_within_accumulation_bound(const MatRM& c, const Reference& r, Eigen::Index k, const char* what) {
  const double u = std::ldexp(1.0, -24);
  double worst = 0;
  for (Eigen::Index i = 0; i < c.rows(); ++i)
    for (Eigen::Index j = 0; j < c.cols(); ++j) {
      const double bound = static_cast<double>(k + 1) * u * r.magnitude(i, j) + 1e-30;
      worst = std::max(worst, std::abs(static_cast<double>(c(i, j)) - r.value(i, j)) / bound);
    }
  EXPECT_LE(worst, 1.0) << what << ": worst error / bound";
}

TEST(Bf16Gemm, RoundsToNearestEven) {
  SKIP_WITHOUT_BF16();
  // Ties between two bf16 neighbours go to the even one; others to the nearest.
  const float e = std::ldexp(1.0f, -8);  // half a bf16 ulp at 1
  const float inputs[] = {1 + e, 1 + 3 * e, -(1 + e), 1 + 1.5f * e, 1 + 0.5f * e, 3.14159265f, -1e-3f, 65504.0f};
  const float expected[] = {1, 1 + 4 * e, -1, 1 + 2 * e, 1, bf16_round(3.14159265f), bf16_round(-1e-3f), 65536.0f};
  EXPECT_EQ(bf16_round(1 + e), 1.0f);
  for (Eigen::Index n : {1, 40}) {  // n = 1: the narrow path (k ≥ 64 padded with zeros); 40: the panels
    for (int idx = 0; idx < 8; ++idx) {
      const Eigen::Index k = n == 1 ? 64 : 2;
      MatRM a = MatRM::Zero(1, k), w = MatRM::Zero(n, k), c(1, n);
      a(0, 0) = inputs[idx];
      w.col(0).setOnes();
      gemm(a, Op::kNone, w, Op::kTranspose, c, false, Precision::kBf16);
      for (Eigen::Index j = 0; j < n; ++j) EXPECT_EQ(c(0, j), expected[idx]) << "input " << inputs[idx] << " n " << n;
    }
  }
}

TEST(Bf16Gemm, ExactOnSmallIntegers) {
  SKIP_WITHOUT_BF16();
  // Integers in [−8, 8] are bf16 values and every partial sum is an exact fp32 integer.
  Rng rng(3);
  auto integers = [&](Eigen::Index rows, Eigen::Index cols) {
    MatRM m(rows, cols);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(std::floor(rng.uniform(-8, 9)));
    return m;
  };
  for (auto [m, n, k] : {std::tuple{9, 37, 77}, std::tuple{33, 5, 600}, std::tuple{20, 70, 1100}}) {
    for (Op oa : {Op::kNone, Op::kTranspose}) {
      for (Op ob : {Op::kNone, Op::kTranspose}) {
        const MatRM a = oa == Op::kNone ? integers(m, k) : integers(k, m);
        const MatRM b = ob == Op::kNone ? integers(k, n) : integers(n, k);
        MatRM c(m, n);
        gemm(a, oa, b, ob, c, false, Precision::kBf16);
        const Eigen::MatrixXd exact = op_of(a, oa) * op_of(b, ob);
        EXPECT_EQ((c.cast<double>() - exact).cwiseAbs().maxCoeff(), 0.0) << m << "x" << n << "x" << k;
      }
    }
  }
}

TEST(Bf16Gemm, MatchesRoundedInputReferenceOnOddShapes) {
  SKIP_WITHOUT_BF16();
  Rng rng(1);
  // Narrow (n ≤ 8, k ≥ 64), partial panels and row tiles, odd k, more than one k block.
  for (auto [m, n, k] : {std::tuple{3, 4, 5}, std::tuple{256, 5, 518}, std::tuple{70, 300, 129},
                         std::tuple{13, 33, 1031}, std::tuple{256, 512, 518}, std::tuple{1, 3, 64}}) {
    for (Op oa : {Op::kNone, Op::kTranspose}) {
      for (Op ob : {Op::kNone, Op::kTranspose}) {
        const MatRM a = oa == Op::kNone ? random_matrix(rng, m, k) : random_matrix(rng, k, m);
        const MatRM b = ob == Op::kNone ? random_matrix(rng, k, n) : random_matrix(rng, n, k);
        const Reference r = reference(a, oa, b, ob);
        MatRM c = random_matrix(rng, m, n);
        const MatRM c0 = c;
        gemm(a, oa, b, ob, c, false, Precision::kBf16);
        expect_within_accumulation_bound(c, r, k, "overwrite");
        c = c0;
        gemm(a, oa, b, ob, c, true, Precision::kBf16);
        // C's own value is one more addend.
        Reference rc{r.value + c0.cast<double>(), r.magnitude + c0.cast<double>().cwiseAbs()};
        expect_within_accumulation_bound(c, rc, k + 1, "accumulate");
      }
    }
  }
}

TEST(Bf16Gemm, OperandsAreReallyRounded) {
  SKIP_WITHOUT_BF16();
  // Against the unrounded product the bf16 result is off by about bf16's precision, far more
  // than fp32 accumulation could explain: the kernel did not quietly multiply in fp32.
  Rng rng(2);
  const MatRM a = random_matrix(rng, 64, 256), w = random_matrix(rng, 96, 256);
  MatRM c(64, 96), c32(64, 96);
  gemm(a, Op::kNone, w, Op::kTranspose, c, false, Precision::kBf16);
  gemm(a, Op::kNone, w, Op::kTranspose, c32, false);
  const double diff = (c - c32).cwiseAbs().maxCoeff();
  EXPECT_GT(diff, 1e-3);
  EXPECT_LT(diff, 1.0);
}

TEST(Bf16Gemm, RerunsPartsAndThreadsAreBitIdentical) {
  SKIP_WITHOUT_BF16();
  Rng rng(4);
  for (auto [m, n, k, oa, ob] : {std::tuple{256, 512, 518, Op::kNone, Op::kTranspose},
                                 std::tuple{512, 518, 256, Op::kTranspose, Op::kNone},
                                 std::tuple{256, 512, 512, Op::kNone, Op::kNone},
                                 std::tuple{256, 5, 518, Op::kNone, Op::kTranspose}}) {
    const MatRM a = oa == Op::kNone ? random_matrix(rng, m, k) : random_matrix(rng, k, m);
    const MatRM b = ob == Op::kNone ? random_matrix(rng, k, n) : random_matrix(rng, n, k);
    MatRM one(m, n), two(m, n), again(m, n), parts(m, n);
    {
      const ScopedComputeThreads t(1);
      gemm(a, oa, b, ob, one, false, Precision::kBf16);
      gemm(a, oa, b, ob, again, false, Precision::kBf16);
    }
    {
      const ScopedComputeThreads t(2);
      gemm(a, oa, b, ob, two, false, Precision::kBf16);
    }
    for (int part = 0; part < 3; ++part) gemm_part(a, oa, b, ob, parts, false, part, 3, Precision::kBf16);
    const auto bytes = static_cast<size_t>(m * n) * sizeof(float);
    EXPECT_EQ(std::memcmp(one.data(), again.data(), bytes), 0) << m << "x" << n << "x" << k << " rerun";
    EXPECT_EQ(std::memcmp(one.data(), two.data(), bytes), 0) << m << "x" << n << "x" << k << " 2 threads";
    EXPECT_EQ(std::memcmp(one.data(), parts.data(), bytes), 0) << m << "x" << n << "x" << k << " 3 parts";
  }
}

TEST(Bf16Gemm, PrepackedBGivesGemmsBits) {
  SKIP_WITHOUT_BF16();
  Rng rng(5);
  for (auto [m, n, k, ob] : {std::tuple{200, 512, 518, Op::kTranspose}, std::tuple{7, 45, 33, Op::kNone},
                             std::tuple{64, 128, 1100, Op::kTranspose}}) {
    const MatRM a = random_matrix(rng, m, k);
    const MatRM b = ob == Op::kNone ? random_matrix(rng, k, n) : random_matrix(rng, n, k);
    MatRM c = random_matrix(rng, m, n);
    MatRM packed_c = c;
    PackedB packed;
    packed.pack(b, ob, Precision::kBf16);
    EXPECT_EQ(packed.precision(), Precision::kBf16);
    for (int threads : {1, 2}) {
      const ScopedComputeThreads t(threads);
      MatRM expected = c, got = packed_c;
      gemm(a, Op::kNone, b, ob, expected, true, Precision::kBf16);
      gemm_packed(a, Op::kNone, packed, got, true);
      EXPECT_EQ(std::memcmp(expected.data(), got.data(), static_cast<size_t>(m * n) * sizeof(float)), 0)
          << m << "x" << n << "x" << k << " threads " << threads;
    }
  }
}

TEST(Precision, NamesAndRefusals) {
  EXPECT_EQ(parse_precision("fp32"), Precision::kFp32);
  EXPECT_EQ(parse_precision("bf16"), Precision::kBf16);
  EXPECT_STREQ(precision_name(Precision::kBf16), "bf16");
  EXPECT_EQ(testing::error_text([] { parse_precision("fp16"); }), "precision must be 'fp32' or 'bf16', got 'fp16'");
  EXPECT_EQ(precision_unavailable(Precision::kFp32, false), "");
  // Without the CPU feature bf16 is refused with a reason, never run as fp32.
  const std::string why = precision_unavailable(Precision::kBf16, false);
  EXPECT_NE(why.find("precision = \"bf16\" needs a "), std::string::npos) << why;
  EXPECT_NE(why.find("use precision = \"fp32\""), std::string::npos) << why;
  if (bf16_available()) {
    EXPECT_EQ(precision_unavailable(Precision::kBf16, true), "");
    EXPECT_EQ(testing::error_text([] { require_precision(Precision::kBf16); }), "(no error)");
  } else {
    EXPECT_EQ(testing::error_text([] { require_precision(Precision::kBf16); }),
              precision_unavailable(Precision::kBf16, false));
  }
}

}  // namespace
}  // namespace dspbench::nn
