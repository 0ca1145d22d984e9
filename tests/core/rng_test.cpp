#include "core/rng.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace dspbench {
namespace {

TEST(Rng, SameSeedGivesSameStream) {
  Rng a(42), b(42);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next_u64(), b.next_u64());
}

TEST(Rng, DifferentSeedsDiffer) {
  Rng a(1), b(2);
  int equal = 0;
  for (int i = 0; i < 100; ++i) equal += a.next_u64() == b.next_u64();
  EXPECT_EQ(equal, 0);
}

TEST(Rng, ChildrenAreIndependentAndDoNotAdvanceParent) {
  Rng parent(7);
  Rng copy = parent;
  Rng x = parent.child("demo"), y = parent.child("eval"), z = parent.child(uint64_t{3});
  EXPECT_NE(x.next_u64(), y.next_u64());
  EXPECT_NE(y.next_u64(), z.next_u64());
  EXPECT_EQ(parent.next_u64(), copy.next_u64());
}

TEST(Rng, UniformAndNormalMoments) {
  Rng rng(3);
  const int n = 200000;
  double su = 0, sn = 0, sn2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    const double z = rng.normal();
    sn += z;
    sn2 += z * z;
  }
  EXPECT_NEAR(su / n, 0.5, 0.005);
  EXPECT_NEAR(sn / n, 0.0, 0.01);
  EXPECT_NEAR(sn2 / n, 1.0, 0.01);
}

TEST(Rng, PoissonMeanAndBelowRange) {
  Rng rng(5);
  const int n = 200000;
  double sum = 0;
  for (int i = 0; i < n; ++i) sum += rng.poisson(0.2);
  EXPECT_NEAR(sum / n, 0.2, 0.005);
  std::set<uint64_t> seen;
  for (int i = 0; i < 1000; ++i) {
    const uint64_t k = rng.below(7);
    ASSERT_LT(k, 7u);
    seen.insert(k);
  }
  EXPECT_EQ(seen.size(), 7u);
}

TEST(Rng, DeriveSeedSeparatesTags) {
  EXPECT_NE(derive_seed(1, "demo.clean"), derive_seed(1, "eval"));
  EXPECT_NE(derive_seed(1, "eval"), derive_seed(2, "eval"));
  EXPECT_EQ(derive_seed(9, "x"), derive_seed(9, "x"));
}

}  // namespace
}  // namespace dspbench
