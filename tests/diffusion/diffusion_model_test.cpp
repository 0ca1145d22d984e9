#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <vector>

#include "core/rng.hpp"
#include "diffusion/diffusion_model.hpp"
#include "tests/nn/grad_check.hpp"

namespace dspbench::diffusion {
namespace {

MatRM uniform_matrix(Rng& rng, Eigen::Index rows, Eigen::Index cols) {
  MatRM m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.uniform(-1.0, 1.0));
  return m;
}

MatRM normal_matrix(Rng& rng, Eigen::Index rows, Eigen::Index cols) {
  MatRM m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.normal());
  return m;
}

DiffusionOptions tiny_options() {
  DiffusionOptions o;
  o.obs_dim = 3;
  o.act_dim = 2;
  o.emb_dim = 16;
  o.hidden_dim = 32;
  return o;
}

// A smooth deterministic target: the policy should reproduce it.
MatRM target_actions(const MatRM& obs) {
  MatRM act(obs.rows(), 2);
  for (Eigen::Index i = 0; i < obs.rows(); ++i) {
    act(i, 0) = 0.8f * std::sin(2.0f * obs(i, 0));
    act(i, 1) = 0.5f * obs(i, 1) - 0.4f * obs(i, 2);
  }
  return act;
}

TEST(DiffusionModel, OptionPairsListEveryOption) {
  const auto pairs = option_pairs(tiny_options());
  std::map<std::string, std::string> m(pairs.begin(), pairs.end());
  EXPECT_EQ(m.size(), pairs.size());
  EXPECT_EQ(m.at("schedule"), "cosine");
  EXPECT_EQ(m.at("sample_steps"), "5");
  EXPECT_EQ(m.at("ema_rate"), "0.995000005");
  EXPECT_EQ(m.at("predict_noise"), "true");
  for (const char* key : {"obs_dim", "act_dim", "obs_steps", "emb_dim", "hidden_dim", "lr", "weight_decay", "beta1",
                          "beta2", "adam_eps", "temperature", "clip_actions", "guidance_weight"}) {
    EXPECT_EQ(m.count(key), 1u) << key;
  }
}

TEST(DiffusionModel, EmaStartsEqualAndRejectsGuidance) {
  Rng init(1);
  DiffusionModel model(tiny_options(), 4, init);
  EXPECT_EQ(std::memcmp(model.parameters().values(), model.ema_parameters().values(),
                        model.parameters().size() * sizeof(float)),
            0);
  DiffusionOptions cfg = tiny_options();
  cfg.guidance_weight = 1.2f;
  Rng init2(1);
  EXPECT_THROW(DiffusionModel(cfg, 4, init2), std::exception);
}

TEST(DiffusionModel, LossGradientMatchesFiniteDifferences) {
  for (bool predict_noise : {true, false}) {
    DiffusionOptions cfg = tiny_options();
    cfg.hidden_dim = 16;
    cfg.emb_dim = 8;
    cfg.predict_noise = predict_noise;
    Rng init(2);
    DiffusionModel model(cfg, 4, init);
    Rng rng(3);
    const MatRM obs = uniform_matrix(rng, 4, 3), act = uniform_matrix(rng, 4, 2), eps = normal_matrix(rng, 4, 2);
    const std::vector<float> t{0.01f, 0.3f, 0.6f, 0.95f};
    const std::vector<float> w{1.0f, 0.0f, 2.0f, 1.0f};
    model.compute_gradients(obs, act, t.data(), eps, w.data());
    nn::ParameterStore& p = model.parameters();
    const std::vector<float> analytic(p.grads(), p.grads() + p.size());
    auto loss = [&] { return static_cast<double>(model.compute_gradients(obs, act, t.data(), eps, w.data())); };
    const auto res = dspbench::testing::check_gradient(p.values(), analytic.data(), static_cast<long>(p.size()), loss,
                                                       1e-3, 2e-3, 3e-2, 4e-4);
    EXPECT_EQ(res.failures, 0) << "predict_noise=" << predict_noise << ": " << res.first_failure;
  }
}

TEST(DiffusionModel, ZeroWeightSamplesDoNotAffectGradients) {
  const DiffusionOptions cfg = tiny_options();
  Rng init_a(4), init_b(4);
  DiffusionModel small(cfg, 4, init_a);
  DiffusionModel big(cfg, 8, init_b);
  Rng rng(5);
  const MatRM obs = uniform_matrix(rng, 8, 3), act = uniform_matrix(rng, 8, 2), eps = normal_matrix(rng, 8, 2);
  std::vector<float> t(8);
  for (float& v : t) v = static_cast<float>(rng.uniform(1e-3, 0.99));
  MatRM big_obs = obs, big_act = act;
  big_obs.bottomRows(4).array() *= 50.0f;  // dropped rows carry wild (finite) values
  big_act.bottomRows(4).array() += 7.0f;
  // Filled by a loop on purpose: GCC 12.2 with -march=native (AVX-512) miscompiles a
  // braced constant like {1,1,1,1,0,0,0,0} (upper half zero) into all ones.
  std::vector<float> w(8, 0.0f);
  for (int i = 0; i < 4; ++i) w[i] = 1.0f;
  const float loss_small = small.compute_gradients(obs.topRows(4), act.topRows(4), t.data(), eps.topRows(4), nullptr);
  const float loss_big = big.compute_gradients(big_obs, big_act, t.data(), eps, w.data());
  EXPECT_NEAR(loss_small, loss_big, 1e-6f * std::abs(loss_small));
  const auto& gs = small.parameters();
  const auto& gb = big.parameters();
  ASSERT_EQ(gs.size(), gb.size());
  double max_diff = 0.0, max_abs = 0.0;
  for (std::size_t i = 0; i < gs.size(); ++i) {
    max_diff = std::max(max_diff, static_cast<double>(std::abs(gs.grads()[i] - gb.grads()[i])));
    max_abs = std::max(max_abs, static_cast<double>(std::abs(gs.grads()[i])));
  }
  EXPECT_GT(max_abs, 1e-3);
  EXPECT_LT(max_diff, 1e-5 * max_abs);

  // All weights zero: no update at all.
  Rng step_rng(6);
  const std::vector<float> none(8, 0.0f);
  const std::vector<float> before(gb.values(), gb.values() + gb.size());
  EXPECT_EQ(big.train_step(big_obs, big_act, none.data(), step_rng), 0.0f);
  EXPECT_EQ(big.step_count(), 0);
  EXPECT_EQ(std::memcmp(before.data(), gb.values(), before.size() * sizeof(float)), 0);
}

TEST(DiffusionModel, SameSeedGivesBitIdenticalWeights) {
  const DiffusionOptions cfg = tiny_options();
  std::vector<std::vector<float>> weights;
  for (int run = 0; run < 2; ++run) {
    Rng init(7), rng(8), data(9);
    DiffusionModel model(cfg, 16, init);
    for (int s = 0; s < 5; ++s) {
      const MatRM obs = uniform_matrix(data, 16, 3);
      model.train_step(obs, target_actions(obs), nullptr, rng);
    }
    EXPECT_EQ(model.step_count(), 5);
    weights.emplace_back(model.ema_parameters().values(), model.ema_parameters().values() + model.parameters().size());
    weights.emplace_back(model.parameters().values(), model.parameters().values() + model.parameters().size());
  }
  EXPECT_EQ(weights[0], weights[2]);
  EXPECT_EQ(weights[1], weights[3]);
  EXPECT_NE(weights[0], weights[1]);  // EMA lags the weights
}

TEST(DiffusionModel, FitsADeterministicPolicy) {
  DiffusionOptions cfg = tiny_options();
  cfg.hidden_dim = 64;
  cfg.emb_dim = 32;
  cfg.lr = 2e-3f;
  cfg.ema_rate = 0.99f;
  const int batch = 128;
  Rng init(10), rng(11), data(12);
  DiffusionModel model(cfg, batch, init);
  double first = 0.0, last = 0.0;
  const int steps = 1500;
  for (int s = 0; s < steps; ++s) {
    const MatRM obs = uniform_matrix(data, batch, 3);
    const float loss = model.train_step(obs, target_actions(obs), nullptr, rng);
    if (s < 20) first += loss / 20.0;
    if (s >= steps - 100) last += loss / 100.0;
  }
  EXPECT_FALSE(model.non_finite());
  EXPECT_LT(last, 0.5 * first) << "first " << first << " last " << last;

  const MatRM obs = uniform_matrix(data, 200, 3);
  const MatRM target = target_actions(obs);
  MatRM sampled;
  Rng sample_rng(13);
  model.sample(obs, sampled, sample_rng);
  ASSERT_EQ(sampled.rows(), 200);
  ASSERT_EQ(sampled.cols(), 2);
  EXPECT_LE(sampled.cwiseAbs().maxCoeff(), 1.0f);
  const double err = (sampled - target).cwiseAbs().mean();
  const double baseline = target.cwiseAbs().mean();  // error of always answering 0
  std::printf("fit: loss %.4f -> %.4f, sample MAE %.4f (zero-policy %.4f)\n", first, last, err, baseline);
  EXPECT_LT(err, 0.3 * baseline);

  // Other batch sizes, raw weights.
  MatRM one;
  model.sample(obs.topRows(1), one, sample_rng, false);
  EXPECT_EQ(one.rows(), 1);
  EXPECT_LT((one - target.topRows(1)).cwiseAbs().maxCoeff(), 0.5f);

  // The deterministic sampler (DDIM, η = 0, from x_T = 0): one action per observation, the same
  // at every call and for any batch it is part of, and as close to the target as a DDPM sample.
  MatRM det, again, first_row;
  model.sample_deterministic(obs, det);
  model.sample_deterministic(obs, again);
  model.sample_deterministic(obs.topRows(1), first_row);
  EXPECT_EQ(det, again);
  EXPECT_EQ(first_row.row(0), det.row(0));
  EXPECT_LE(det.cwiseAbs().maxCoeff(), 1.0f);
  const double det_err = (det - target).cwiseAbs().mean();
  std::printf("fit: deterministic sample MAE %.4f\n", det_err);
  EXPECT_LT(det_err, 0.3 * baseline);
  EXPECT_NE(det, sampled);
}

TEST(DiffusionModel, SamplingUsesEmaWeightsAndSupportsAllModes) {
  for (const char* schedule : {"cosine", "linear"}) {
    for (bool predict_noise : {true, false}) {
      DiffusionOptions cfg = tiny_options();
      cfg.schedule = schedule;
      cfg.predict_noise = predict_noise;
      Rng init(30), rng(31), data(32);
      DiffusionModel model(cfg, 16, init);
      const MatRM obs = uniform_matrix(data, 9, 3);
      MatRM ema_out, raw_out;
      Rng r1(33), r2(33);
      model.sample(obs, ema_out, r1, true);
      model.sample(obs, raw_out, r2, false);
      EXPECT_EQ(ema_out, raw_out);  // the EMA copy starts equal to the weights
      for (int s = 0; s < 3; ++s) {
        const MatRM batch_obs = uniform_matrix(data, 16, 3);
        model.train_step(batch_obs, target_actions(batch_obs), nullptr, rng);
      }
      Rng r3(33), r4(33);
      model.sample(obs, ema_out, r3, true);
      model.sample(obs, raw_out, r4, false);
      EXPECT_NE(ema_out, raw_out);
      EXPECT_TRUE(ema_out.allFinite());
      EXPECT_LE(ema_out.cwiseAbs().maxCoeff(), 1.0f);
      EXPECT_LE(raw_out.cwiseAbs().maxCoeff(), 1.0f);
    }
  }
}

TEST(DiffusionModel, FlagsNonFiniteTraining) {
  Rng init(40), rng(41), data(42);
  DiffusionModel model(tiny_options(), 8, init);
  MatRM obs = uniform_matrix(data, 8, 3);
  model.train_step(obs, target_actions(obs), nullptr, rng);
  EXPECT_FALSE(model.non_finite());
  obs(2, 1) = std::numeric_limits<float>::quiet_NaN();
  const float loss = model.train_step(obs, target_actions(obs), nullptr, rng);
  EXPECT_FALSE(std::isfinite(loss));
  EXPECT_TRUE(model.non_finite());
}

TEST(DiffusionModel, PaperSizeTimings) {
  DiffusionOptions cfg;
  cfg.obs_dim = 19;
  cfg.act_dim = 5;
  const int batch = 256;
  Rng init(20), rng(21), data(22);
  DiffusionModel model(cfg, batch, init);
  const MatRM obs = uniform_matrix(data, batch, 19), act = uniform_matrix(data, batch, 5);
  MatRM out;
  model.train_step(obs, act, nullptr, rng);  // warm-up (first-touch allocations)
  model.sample(obs, out, rng);
  using clock = std::chrono::steady_clock;
  // Best of several single calls: on a shared machine the minimum is the stable statistic.
  double train_ms = 1e30, sample_ms = 1e30;
  for (int i = 0; i < 15; ++i) {
    const auto t0 = clock::now();
    model.train_step(obs, act, nullptr, rng);
    const auto t1 = clock::now();
    model.sample(obs, out, rng);
    const auto t2 = clock::now();
    train_ms = std::min(train_ms, std::chrono::duration<double, std::milli>(t1 - t0).count());
    sample_ms = std::min(sample_ms, std::chrono::duration<double, std::milli>(t2 - t1).count());
  }
  std::printf("B=256 O=19 A=5 (best of 15): train step %.2f ms, 5-step sample %.2f ms\n", train_ms, sample_ms);
  RecordProperty("train_step_ms", std::to_string(train_ms));
  RecordProperty("sample_ms", std::to_string(sample_ms));
  EXPECT_FALSE(model.non_finite());
}

}  // namespace
}  // namespace dspbench::diffusion
