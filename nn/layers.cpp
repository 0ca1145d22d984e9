#include "nn/layers.hpp"

#include <unsupported/Eigen/SpecialFunctions>

#include <cmath>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "core/error.hpp"
#include "nn/compute_threads.hpp"
#include "nn/gemm.hpp"

namespace dspbench::nn {

namespace {
// Elementwise passes smaller than this stay on one thread.
constexpr Eigen::Index kParallelElements = 16384;

#if defined(__AVX512F__)
// GELU of one packet with the same packet operations (and operation order) as the Eigen
// array expressions of the generic path: erf via Eigen's rational approximation, exp via
// Eigen's pexp. Training mode also returns gelu'(x) in *deriv.
template <bool kTrain>
inline __m512 gelu_packet(__m512 xv, __m512* deriv) {
  namespace ei = Eigen::internal;
  const __m512 half = _mm512_set1_ps(0.5f), one = _mm512_set1_ps(1.0f);
  const __m512 e = ei::generic_fast_erf_float(_mm512_mul_ps(xv, _mm512_set1_ps(static_cast<float>(M_SQRT1_2))));
  if constexpr (kTrain) {
    const __m512 phi = _mm512_mul_ps(half, _mm512_add_ps(one, e));
    const __m512 g = _mm512_mul_ps(_mm512_mul_ps(xv, _mm512_set1_ps(0.3989422804014327f)),
                                   ei::pexp(_mm512_mul_ps(_mm512_mul_ps(_mm512_set1_ps(-0.5f), xv), xv)));
    *deriv = _mm512_add_ps(phi, g);
    return _mm512_mul_ps(xv, phi);
  } else {
    return _mm512_mul_ps(_mm512_mul_ps(half, xv), _mm512_add_ps(one, e));
  }
}

// GELU in one pass over each row.
template <bool kTrain>
void gelu_rows(const ConstRefRM& x, RefRM y, RefRM* dydx) {
  const Eigen::Index cols = x.cols();
  for_each_part(x.size() >= kParallelElements, [&](int part, int parts) {
  const auto [r_begin, r_end] = part_range(x.rows(), part, parts);
  for (Eigen::Index r = r_begin; r < r_end; ++r) {
    const float* xr = x.data() + r * x.outerStride();
    float* yr = y.data() + r * y.outerStride();
    float* dr = kTrain ? dydx->data() + r * dydx->outerStride() : nullptr;
    for (Eigen::Index j = 0; j < cols; j += 16) {
      const __mmask16 m = cols - j >= 16 ? static_cast<__mmask16>(0xFFFF)
                                         : static_cast<__mmask16>((1u << (cols - j)) - 1u);
      __m512 d;
      _mm512_mask_storeu_ps(yr + j, m, gelu_packet<kTrain>(_mm512_maskz_loadu_ps(m, xr + j), &d));
      if constexpr (kTrain) _mm512_mask_storeu_ps(dr + j, m, d);
    }
  }
  });
}

// GroupNorm1d::forward per row (groups of a multiple of 16 features), optionally followed by
// GELU on the same packets. kPost: none (y = GN(x), x_hat and rstd stored), GELU in training
// (also x_hat, rstd, gelu'), GELU in evaluation (y only).
enum class NormPost { kNone, kGeluTrain, kGeluEval };

template <NormPost kPost>
void group_norm_rows(const ConstRefRM& x, const float* gamma, const float* beta, Eigen::Index groups, float eps,
                     RefRM x_hat, RefRM rstd, RefRM y, RefRM* dydx) {
  constexpr bool kStats = kPost != NormPost::kGeluEval;
  const Eigen::Index gs = x.cols() / groups;
  const float inv_gs = 1.0f / static_cast<float>(gs);
  // Rows are independent: split between the compute threads.
  for_each_part(x.size() >= kParallelElements, [&](int part, int parts) {
    const auto [r_begin, r_end] = part_range(x.rows(), part, parts);
    for (Eigen::Index r = r_begin; r < r_end; ++r) {
      const float* xr = x.data() + r * x.outerStride();
      float* xhr = x_hat.data() + r * x_hat.outerStride();
      float* yr = y.data() + r * y.outerStride();
      float* dr = kPost == NormPost::kGeluTrain ? dydx->data() + r * dydx->outerStride() : nullptr;
      for (Eigen::Index g = 0; g < groups; ++g) {
        // One pass per statistic over the group: sum, centred sum of squares, then the output.
        const Eigen::Index o = g * gs;
        __m512 s = _mm512_setzero_ps();
        for (Eigen::Index j = 0; j < gs; j += 16) s = _mm512_add_ps(s, _mm512_loadu_ps(xr + o + j));
        const float mean = _mm512_reduce_add_ps(s) * inv_gs;
        const __m512 mv = _mm512_set1_ps(mean);
        __m512 q = _mm512_setzero_ps();
        for (Eigen::Index j = 0; j < gs; j += 16) {
          const __m512 d = _mm512_sub_ps(_mm512_loadu_ps(xr + o + j), mv);
          q = _mm512_fmadd_ps(d, d, q);
        }
        const float var = _mm512_reduce_add_ps(q) * inv_gs;
        const float rs = 1.0f / std::sqrt(var + eps);
        if constexpr (kStats) rstd(r, g) = rs;
        const __m512 rv = _mm512_set1_ps(rs);
        for (Eigen::Index j = 0; j < gs; j += 16) {
          const __m512 xh = _mm512_mul_ps(_mm512_sub_ps(_mm512_loadu_ps(xr + o + j), mv), rv);
          if constexpr (kStats) _mm512_storeu_ps(xhr + o + j, xh);
          const __m512 normed = _mm512_fmadd_ps(xh, _mm512_loadu_ps(gamma + o + j), _mm512_loadu_ps(beta + o + j));
          if constexpr (kPost == NormPost::kNone) {
            _mm512_storeu_ps(yr + o + j, normed);
          } else {
            __m512 d;
            _mm512_storeu_ps(yr + o + j, gelu_packet<kPost == NormPost::kGeluTrain>(normed, &d));
            if constexpr (kPost == NormPost::kGeluTrain) _mm512_storeu_ps(dr + o + j, d);
          }
        }
      }
    }
  });
}
#endif

}  // namespace

Linear::Linear(ParameterStore& store, int in_features, int out_features, Precision precision)
    : in_(in_features), out_(out_features), precision_(precision) {
  DSP_DEMAND(in_features > 0 && out_features > 0,
             "Linear needs positive sizes, got " << in_features << "->" << out_features);
  weight_ = store.add(out_features, in_features);
  bias_ = store.add(1, out_features);
}

void Linear::init(ParameterStore& store, Rng& rng) const {
  const double bound = 1.0 / std::sqrt(static_cast<double>(in_));
  float* w = store.values() + weight_.offset;
  for (Eigen::Index i = 0; i < weight_.size(); ++i) w[i] = static_cast<float>(rng.uniform(-bound, bound));
  float* b = store.values() + bias_.offset;
  for (Eigen::Index i = 0; i < bias_.size(); ++i) b[i] = static_cast<float>(rng.uniform(-bound, bound));
}

void Linear::forward(const ParameterStore& store, const ConstRefRM& x, RefRM y) const {
  DSP_ASSERT(x.cols() == in_ && y.cols() == out_ && y.rows() == x.rows(), "Linear::forward shapes");
  const auto w = store.value(weight_);
  const auto b = store.value(bias_);
  // Bias first, then accumulate the product: one pass less over y.
  y.rowwise() = b.row(0);
  gemm(x, Op::kNone, w, Op::kTranspose, y, true, precision_);
}

void Linear::forward(const ParameterStore& store, const PackedB& weight_t, const ConstRefRM& x, RefRM y) const {
  DSP_ASSERT(x.cols() == in_ && y.cols() == out_ && y.rows() == x.rows() && weight_t.k() == in_ &&
                 weight_t.n() == out_,
             "Linear::forward (packed) shapes");
  DSP_ASSERT(weight_t.precision() == precision_, "Linear::forward: weights packed at another precision");
  y.rowwise() = store.value(bias_).row(0);
  gemm_packed(x, Op::kNone, weight_t, y, true);
}

void Linear::backward_params(ParameterStore& store, const ConstRefRM& x, const ConstRefRM& dy) const {
  DSP_ASSERT(x.cols() == in_ && dy.cols() == out_ && dy.rows() == x.rows(), "Linear::backward shapes");
  auto dw = store.grad(weight_);
  gemm(dy, Op::kTranspose, x, Op::kNone, dw, false, precision_);
  // Row-by-row accumulation keeps memory access contiguous for the row-major dy.
  Eigen::Map<Eigen::RowVectorXf> db(store.grads() + bias_.offset, out_);
  db.setZero();
  for (Eigen::Index r = 0; r < dy.rows(); ++r) db += dy.row(r);
}

void Linear::backward_params_part(ParameterStore& store, const ConstRefRM& x, const ConstRefRM& dy, int part,
                                  int parts) const {
  DSP_ASSERT(x.cols() == in_ && dy.cols() == out_ && dy.rows() == x.rows(), "Linear::backward shapes");
  auto dw = store.grad(weight_);
  gemm_part(dy, Op::kTranspose, x, Op::kNone, dw, false, part, parts, precision_);
  const auto [j0, j1] = part_range(out_, part, parts, 16);
  if (j1 <= j0) return;
  Eigen::Map<Eigen::RowVectorXf> db(store.grads() + bias_.offset + j0, j1 - j0);
  db.setZero();
  for (Eigen::Index r = 0; r < dy.rows(); ++r) db += dy.row(r).segment(j0, j1 - j0);
}

void Linear::backward_input(const ParameterStore& store, const ConstRefRM& dy, RefRM dx) const {
  DSP_ASSERT(dy.cols() == out_ && dx.rows() == dy.rows() && dx.cols() <= in_, "Linear::backward_input shapes");
  const auto w = store.value(weight_);
  gemm(dy, Op::kNone, w.leftCols(dx.cols()), Op::kNone, dx, false, precision_);
}

GroupNorm1d::GroupNorm1d(ParameterStore& store, int features, int groups, float eps)
    : features_(features), groups_(groups), eps_(eps) {
  DSP_DEMAND(groups > 0 && features > 0 && features % groups == 0,
             "GroupNorm1d: " << features << " features do not split into " << groups << " groups");
  weight_ = store.add(1, features);
  bias_ = store.add(1, features);
}

void GroupNorm1d::init(ParameterStore& store) const {
  store.value(weight_).setOnes();
  store.value(bias_).setZero();
}

void GroupNorm1d::forward(const ParameterStore& store, const ConstRefRM& x, RefRM x_hat, RefRM rstd,
                          RefRM y) const {
  DSP_ASSERT(x.cols() == features_ && rstd.cols() == groups_, "GroupNorm1d::forward shapes");
  const Eigen::Index gs = features_ / groups_;
  const float inv_gs = 1.0f / static_cast<float>(gs);
#if defined(__AVX512F__)
  if (gs % 16 == 0) {
    group_norm_rows<NormPost::kNone>(x, store.values() + weight_.offset, store.values() + bias_.offset, groups_,
                                     eps_, x_hat, rstd, y, nullptr);
    return;
  }
#endif
  const auto gamma = store.value(weight_).row(0).array();
  const auto beta = store.value(bias_).row(0).array();
  for (Eigen::Index r = 0; r < x.rows(); ++r) {
    for (Eigen::Index g = 0; g < groups_; ++g) {
      const auto seg = x.row(r).segment(g * gs, gs).array();
      const float mean = seg.sum() * inv_gs;
      const float var = (seg - mean).square().sum() * inv_gs;
      const float rs = 1.0f / std::sqrt(var + eps_);
      rstd(r, g) = rs;
      x_hat.row(r).segment(g * gs, gs).array() = (seg - mean) * rs;
    }
    y.row(r).array() = x_hat.row(r).array() * gamma + beta;
  }
}

void GroupNorm1d::backward(ParameterStore& store, const ConstRefRM& x_hat, const ConstRefRM& rstd,
                           const ConstRefRM& dy, RefRM dx) const {
  // Parameters first: dx may alias dy.
  backward_params_part(store, x_hat, dy, 0, 1);
  backward_input(store, x_hat, rstd, dy, dx);
}

void GroupNorm1d::backward_params_part(ParameterStore& store, const ConstRefRM& x_hat, const ConstRefRM& dy,
                                       int part, int parts) const {
  const auto [j0, j1] = part_range(features_, part, parts, 16);
  if (j1 <= j0) return;
  const Eigen::Index w = j1 - j0;
  Eigen::Map<Eigen::RowVectorXf> dgamma(store.grads() + weight_.offset + j0, w);
  Eigen::Map<Eigen::RowVectorXf> dbeta(store.grads() + bias_.offset + j0, w);
  dgamma.setZero();
  dbeta.setZero();
  for (Eigen::Index r = 0; r < dy.rows(); ++r) {
    dgamma.array() += dy.row(r).segment(j0, w).array() * x_hat.row(r).segment(j0, w).array();
    dbeta += dy.row(r).segment(j0, w);
  }
}

void GroupNorm1d::backward_input(const ParameterStore& store, const ConstRefRM& x_hat, const ConstRefRM& rstd,
                                 const ConstRefRM& dy, RefRM dx) const {
  const Eigen::Index gs = features_ / groups_;
  const float inv_gs = 1.0f / static_cast<float>(gs);
  const float* gp = store.values() + weight_.offset;
  for_each_part(dy.size() >= kParallelElements, [&](int part, int parts) {
    const auto [r_begin, r_end] = part_range(dy.rows(), part, parts);
    for (Eigen::Index r = r_begin; r < r_end; ++r) {
      const float* dyr = dy.data() + r * dy.outerStride();
      const float* xhr = x_hat.data() + r * x_hat.outerStride();
      float* dxr = dx.data() + r * dx.outerStride();
      for (Eigen::Index g = 0; g < groups_; ++g) {
        const Eigen::Index o = g * gs;
#if defined(__AVX512F__)
        if (gs % 16 == 0) {
          // d(x_hat) = dy·γ; the projection removes its components along 1 and along x_hat.
          __m512 s1 = _mm512_setzero_ps(), s2 = _mm512_setzero_ps();
          for (Eigen::Index j = o; j < o + gs; j += 16) {
            const __m512 dh = _mm512_mul_ps(_mm512_loadu_ps(dyr + j), _mm512_loadu_ps(gp + j));
            s1 = _mm512_add_ps(s1, dh);
            s2 = _mm512_fmadd_ps(dh, _mm512_loadu_ps(xhr + j), s2);
          }
          const __m512 m1 = _mm512_set1_ps(_mm512_reduce_add_ps(s1) * inv_gs);
          const __m512 m2 = _mm512_set1_ps(_mm512_reduce_add_ps(s2) * inv_gs);
          const __m512 rv = _mm512_set1_ps(rstd(r, g));
          for (Eigen::Index j = o; j < o + gs; j += 16) {
            const __m512 dh = _mm512_mul_ps(_mm512_loadu_ps(dyr + j), _mm512_loadu_ps(gp + j));
            const __m512 xh = _mm512_loadu_ps(xhr + j);
            _mm512_storeu_ps(dxr + j, _mm512_mul_ps(_mm512_fnmadd_ps(xh, m2, _mm512_sub_ps(dh, m1)), rv));
          }
          continue;
        }
#endif
        float m1 = 0.0f, m2 = 0.0f;
        for (Eigen::Index j = o; j < o + gs; ++j) {
          const float dh = dyr[j] * gp[j];
          m1 += dh;
          m2 += dh * xhr[j];
        }
        m1 *= inv_gs;
        m2 *= inv_gs;
        const float rs = rstd(r, g);
        for (Eigen::Index j = o; j < o + gs; ++j) dxr[j] = (dyr[j] * gp[j] - m1 - xhr[j] * m2) * rs;
      }
    }
  });
}

void GroupNorm1d::forward_gelu(const ParameterStore& store, const ConstRefRM& x, RefRM x_hat, RefRM rstd,
                               RefRM gn_out, RefRM y, RefRM* dydx) const {
  DSP_ASSERT(x.cols() == features_ && rstd.cols() == groups_ && y.cols() == features_,
             "GroupNorm1d::forward_gelu shapes");
#if defined(__AVX512F__)
  if ((features_ / groups_) % 16 == 0) {
    const float* gamma = store.values() + weight_.offset;
    const float* beta = store.values() + bias_.offset;
    if (dydx) {
      group_norm_rows<NormPost::kGeluTrain>(x, gamma, beta, groups_, eps_, x_hat, rstd, y, dydx);
    } else {
      group_norm_rows<NormPost::kGeluEval>(x, gamma, beta, groups_, eps_, x_hat, rstd, y, nullptr);
    }
    return;
  }
#endif
  forward(store, x, x_hat, rstd, gn_out);
  if (dydx) {
    activation_forward_train(Activation::kGELU, gn_out, y, *dydx);
  } else {
    activation_forward(Activation::kGELU, gn_out, y);
  }
}

void activation_forward(Activation a, const ConstRefRM& x, RefRM y) {
  const auto xa = x.array();
  switch (a) {
    case Activation::kIdentity:
      if (y.data() != x.data()) y = x;
      break;
    case Activation::kReLU:
      y.array() = xa.max(0.0f);
      break;
    case Activation::kLeakyReLU:
      y.array() = (xa > 0.0f).select(xa, kLeakySlope * xa);
      break;
    case Activation::kGELU:
#if defined(__AVX512F__)
      gelu_rows<false>(x, y, nullptr);
#else
      y.array() = 0.5f * xa * (1.0f + (xa * static_cast<float>(M_SQRT1_2)).erf());
#endif
      break;
    case Activation::kTanh:
      y.array() = xa.tanh();
      break;
  }
}

void activation_forward_train(Activation a, const ConstRefRM& x, RefRM y, RefRM dydx) {
  // f'(x) needs x after y is written, so training mode does not run in place.
  DSP_ASSERT(dydx.data() != x.data() && dydx.data() != y.data() && y.data() != x.data(),
             "activation_forward_train buffers must not alias");
  const auto xa = x.array();
  switch (a) {
    case Activation::kIdentity:
      dydx.setOnes();
      y = x;
      break;
    case Activation::kReLU:
      dydx.array() = (xa > 0.0f).cast<float>();
      y.array() = xa.max(0.0f);
      break;
    case Activation::kLeakyReLU:
      dydx.array() = (xa > 0.0f).cast<float>() * (1.0f - kLeakySlope) + kLeakySlope;
      y.array() = (xa > 0.0f).select(xa, kLeakySlope * xa);
      break;
    case Activation::kGELU: {
      // gelu(x) = x·Φ(x); gelu'(x) = Φ(x) + x·φ(x). Φ is kept in dydx, then completed.
#if defined(__AVX512F__)
      gelu_rows<true>(x, y, &dydx);
#else
      const float inv_sqrt_2pi = 0.3989422804014327f;
      dydx.array() = 0.5f * (1.0f + (xa * static_cast<float>(M_SQRT1_2)).erf());
      y.array() = xa * dydx.array();
      dydx.array() += xa * inv_sqrt_2pi * (-0.5f * xa * xa).exp();
#endif
      break;
    }
    case Activation::kTanh:
      y.array() = xa.tanh();
      dydx.array() = 1.0f - y.array().square();
      break;
  }
}

void activation_backward(const ConstRefRM& dydx, const ConstRefRM& dy, RefRM dx) {
  for_each_part(dx.size() >= kParallelElements, [&](int part, int parts) {
    const auto [r0, r1] = part_range(dx.rows(), part, parts);
    dx.middleRows(r0, r1 - r0).array() = dy.middleRows(r0, r1 - r0).array() * dydx.middleRows(r0, r1 - r0).array();
  });
}

}  // namespace dspbench::nn
