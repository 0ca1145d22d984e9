#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/rng.hpp"
#include "diffusion/pearce_network.hpp"
#include "tests/nn/grad_check.hpp"

namespace dspbench::diffusion {
namespace {

MatRM random_matrix(Rng& rng, Eigen::Index rows, Eigen::Index cols, double scale = 1.0) {
  MatRM m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(scale * rng.normal());
  return m;
}

TEST(PearceNetwork, ParameterCountMatchesReferenceFormula) {
  for (auto [o, a, to] : {std::tuple{19, 5, 1}, std::tuple{10, 7, 2}}) {
    nn::ParameterStore store;
    PearceNetwork net(store, PearceConfig{o, a, to, 128, 512});
    const std::size_t mlp = a * a + 1666 * a + 65536 * (2 + to) + 546560;
    const std::size_t cond = 128 * o + 16640;
    EXPECT_EQ(store.num_parameters(), mlp + cond);
  }
}

TEST(PearceNetwork, PositionalEmbeddingMatchesReference) {
  nn::ParameterStore store;
  PearceNetwork net(store, PearceConfig{3, 2, 1, 128, 16});
  Rng rng(1);
  net.init(store, rng);
  PearceWorkspace ws;
  net.resize(ws, 1);
  MatRM obs = MatRM::Zero(1, 3), x = MatRM::Zero(1, 2);
  const float t = 0.5f;
  net.forward_condition(store, obs, ws, false);
  net.forward_denoiser(store, x, &t, ws, false);
  EXPECT_NEAR(ws.cat0(0, 128 + 0), 0.87758, 1e-5);
  EXPECT_NEAR(ws.cat0(0, 128 + 1), 0.90772, 1e-5);
  EXPECT_NEAR(ws.cat0(0, 128 + 64), 0.47943, 1e-5);
  EXPECT_NEAR(ws.cat0(0, 128 + 127), 5.774e-5, 1e-7);
}

// Σ R ⊙ out over the whole network, against central differences for every parameter.
void check_network_gradient(int obs_steps) {
  nn::ParameterStore store;
  const PearceConfig config{3, 2, obs_steps, 8, 16};
  PearceNetwork net(store, config);
  Rng rng(2 + obs_steps);
  net.init(store, rng);
  // Non-trivial GroupNorm affine parameters, so their gradients are exercised too.
  for (std::size_t i = 0; i < store.size(); ++i) store.values()[i] += static_cast<float>(0.1 * rng.normal());
  const int b = 5;
  PearceWorkspace ws;
  net.resize(ws, b);
  MatRM obs = random_matrix(rng, b, 3 * obs_steps), x = random_matrix(rng, b, 2), r = random_matrix(rng, b, 2);
  std::vector<float> t(b);
  for (float& v : t) v = static_cast<float>(rng.uniform(1e-3, 1.0));

  net.forward_condition(store, obs, ws, true);
  net.forward_denoiser(store, x, t.data(), ws, true);
  net.backward(store, obs, x, r, ws);
  const std::vector<float> analytic(store.grads(), store.grads() + store.size());

  auto loss = [&] {
    net.forward_condition(store, obs, ws, false);
    net.forward_denoiser(store, x, t.data(), ws, false);
    return (ws.out.cast<double>().array() * r.cast<double>().array()).sum();
  };
  const auto res = dspbench::testing::check_gradient(store.values(), analytic.data(), static_cast<long>(store.size()),
                                                     loss, 1e-3, 2e-3, 2e-2, 4e-4);
  EXPECT_GT(res.checked, 1000);
  EXPECT_EQ(res.failures, 0) << res.first_failure << " (" << res.failures << " of " << res.checked << ")";

  // The same check must flag a gradient that is uniformly 5% off.
  std::vector<float> wrong = analytic;
  for (std::size_t i = 0; i < wrong.size(); ++i) wrong[i] *= 1.05f;
  const auto bad = dspbench::testing::check_gradient(store.values(), wrong.data(), static_cast<long>(store.size()), loss,
                                                     2e-3, 2e-3, 2e-2);
  EXPECT_GT(bad.failures, bad.checked / 10);
}

TEST(PearceNetwork, SharedTimeFastPathMatchesGenericForward) {
  for (int to : {1, 2}) {
    nn::ParameterStore store;
    PearceNetwork net(store, PearceConfig{4, 3, to, 32, 64});
    Rng rng(30 + to);
    net.init(store, rng);
    const int b = 7;
    PearceWorkspace generic, fast;
    net.resize(generic, b);
    net.resize(fast, b);
    const MatRM obs = random_matrix(rng, b, 4 * to);
    net.forward_condition(store, obs, generic, false);
    net.forward_condition(store, obs, fast, false);
    net.prepare_shared_condition(store, fast);
    for (float t : {0.001f, 0.4f, 0.9946f}) {
      const MatRM x = random_matrix(rng, b, 3);
      const std::vector<float> tv(b, t);
      net.forward_denoiser(store, x, tv.data(), generic, false);
      net.forward_denoiser_shared_time(store, x, t, fast);
      EXPECT_LT((generic.out - fast.out).cwiseAbs().maxCoeff(), 1e-5f * (1.0f + generic.out.cwiseAbs().maxCoeff()));
    }
  }
}

TEST(PearceNetwork, BackwardMatchesFiniteDifferences) { check_network_gradient(1); }
TEST(PearceNetwork, BackwardMatchesFiniteDifferencesWithHistory) { check_network_gradient(2); }

}  // namespace
}  // namespace dspbench::diffusion
