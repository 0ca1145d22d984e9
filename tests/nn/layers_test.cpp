#include <gtest/gtest.h>
#include <unsupported/Eigen/SpecialFunctions>

#include <cmath>
#include <vector>

#include "core/rng.hpp"
#include "nn/layers.hpp"
#include "nn/mlp.hpp"
#include "tests/nn/grad_check.hpp"

namespace dspbench::nn {
namespace {

using testing::check_gradient;

MatRM random_matrix(Rng& rng, Eigen::Index rows, Eigen::Index cols, double scale = 1.0) {
  MatRM m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(scale * rng.normal());
  return m;
}

// Σ R ⊙ y in double: its gradient w.r.t. y is exactly R.
double project(const MatRM& y, const MatRM& r) {
  return (y.cast<double>().array() * r.cast<double>().array()).sum();
}

TEST(Linear, InitIsPyTorchUniform) {
  ParameterStore store;
  Linear lin(store, 25, 40);
  Rng rng(1);
  lin.init(store, rng);
  const auto w = store.value(lin.weight());
  EXPECT_LE(w.cwiseAbs().maxCoeff(), 0.2f);
  EXPECT_GT(w.cwiseAbs().maxCoeff(), 0.19f);
  EXPECT_NEAR(w.mean(), 0.0f, 0.01f);
  EXPECT_LE(store.value(lin.bias()).cwiseAbs().maxCoeff(), 0.2f);
  EXPECT_EQ(store.num_parameters(), 25u * 40u + 40u);
}

TEST(Linear, ForwardMatchesDefinition) {
  ParameterStore store;
  Linear lin(store, 3, 2);
  Rng rng(2);
  lin.init(store, rng);
  MatRM x = random_matrix(rng, 4, 3), y(4, 2);
  lin.forward(store, x, y);
  const MatRM expected = (x * store.value(lin.weight()).transpose()).rowwise() + store.value(lin.bias()).row(0);
  EXPECT_LT((y - expected).cwiseAbs().maxCoeff(), 1e-6f);
}

TEST(Linear, BackwardMatchesFiniteDifferences) {
  ParameterStore store;
  Linear lin(store, 7, 5);
  Rng rng(3);
  lin.init(store, rng);
  MatRM x = random_matrix(rng, 6, 7), y(6, 5), r = random_matrix(rng, 6, 5), dx(6, 7);
  auto loss = [&] {
    lin.forward(store, x, y);
    return project(y, r);
  };
  lin.backward_params(store, x, r);
  lin.backward_input(store, r, dx);
  const auto pr = check_gradient(store.values(), store.grads(), static_cast<long>(store.size()), loss, 1e-2, 1e-3, 1e-3);
  EXPECT_EQ(pr.failures, 0) << pr.first_failure;
  const auto xr = check_gradient(x.data(), dx.data(), x.size(), loss, 1e-2, 1e-3, 1e-3);
  EXPECT_EQ(xr.failures, 0) << xr.first_failure;
  // Only the leading input columns.
  MatRM dx_prefix(6, 3);
  lin.backward_input(store, r, dx_prefix);
  EXPECT_LT((dx_prefix - dx.leftCols(3)).cwiseAbs().maxCoeff(), 1e-6f);
}

TEST(GroupNorm1d, ForwardNormalisesEachGroup) {
  ParameterStore store;
  GroupNorm1d gn(store, 16, 4);
  gn.init(store);
  Rng rng(4);
  MatRM x = random_matrix(rng, 3, 16, 3.0), x_hat(3, 16), rstd(3, 4), y(3, 16);
  x.array() += 2.0f;
  gn.forward(store, x, x_hat, rstd, y);
  for (int r = 0; r < 3; ++r) {
    for (int g = 0; g < 4; ++g) {
      const Eigen::ArrayXf seg = y.row(r).segment(4 * g, 4).transpose().array();
      EXPECT_NEAR(seg.mean(), 0.0f, 1e-5f);
      // biased variance of the output is var/(var+eps) ≈ 1
      EXPECT_NEAR((seg - seg.mean()).square().mean(), 1.0f, 1e-4f);
    }
  }
}

TEST(GroupNorm1d, BackwardMatchesFiniteDifferences) {
  ParameterStore store;
  GroupNorm1d gn(store, 12, 3);
  Rng rng(5);
  // Non-trivial affine parameters, so γ enters the input gradient.
  for (std::size_t i = 0; i < store.size(); ++i) store.values()[i] = static_cast<float>(rng.uniform(0.5, 1.5));
  MatRM x = random_matrix(rng, 5, 12), x_hat(5, 12), rstd(5, 3), y(5, 12), r = random_matrix(rng, 5, 12);
  MatRM dx(5, 12);
  auto loss = [&] {
    gn.forward(store, x, x_hat, rstd, y);
    return project(y, r);
  };
  loss();
  gn.backward(store, x_hat, rstd, r, dx);
  const auto pr = check_gradient(store.values(), store.grads(), static_cast<long>(store.size()), loss, 1e-2, 2e-3, 5e-3);
  EXPECT_EQ(pr.failures, 0) << pr.first_failure;
  const auto xr = check_gradient(x.data(), dx.data(), x.size(), loss, 1e-2, 2e-3, 5e-3);
  EXPECT_EQ(xr.failures, 0) << xr.first_failure;
  EXPECT_GT(dx.cwiseAbs().maxCoeff(), 0.1f);  // a meaningful (non-vanishing) check
}

// The fused GroupNorm + GELU gives the bits of the two layers one after the other, in
// training (x_hat, rstd, gelu' too) and evaluation, for a fused group size (64) and one
// the fused path does not take (12).
TEST(GroupNorm1d, ForwardGeluHasTheBitsOfNormThenGelu) {
  for (auto [features, groups] : {std::pair{512, 8}, std::pair{36, 3}}) {
    ParameterStore store;
    GroupNorm1d gn(store, features, groups);
    Rng rng(12);
    for (std::size_t i = 0; i < store.size(); ++i) store.values()[i] = static_cast<float>(rng.uniform(0.5, 1.5));
    const int rows = 37;
    MatRM x = random_matrix(rng, rows, features, 2.0);
    MatRM x_hat(rows, features), rstd(rows, groups), gn_out(rows, features), y(rows, features), d(rows, features);
    gn.forward(store, x, x_hat, rstd, gn_out);
    activation_forward_train(Activation::kGELU, gn_out, y, d);
    MatRM x_hat2 = MatRM::Zero(rows, features), rstd2 = MatRM::Zero(rows, groups), scratch(rows, features);
    MatRM y2 = MatRM::Zero(rows, features), d2 = MatRM::Zero(rows, features);
    RefRM d2_ref(d2);
    gn.forward_gelu(store, x, x_hat2, rstd2, scratch, y2, &d2_ref);
    EXPECT_TRUE(x_hat2 == x_hat) << features;
    EXPECT_TRUE(rstd2 == rstd) << features;
    EXPECT_TRUE(y2 == y) << features;
    EXPECT_TRUE(d2 == d) << features;
    MatRM y_eval(rows, features), y_eval2 = MatRM::Zero(rows, features);
    activation_forward(Activation::kGELU, gn_out, y_eval);
    gn.forward_gelu(store, x, x_hat2, rstd2, scratch, y_eval2, nullptr);
    EXPECT_TRUE(y_eval2 == y_eval) << features;
  }
}

TEST(GroupNorm1d, BackwardInPlace) {
  ParameterStore store;
  GroupNorm1d gn(store, 8, 2);
  gn.init(store);
  Rng rng(6);
  MatRM x = random_matrix(rng, 3, 8), x_hat(3, 8), rstd(3, 2), y(3, 8), r = random_matrix(rng, 3, 8), dx(3, 8);
  gn.forward(store, x, x_hat, rstd, y);
  gn.backward(store, x_hat, rstd, r, dx);
  MatRM inplace = r;
  gn.backward(store, x_hat, rstd, inplace, inplace);
  EXPECT_EQ((inplace - dx).cwiseAbs().maxCoeff(), 0.0f);
}

TEST(Activations, GeluIsExactErfGelu) {
  MatRM x(1, 81), y(1, 81), d(1, 81);
  for (int i = 0; i < 81; ++i) x(0, i) = -8.0f + 0.2f * i;
  activation_forward(Activation::kGELU, x, y);
  for (int i = 0; i < 81; ++i) {
    const double xv = x(0, i);
    const double expected = 0.5 * xv * (1.0 + std::erf(xv / std::sqrt(2.0)));
    EXPECT_NEAR(y(0, i), expected, 1e-6 * std::max(1.0, std::abs(expected))) << "x=" << xv;
  }
  MatRM y2(1, 81);
  activation_forward_train(Activation::kGELU, x, y2, d);
  EXPECT_EQ((y2 - y).cwiseAbs().maxCoeff(), 0.0f);
}

TEST(Activations, DerivativesMatchFiniteDifferences) {
  Rng rng(7);
  for (Activation a : {Activation::kReLU, Activation::kLeakyReLU, Activation::kGELU, Activation::kTanh,
                       Activation::kIdentity}) {
    MatRM x = random_matrix(rng, 4, 9, 2.0);
    // Keep away from the kink of (leaky) ReLU, where a difference quotient is meaningless.
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      if (std::abs(x.data()[i]) < 0.05f) x.data()[i] = 0.3f;
    }
    MatRM y(4, 9), d(4, 9), r = random_matrix(rng, 4, 9), dx(4, 9);
    activation_forward_train(a, x, y, d);
    activation_backward(d, r, dx);
    auto loss = [&] {
      activation_forward(a, x, y);
      return project(y, r);
    };
    const auto res = check_gradient(x.data(), dx.data(), x.size(), loss, 1e-3, 2e-3, 2e-3);
    EXPECT_EQ(res.failures, 0) << "activation " << static_cast<int>(a) << ": " << res.first_failure;
  }
  MatRM x(1, 2);
  x << -2.0f, 3.0f;
  MatRM y(1, 2);
  activation_forward(Activation::kLeakyReLU, x, y);
  EXPECT_FLOAT_EQ(y(0, 0), -0.02f);
  EXPECT_FLOAT_EQ(y(0, 1), 3.0f);
}

TEST(Mlp, WholeNetworkBackwardMatchesFiniteDifferences) {
  ParameterStore store;
  Mlp mlp(store, {4, 10, 9, 3}, Activation::kGELU, Activation::kTanh);
  Rng rng(8);
  mlp.init(store, rng);
  mlp.resize(6);
  MatRM x = random_matrix(rng, 6, 4), r = random_matrix(rng, 6, 3), dx(6, 4);
  mlp.forward(store, x, true);
  mlp.backward(store, x, r, dx);
  auto loss = [&] { return project(mlp.forward(store, x, false), r); };
  const auto pr = check_gradient(store.values(), store.grads(), static_cast<long>(store.size()), loss, 1e-2, 1e-3, 5e-3);
  EXPECT_GT(pr.checked, 200);
  EXPECT_EQ(pr.failures, 0) << pr.first_failure;
  const auto xr = check_gradient(x.data(), dx.data(), x.size(), loss, 1e-2, 1e-3, 5e-3);
  EXPECT_EQ(xr.failures, 0) << xr.first_failure;
}

TEST(GradCheck, CatchesASlightlyWrongGradient) {
  ParameterStore store;
  Mlp mlp(store, {4, 10, 3}, Activation::kLeakyReLU, Activation::kIdentity);
  Rng rng(9);
  mlp.init(store, rng);
  mlp.resize(5);
  MatRM x = random_matrix(rng, 5, 4), r = random_matrix(rng, 5, 3);
  mlp.forward(store, x, true);
  mlp.backward(store, x, r);
  auto loss = [&] { return project(mlp.forward(store, x, false), r); };
  // A gradient that is 5% too large (e.g. a forgotten scale) in every entry must be flagged.
  std::vector<float> wrong(store.grads(), store.grads() + store.size());
  for (float& g : wrong) g *= 1.05f;
  const auto res = check_gradient(store.values(), wrong.data(), static_cast<long>(store.size()), loss, 1e-2, 1e-3, 5e-3);
  EXPECT_GT(res.failures, res.checked / 4);
}

}  // namespace
}  // namespace dspbench::nn
