#include "diffusion/pearce_network.hpp"

#include <algorithm>
#include <cmath>
#include <array>
#include <new>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "nn/gemm.hpp"

namespace dspbench::diffusion {

using nn::Activation;
using nn::ConstRefRM;
using nn::RefRM;

namespace {
// The reference divides residual branches by the literal 1.414, not sqrt(2).
constexpr float kResidualScale = 1.0f / 1.414f;

ConstRefRM as_frames(const ConstRefRM& m, Eigen::Index frames_per_row, Eigen::Index frame_width) {
  DSP_DEMAND(m.outerStride() == m.cols(), "observation rows must be contiguous");
  return nn::ConstMapRM(m.data(), m.rows() * frames_per_row, frame_width);
}
}  // namespace

PearceNetwork::PearceNetwork(nn::ParameterStore& store, const PearceConfig& config) : config_(config) {
  DSP_DEMAND(config.obs_dim > 0 && config.act_dim > 0 && config.obs_steps > 0,
             "PearceNetwork needs positive obs_dim, act_dim and obs_steps");
  DSP_DEMAND(config.emb_dim > 0 && config.emb_dim % 2 == 0, "emb_dim must be even, got " << config.emb_dim);
  DSP_DEMAND(config.hidden_dim >= 4 && config.hidden_dim % 4 == 0,
             "hidden_dim must be a positive multiple of 4, got " << config.hidden_dim);
  const int e = config.emb_dim, h = config.hidden_dim, a = config.act_dim;
  // Order of registration = PyTorch module order (condition net is a separate module; its
  // order only matters for initialisation draws, which init() fixes explicitly).
  const nn::Precision p = config.precision;
  act_in_ = nn::Linear(store, a, e, p);
  act_out_ = nn::Linear(store, e, e, p);
  // GroupNorm1d(min_channels_per_group=4): min(8, H/4) groups.
  const int groups = std::min(8, h / 4);
  DSP_DEMAND(h % groups == 0, "hidden_dim " << h << " does not split into " << groups << " groups");
  fc_[0] = FcBlock{nn::Linear(store, e * (2 + config.obs_steps), h, p), nn::GroupNorm1d(store, h, groups)};
  fc_[1] = FcBlock{nn::Linear(store, h + a + 1, h, p), nn::GroupNorm1d(store, h, groups)};
  fc_[2] = FcBlock{nn::Linear(store, h + a + 1, h, p), nn::GroupNorm1d(store, h, groups)};
  head_ = nn::Linear(store, h + a + 1, a, p);
  obs_in_ = nn::Linear(store, config.obs_dim, e, p);
  obs_out_ = nn::Linear(store, e, e, p);

  const int half = e / 2;
  frequencies_.resize(half);
  for (int k = 0; k < half; ++k) {
    frequencies_[k] = static_cast<float>(std::pow(1.0 / 10000.0, static_cast<double>(k) / half));
  }
}

void PearceNetwork::init(nn::ParameterStore& store, Rng& rng) const {
  act_in_.init(store, rng);
  act_out_.init(store, rng);
  for (const FcBlock& fc : fc_) {
    fc.linear.init(store, rng);
    fc.norm.init(store);
  }
  head_.init(store, rng);
  obs_in_.init(store, rng);
  obs_out_.init(store, rng);
}

template <class Fn>
void PearceNetwork::for_each_view(PearceWorkspace& ws, Fn&& fn) {
  for (auto* v : {&ws.obs_pre, &ws.obs_deriv, &ws.obs_act, &ws.cond, &ws.grad_cond, &ws.d_frames}) fn(*v, 1);
  for (auto* v : {&ws.act_pre, &ws.act_deriv, &ws.act_act, &ws.d_emb, &ws.time_arg, &ws.cat0, &ws.grad_cat0,
                  &ws.cat1, &ws.cat2, &ws.cat3}) {
    fn(*v, 0);
  }
  for (int k = 0; k < 3; ++k) {
    for (auto* v : {&ws.z[k], &ws.x_hat[k], &ws.gn_out[k], &ws.gelu_deriv[k], &ws.fc_out[k], &ws.rstd[k],
                    &ws.d_gn[k], &ws.d_z[k]}) {
      fn(*v, 0);
    }
  }
  for (auto* v : {&ws.out, &ws.cond_proj, &ws.grad_a, &ws.grad_c}) fn(*v, 0);
  for (auto* v : {&ws.time_row, &ws.time_proj}) fn(*v, 2);
}

void PearceNetwork::resize(PearceWorkspace& ws, Eigen::Index batch) const {
  if (ws.batch == batch) return;
  DSP_DEMAND(batch > 0, "batch must be positive, got " << batch);
  DSP_DEMAND(ws.capacity > 0 || ws.batch == 0, "a row slice of a workspace cannot be resized");
  const Eigen::Index e = config_.emb_dim, h = config_.hidden_dim, a = config_.act_dim, to = config_.obs_steps;
  const Eigen::Index groups = fc_[0].norm.groups();
  // Columns of each view, in for_each_view's order.
  // (A fixed array: a stage-2 batch changes size every step, and resizing must not allocate.)
  std::array<Eigen::Index, 64> cols{};
  std::size_t ncols = 0;
  for (Eigen::Index c : {e, e, e, e, e, e, e, e, e, e, e / 2, e * (2 + to), e * (2 + to), h + a + 1, h + a + 1,
                         h + a + 1}) {
    cols[ncols++] = c;
  }
  for (int k = 0; k < 3; ++k) {
    for (Eigen::Index c : {h, h, h, h, h, groups, h, h}) cols[ncols++] = c;
  }
  for (Eigen::Index c : {a, h, h, h, e, h}) cols[ncols++] = c;
  // Two passes over the same layout: the first (place = false) measures the arena for the
  // capacity, the second seats every view at `batch` rows.
  auto layout = [&](Eigen::Index cap, bool place) {
    Eigen::Index offset = 0;
    std::size_t i = 0;
    for_each_view(ws, [&](PearceWorkspace::View& v, int kind) {
      const Eigen::Index c = cols[i++];
      const Eigen::Index cap_rows = kind == 0 ? cap : kind == 1 ? cap * to : 1;
      const Eigen::Index rows = kind == 0 ? batch : kind == 1 ? batch * to : 1;
      if (place) new (&v) PearceWorkspace::View(ws.arena.data() + offset, rows, c);
      // Every view starts on a 64-byte boundary, and 5 cache lines past the previous view's
      // end: views of 2^k bytes would otherwise all map to the same cache sets and 4K-alias.
      offset += (cap_rows * c + 15) / 16 * 16 + 80;
    });
    DSP_ASSERT(i == ncols, "workspace layout");
    return offset;
  };
  if (batch > ws.capacity) {
    ws.arena.assign(static_cast<std::size_t>(layout(batch, false)), 0.0f);
    ws.capacity = batch;
  }
  layout(ws.capacity, true);
  ws.batch = batch;
}

void PearceNetwork::slice_rows(PearceWorkspace& full, Eigen::Index r0, Eigen::Index n, PearceWorkspace& slice) const {
  DSP_DEMAND(r0 >= 0 && n > 0 && r0 + n <= full.batch,
             "rows [" << r0 << ", " << r0 + n << ") are outside a workspace of " << full.batch);
  const Eigen::Index to = config_.obs_steps;
  std::array<std::pair<float*, Eigen::Index>, 64> views;  // (data, cols) of full, in order; no heap
  std::size_t count = 0;
  for_each_view(full, [&](PearceWorkspace::View& v, int) {
    DSP_ASSERT(count < views.size(), "more workspace views than slots");
    views[count++] = {v.data(), v.cols()};
  });
  std::size_t i = 0;
  for_each_view(slice, [&](PearceWorkspace::View& v, int kind) {
    const auto [data, c] = views[i++];
    if (kind == 2) {
      new (&v) PearceWorkspace::View(data, 1, c);
    } else {
      const Eigen::Index per = kind == 1 ? to : 1;
      new (&v) PearceWorkspace::View(data + r0 * per * c, n * per, c);
    }
  });
  slice.batch = n;
  slice.capacity = 0;
}

void PearceNetwork::forward_condition(const nn::ParameterStore& store, const ConstRefRM& obs, PearceWorkspace& ws,
                                      bool training) const {
  const Eigen::Index to = config_.obs_steps, e = config_.emb_dim;
  DSP_DEMAND(obs.rows() == ws.batch && obs.cols() == to * config_.obs_dim,
             "obs must be " << ws.batch << "x" << to * config_.obs_dim << ", got " << obs.rows() << "x" << obs.cols());
  const ConstRefRM frames = as_frames(obs, to, config_.obs_dim);
  obs_in_.forward(store, frames, ws.obs_pre);
  if (training) {
    nn::activation_forward_train(Activation::kLeakyReLU, ws.obs_pre, ws.obs_act, ws.obs_deriv);
  } else {
    nn::activation_forward(Activation::kLeakyReLU, ws.obs_pre, ws.obs_act);
  }
  obs_out_.forward(store, ws.obs_act, ws.cond);
  // (B·To) × E frame rows are, in memory, exactly the flattened B × (To·E) condition.
  ws.cat0.rightCols(to * e) = nn::ConstMapRM(ws.cond.data(), ws.batch, to * e);
}

void PearceNetwork::fc_forward(const nn::ParameterStore& store, int k, const ConstRefRM& in, PearceWorkspace& ws,
                               bool training, bool packed) const {
  if (packed) {
    fc_[k].linear.forward(store, ws.packed_w[k - 1], in, ws.z[k]);
  } else {
    fc_[k].linear.forward(store, in, ws.z[k]);
  }
  fc_post(store, k, ws, training);
}

void PearceNetwork::fc_post(const nn::ParameterStore& store, int k, PearceWorkspace& ws, bool training) const {
  nn::RefRM deriv(ws.gelu_deriv[k]);
  fc_[k].norm.forward_gelu(store, ws.z[k], ws.x_hat[k], ws.rstd[k], ws.gn_out[k], ws.fc_out[k],
                           training ? &deriv : nullptr);
}

void PearceNetwork::embed_action(const nn::ParameterStore& store, const ConstRefRM& x, PearceWorkspace& ws,
                                 bool training) const {
  const Eigen::Index b = ws.batch, e = config_.emb_dim, h = config_.hidden_dim, a = config_.act_dim;
  DSP_DEMAND(x.rows() == b && x.cols() == a, "x must be " << b << "x" << a << ", got " << x.rows() << "x" << x.cols());
  act_in_.forward(store, x, ws.act_pre);
  if (training) {
    nn::activation_forward_train(Activation::kLeakyReLU, ws.act_pre, ws.act_act, ws.act_deriv);
  } else {
    nn::activation_forward(Activation::kLeakyReLU, ws.act_pre, ws.act_act);
  }
  act_out_.forward(store, ws.act_act, ws.cat0.leftCols(e));
  // Raw x is re-injected into every later layer (t is written by the callers).
  for (auto* cat : {&ws.cat1, &ws.cat2, &ws.cat3}) cat->middleCols(h, a) = x;
}

void PearceNetwork::forward_denoiser(const nn::ParameterStore& store, const ConstRefRM& x, const float* t,
                                     PearceWorkspace& ws, bool training) const {
  const Eigen::Index b = ws.batch, e = config_.emb_dim, h = config_.hidden_dim, a = config_.act_dim;
  embed_action(store, x, ws, training);
  const Eigen::Map<const Eigen::VectorXf> tv(t, b);
  for (auto* cat : {&ws.cat1, &ws.cat2, &ws.cat3}) cat->col(h + a) = tv;

  // Positional time embedding → cat0[:, E:2E], cosines then sines of the raw t.
  ws.time_arg.noalias() = tv * frequencies_.transpose();
  const Eigen::Index half = e / 2;
  ws.cat0.middleCols(e, half).array() = ws.time_arg.array().cos();
  ws.cat0.middleCols(e + half, half).array() = ws.time_arg.array().sin();

  fc_[0].linear.forward(store, ws.cat0, ws.z[0]);
  forward_trunk(store, ws, training);
}

void PearceNetwork::prepare_shared_condition(const nn::ParameterStore& store, PearceWorkspace& ws) const {
  const Eigen::Index c = condition_dim();
  const auto w0 = store.value(fc_[0].linear.weight());
  ws.cond_proj.rowwise() = store.value(fc_[0].linear.bias()).row(0);
  const nn::Precision p = config_.precision;
  nn::gemm(ws.cat0.rightCols(c), nn::Op::kNone, w0.rightCols(c), nn::Op::kTranspose, ws.cond_proj, true, p);
  // The weights stay fixed for the whole pass: pack them once instead of once per step.
  ws.packed_w0_act.pack(w0.leftCols(config_.emb_dim), nn::Op::kTranspose, p);
  for (int k = 1; k < 3; ++k) ws.packed_w[k - 1].pack(store.value(fc_[k].linear.weight()), nn::Op::kTranspose, p);
}

void PearceNetwork::forward_denoiser_shared_time(const nn::ParameterStore& store, const ConstRefRM& x, float t,
                                                 PearceWorkspace& ws) const {
  const Eigen::Index e = config_.emb_dim, h = config_.hidden_dim, a = config_.act_dim, half = e / 2;
  embed_action(store, x, ws, false);
  for (auto* cat : {&ws.cat1, &ws.cat2, &ws.cat3}) cat->col(h + a).setConstant(t);
  for (Eigen::Index k = 0; k < half; ++k) {
    const float arg = t * frequencies_[k];
    ws.time_row(0, k) = std::cos(arg);
    ws.time_row(0, half + k) = std::sin(arg);
  }
  const auto w0 = store.value(fc_[0].linear.weight());
  ws.time_proj.noalias() = ws.time_row * w0.middleCols(e, e).transpose();
  ws.z[0] = ws.cond_proj;
  ws.z[0].rowwise() += ws.time_proj.row(0);
  nn::gemm_packed(ws.cat0.leftCols(e), nn::Op::kNone, ws.packed_w0_act, ws.z[0], true);
  forward_trunk(store, ws, false, true);
}

void PearceNetwork::forward_trunk(const nn::ParameterStore& store, PearceWorkspace& ws, bool training,
                                  bool packed) const {
  const Eigen::Index h = config_.hidden_dim;
  fc_post(store, 0, ws, training);
  ws.cat1.leftCols(h) = ws.fc_out[0] * kResidualScale;
  fc_forward(store, 1, ws.cat1, ws, training, packed);
  ws.cat2.leftCols(h) = (ws.fc_out[1] + ws.cat1.leftCols(h)) * kResidualScale;
  fc_forward(store, 2, ws.cat2, ws, training, packed);
  // The last hidden state enters the head without the 1/1.414 scale.
  ws.cat3.leftCols(h) = ws.fc_out[2] + ws.cat2.leftCols(h);
  head_.forward(store, ws.cat3, ws.out);
}

void PearceNetwork::fc_backward_input(const nn::ParameterStore& store, int k, const ConstRefRM& d_fc_out,
                                      PearceWorkspace& ws) const {
  nn::activation_backward(ws.gelu_deriv[k], d_fc_out, ws.d_gn[k]);
  fc_[k].norm.backward_input(store, ws.x_hat[k], ws.rstd[k], ws.d_gn[k], ws.d_z[k]);
}

void PearceNetwork::backward(nn::ParameterStore& store, const ConstRefRM& obs, const ConstRefRM& x,
                             const ConstRefRM& d_out, PearceWorkspace& ws) const {
  backward_inputs(store, d_out, ws);
  backward_params(store, obs, x, d_out, ws, 0, 1);
}

void PearceNetwork::backward_inputs(const nn::ParameterStore& store, const ConstRefRM& d_out,
                                    PearceWorkspace& ws) const {
  const Eigen::Index b = ws.batch, e = config_.emb_dim, to = config_.obs_steps;
  DSP_DEMAND(d_out.rows() == b && d_out.cols() == config_.act_dim, "d_out has the wrong shape");
  auto& da = ws.grad_a;  // gradient w.r.t. the current hidden state
  auto& dc = ws.grad_c;  // gradient arriving through a block's input

  // head: out = W·[h3, x, t] + b
  head_.backward_input(store, d_out, da);  // d h3
  // h3 = fc2 + s2, s2 = cat2 left block
  fc_backward_input(store, 2, da, ws);
  fc_[2].linear.backward_input(store, ws.d_z[2], dc);
  dc += da;  // d s2
  // s2 = (fc1 + s1)·k: both branches receive d s2 · k
  da = dc * kResidualScale;
  fc_backward_input(store, 1, da, ws);
  fc_[1].linear.backward_input(store, ws.d_z[1], dc);
  dc += da;  // d s1
  // s1 = fc0 · k
  da = dc * kResidualScale;
  fc_backward_input(store, 0, da, ws);
  // Only the action-embedding and condition columns of cat0 need a gradient (the time
  // embedding has no parameters), which saves a third of this product.
  const auto w0 = store.value(fc_[0].linear.weight());
  const nn::Precision p = config_.precision;
  nn::gemm(ws.d_z[0], nn::Op::kNone, w0.leftCols(e), nn::Op::kNone, ws.grad_cat0.leftCols(e), false, p);
  nn::gemm(ws.d_z[0], nn::Op::kNone, w0.rightCols(to * e), nn::Op::kNone, ws.grad_cat0.rightCols(to * e), false, p);

  // Action embedding (cat0[:, 0:E]); no gradient w.r.t. the data x is needed.
  act_out_.backward_input(store, ws.grad_cat0.leftCols(e), ws.d_emb);
  nn::activation_backward(ws.act_deriv, ws.d_emb, ws.d_emb);

  // Condition net (cat0[:, 2E:]), back on frame rows.
  nn::MapRM(ws.grad_cond.data(), b, to * e) = ws.grad_cat0.rightCols(to * e);
  obs_out_.backward_input(store, ws.grad_cond, ws.d_frames);
  nn::activation_backward(ws.obs_deriv, ws.d_frames, ws.d_frames);
}

void PearceNetwork::backward_params(nn::ParameterStore& store, const ConstRefRM& obs, const ConstRefRM& x,
                                    const ConstRefRM& d_out, const PearceWorkspace& ws, int part, int parts) const {
  const Eigen::Index e = config_.emb_dim, to = config_.obs_steps;
  head_.backward_params_part(store, ws.cat3, d_out, part, parts);
  const PearceWorkspace::View* inputs[3] = {&ws.cat0, &ws.cat1, &ws.cat2};
  for (int k = 2; k >= 0; --k) {
    fc_[k].norm.backward_params_part(store, ws.x_hat[k], ws.d_gn[k], part, parts);
    fc_[k].linear.backward_params_part(store, *inputs[k], ws.d_z[k], part, parts);
  }
  act_out_.backward_params_part(store, ws.act_act, ws.grad_cat0.leftCols(e), part, parts);
  act_in_.backward_params_part(store, x, ws.d_emb, part, parts);
  obs_out_.backward_params_part(store, ws.obs_act, ws.grad_cond, part, parts);
  obs_in_.backward_params_part(store, as_frames(obs, to, config_.obs_dim), ws.d_frames, part, parts);
}

}  // namespace dspbench::diffusion
