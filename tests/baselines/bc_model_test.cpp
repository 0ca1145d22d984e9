#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "baselines/bc_model.hpp"

namespace dspbench::baselines {
namespace {

MatRM uniform_matrix(Rng& rng, Eigen::Index rows, Eigen::Index cols) {
  MatRM m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.uniform(-1.0, 1.0));
  return m;
}

MatRM target_actions(const MatRM& obs) {
  MatRM act(obs.rows(), 2);
  for (Eigen::Index i = 0; i < obs.rows(); ++i) {
    act(i, 0) = 0.8f * std::sin(2.0f * obs(i, 0));
    act(i, 1) = 0.5f * obs(i, 1) - 0.4f * obs(i, 2);
  }
  return act;
}

TEST(BcModel, DefaultsAndOptionPairs) {
  const BcOptions o;
  EXPECT_FLOAT_EQ(o.lr, 1e-3f);
  EXPECT_FLOAT_EQ(o.weight_decay, 1e-5f);
  EXPECT_EQ(o.hidden_dim, 512);
  EXPECT_EQ(o.hidden_layers, 3);
  const auto pairs = option_pairs(o);
  std::map<std::string, std::string> m(pairs.begin(), pairs.end());
  EXPECT_EQ(m.at("lr"), "0.00100000005");
  EXPECT_EQ(m.count("weight_decay"), 1u);
}

TEST(BcModel, ParameterCountOfPaperSize) {
  BcOptions o;
  o.obs_dim = 19;
  o.act_dim = 5;
  Rng init(1);
  BcModel model(o, 8, init);
  EXPECT_EQ(model.parameters().num_parameters(), 20u * 512 + 2 * 513 * 512 + 513 * 5);
}

TEST(BcModel, LossFallsOnSyntheticFit) {
  BcOptions o;
  o.obs_dim = 3;
  o.act_dim = 2;
  o.hidden_dim = 64;
  Rng init(2), rng(3), data(4);
  BcModel model(o, 64, init);
  double first = 0.0, last = 0.0;
  const int steps = 600;
  for (int s = 0; s < steps; ++s) {
    const MatRM obs = uniform_matrix(data, 64, 3);
    const float loss = model.train_step(obs, target_actions(obs), rng);
    if (s < 10) first += loss / 10.0;
    if (s >= steps - 50) last += loss / 50.0;
  }
  EXPECT_LT(last, 0.1 * first) << first << " -> " << last;
  EXPECT_EQ(model.step_count(), steps);

  const MatRM obs = uniform_matrix(data, 100, 3);
  MatRM pred;
  model.predict(obs, pred);
  ASSERT_EQ(pred.rows(), 100);
  EXPECT_LE(pred.cwiseAbs().maxCoeff(), 1.0f);
  EXPECT_LT((pred - target_actions(obs)).cwiseAbs().mean(), 0.08);
}

}  // namespace
}  // namespace dspbench::baselines
