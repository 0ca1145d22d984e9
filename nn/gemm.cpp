#include "nn/gemm.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <type_traits>
#include <vector>

#include "core/error.hpp"
#include "nn/compute_threads.hpp"

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace dspbench::nn {

namespace {

#if defined(__AVX512F__)

// ---------------------------------------------------------------------------------------
// Packed AVX-512 SGEMM for row-major C (m×n) = op(A) (m×k) · op(B) (k×n).
//
// C rows are vectorised along n: a micro-tile is kMR rows × kNR = 32 columns (two zmm per
// row, 16 accumulators). B is packed per 32-column panel into a k-major, zero-padded block
// (kc × 32) that stays in L1 while every row panel of A streams past it; A is not packed,
// its elements are broadcast straight from memory (either storage order). K is split into
// blocks of at most kMaxKc; each element of C sums its products in increasing k, block by
// block, so the result depends only on the shapes — never on threads or on call history.
// ---------------------------------------------------------------------------------------

constexpr int kNR = 32;
constexpr int kMR = 8;
constexpr Eigen::Index kMaxKc = 256;

struct AlignedFree {
  void operator()(float* p) const { std::free(p); }
};

// Per-thread packing buffer for one B panel; allocated once at its maximal size.
float* b_panel_buffer() {
  thread_local std::unique_ptr<float, AlignedFree> buf(
      static_cast<float*>(std::aligned_alloc(64, sizeof(float) * kMaxKc * kNR)));
  return buf.get();
}

inline __mmask16 lane_mask(Eigen::Index valid) {
  if (valid >= 16) return static_cast<__mmask16>(0xFFFF);
  if (valid <= 0) return 0;
  return static_cast<__mmask16>((1u << valid) - 1u);
}

// bp[kk*32 + c] = B(k0 + kk, j0 + c), zero for c >= nr. B stored k×n (row-major, ldb).
void pack_b_n(const float* b, Eigen::Index ldb, Eigen::Index kc, Eigen::Index nr, float* bp) {
  const __mmask16 m0 = lane_mask(nr), m1 = lane_mask(nr - 16);
  for (Eigen::Index kk = 0; kk < kc; ++kk) {
    const float* src = b + kk * ldb;
    _mm512_store_ps(bp + kk * kNR, _mm512_maskz_loadu_ps(m0, src));
    _mm512_store_ps(bp + kk * kNR + 16, _mm512_maskz_loadu_ps(m1, src + 16));
  }
}

// Transpose of a 16×16 block held in 16 zmm (rows in, columns out).
inline void transpose16(__m512 r[16]) {
  __m512 t[16];
  for (int i = 0; i < 16; i += 2) {
    t[i] = _mm512_unpacklo_ps(r[i], r[i + 1]);
    t[i + 1] = _mm512_unpackhi_ps(r[i], r[i + 1]);
  }
  for (int i = 0; i < 16; i += 4) {
    r[i] = _mm512_shuffle_ps(t[i], t[i + 2], _MM_SHUFFLE(1, 0, 1, 0));
    r[i + 1] = _mm512_shuffle_ps(t[i], t[i + 2], _MM_SHUFFLE(3, 2, 3, 2));
    r[i + 2] = _mm512_shuffle_ps(t[i + 1], t[i + 3], _MM_SHUFFLE(1, 0, 1, 0));
    r[i + 3] = _mm512_shuffle_ps(t[i + 1], t[i + 3], _MM_SHUFFLE(3, 2, 3, 2));
  }
  for (int i = 0; i < 4; ++i) {
    t[i] = _mm512_shuffle_f32x4(r[i], r[i + 4], 0x88);
    t[i + 4] = _mm512_shuffle_f32x4(r[i], r[i + 4], 0xDD);
    t[i + 8] = _mm512_shuffle_f32x4(r[i + 8], r[i + 12], 0x88);
    t[i + 12] = _mm512_shuffle_f32x4(r[i + 8], r[i + 12], 0xDD);
  }
  for (int i = 0; i < 4; ++i) {
    r[i] = _mm512_shuffle_f32x4(t[i], t[i + 8], 0x88);
    r[i + 8] = _mm512_shuffle_f32x4(t[i], t[i + 8], 0xDD);
    r[i + 4] = _mm512_shuffle_f32x4(t[i + 4], t[i + 12], 0x88);
    r[i + 12] = _mm512_shuffle_f32x4(t[i + 4], t[i + 12], 0xDD);
  }
}

// bp[kk*32 + c] = B(k0 + kk, j0 + c) = W(j0 + c, k0 + kk), zero for c >= nr. W stored n×k.
void pack_b_t(const float* w, Eigen::Index ldw, Eigen::Index kc, Eigen::Index nr, float* bp) {
  for (int half = 0; half < 2; ++half) {
    const Eigen::Index c0 = half * 16;
    const Eigen::Index rows = std::clamp<Eigen::Index>(nr - c0, 0, 16);
    Eigen::Index kk = 0;
    for (; kk + 16 <= kc; kk += 16) {
      __m512 r[16];
      for (int i = 0; i < 16; ++i) {
        r[i] = i < rows ? _mm512_loadu_ps(w + (c0 + i) * ldw + kk) : _mm512_setzero_ps();
      }
      transpose16(r);
      for (int i = 0; i < 16; ++i) _mm512_store_ps(bp + (kk + i) * kNR + c0, r[i]);
    }
    if (kk < kc) {
      const __mmask16 km = lane_mask(kc - kk);
      __m512 r[16];
      for (int i = 0; i < 16; ++i) {
        r[i] = i < rows ? _mm512_maskz_loadu_ps(km, w + (c0 + i) * ldw + kk) : _mm512_setzero_ps();
      }
      transpose16(r);
      for (Eigen::Index i = 0; kk + i < kc; ++i) _mm512_store_ps(bp + (kk + i) * kNR + c0, r[i]);
    }
  }
}

// C tile (MR × 32, masked columns) (+)= A rows × packed B panel over kc.
// kATrans: A(i, kk) at a[kk*lda + i], else at a[i*lda + kk].
template <int MR, bool kATrans>
inline void micro_kernel(Eigen::Index kc, const float* __restrict a, Eigen::Index lda, const float* __restrict bp,
                         float* __restrict c, Eigen::Index ldc, __mmask16 m0, __mmask16 m1, bool load_c) {
  __m512 c0[MR], c1[MR];
  if (load_c) {
#pragma GCC unroll 16
    for (int r = 0; r < MR; ++r) {
      c0[r] = _mm512_maskz_loadu_ps(m0, c + r * ldc);
      c1[r] = _mm512_maskz_loadu_ps(m1, c + r * ldc + 16);
    }
  } else {
#pragma GCC unroll 16
    for (int r = 0; r < MR; ++r) {
      c0[r] = _mm512_setzero_ps();
      c1[r] = _mm512_setzero_ps();
    }
  }
  if constexpr (kATrans) {
    for (Eigen::Index kk = 0; kk < kc; ++kk) {
      const __m512 b0 = _mm512_load_ps(bp + kk * kNR);
      const __m512 b1 = _mm512_load_ps(bp + kk * kNR + 16);
      const float* ak = a + kk * lda;
#pragma GCC unroll 16
      for (int r = 0; r < MR; ++r) {
        const __m512 av = _mm512_set1_ps(ak[r]);
        c0[r] = _mm512_fmadd_ps(av, b0, c0[r]);
        c1[r] = _mm512_fmadd_ps(av, b1, c1[r]);
      }
    }
  } else {
    const float* ar[MR];
#pragma GCC unroll 16
    for (int r = 0; r < MR; ++r) ar[r] = a + r * lda;
    for (Eigen::Index kk = 0; kk < kc; ++kk) {
      const __m512 b0 = _mm512_load_ps(bp + kk * kNR);
      const __m512 b1 = _mm512_load_ps(bp + kk * kNR + 16);
#pragma GCC unroll 16
      for (int r = 0; r < MR; ++r) {
        const __m512 av = _mm512_set1_ps(ar[r][kk]);
        c0[r] = _mm512_fmadd_ps(av, b0, c0[r]);
        c1[r] = _mm512_fmadd_ps(av, b1, c1[r]);
      }
    }
  }
#pragma GCC unroll 16
  for (int r = 0; r < MR; ++r) {
    _mm512_mask_storeu_ps(c + r * ldc, m0, c0[r]);
    _mm512_mask_storeu_ps(c + r * ldc + 16, m1, c1[r]);
  }
}

// micro_kernel for the last rows (< kMR) of a panel.
template <bool kATrans, int R>
inline void remainder_rows(Eigen::Index rows, Eigen::Index kc, const float* a, Eigen::Index lda, const float* bp,
                           float* c, Eigen::Index ldc, __mmask16 m0, __mmask16 m1, bool load_c) {
  if constexpr (R >= 1) {
    if (rows == R) {
      micro_kernel<R, kATrans>(kc, a, lda, bp, c, ldc, m0, m1, load_c);
    } else {
      remainder_rows<kATrans, R - 1>(rows, kc, a, lda, bp, c, ldc, m0, m1, load_c);
    }
  }
}

template <bool kATrans>
void row_panels(Eigen::Index m, Eigen::Index kc, const float* a, Eigen::Index lda, const float* bp, float* c,
                Eigen::Index ldc, __mmask16 m0, __mmask16 m1, bool load_c) {
  // Row i of op(A) starts at a + i (transposed storage) or a + i*lda.
  const Eigen::Index row_step = kATrans ? 1 : lda;
  Eigen::Index i = 0;
  for (; i + kMR <= m; i += kMR) {
    micro_kernel<kMR, kATrans>(kc, a + i * row_step, lda, bp, c + i * ldc, ldc, m0, m1, load_c);
  }
  if (i < m) remainder_rows<kATrans, kMR - 1>(m - i, kc, a + i * row_step, lda, bp, c + i * ldc, ldc, m0, m1, load_c);
}

// Narrow outputs of Y = X·Wᵀ (n ≤ 8, e.g. the head's A columns): C(i, j) is a dot product of
// row i of X with row j of W, vectorised along k (16-lane partial sums in k order, then a
// fixed-order horizontal sum). kc-splitting does not apply: k is consumed in one pass.
template <int C>
void small_n_nt_cols(Eigen::Index m, Eigen::Index k, const float* a, Eigen::Index lda, const float* w,
                     Eigen::Index ldw, float* c, Eigen::Index ldc, bool accumulate) {
  constexpr int R = 4;
  const __mmask16 tail = lane_mask(k % 16);
  const Eigen::Index k16 = k - k % 16;
  auto tile = [&](auto rows_tag, Eigen::Index i) {
    constexpr int RR = decltype(rows_tag)::value;
    __m512 acc[RR][C];
    for (int r = 0; r < RR; ++r)
      for (int j = 0; j < C; ++j) acc[r][j] = _mm512_setzero_ps();
    for (Eigen::Index kk = 0; kk < k16; kk += 16) {
      __m512 wv[C];
      for (int j = 0; j < C; ++j) wv[j] = _mm512_loadu_ps(w + j * ldw + kk);
      for (int r = 0; r < RR; ++r) {
        const __m512 av = _mm512_loadu_ps(a + (i + r) * lda + kk);
        for (int j = 0; j < C; ++j) acc[r][j] = _mm512_fmadd_ps(av, wv[j], acc[r][j]);
      }
    }
    if (tail) {
      __m512 wv[C];
      for (int j = 0; j < C; ++j) wv[j] = _mm512_maskz_loadu_ps(tail, w + j * ldw + k16);
      for (int r = 0; r < RR; ++r) {
        const __m512 av = _mm512_maskz_loadu_ps(tail, a + (i + r) * lda + k16);
        for (int j = 0; j < C; ++j) acc[r][j] = _mm512_fmadd_ps(av, wv[j], acc[r][j]);
      }
    }
    for (int r = 0; r < RR; ++r) {
      for (int j = 0; j < C; ++j) {
        const float v = _mm512_reduce_add_ps(acc[r][j]);
        float& out = c[(i + r) * ldc + j];
        out = accumulate ? out + v : v;
      }
    }
  };
  Eigen::Index i = 0;
  for (; i + R <= m; i += R) tile(std::integral_constant<int, R>{}, i);
  for (; i < m; ++i) tile(std::integral_constant<int, 1>{}, i);
}

void small_n_nt(Eigen::Index m, Eigen::Index n, Eigen::Index k, const float* a, Eigen::Index lda, const float* w,
                Eigen::Index ldw, float* c, Eigen::Index ldc, bool accumulate) {
  for (Eigen::Index j = 0; j < n; j += 4) {
    const float* wj = w + j * ldw;
    float* cj = c + j;
    switch (std::min<Eigen::Index>(4, n - j)) {
      case 1: small_n_nt_cols<1>(m, k, a, lda, wj, ldw, cj, ldc, accumulate); break;
      case 2: small_n_nt_cols<2>(m, k, a, lda, wj, ldw, cj, ldc, accumulate); break;
      case 3: small_n_nt_cols<3>(m, k, a, lda, wj, ldw, cj, ldc, accumulate); break;
      default: small_n_nt_cols<4>(m, k, a, lda, wj, ldw, cj, ldc, accumulate); break;
    }
  }
}

// K blocking shared by the packing and the kernels: nkb blocks of kc_nominal (the last may
// be shorter), so each C element sums its k products block by block in increasing k.
Eigen::Index nominal_kc(Eigen::Index k) {
  const Eigen::Index nkb = (k + kMaxKc - 1) / kMaxKc;
  return (k + nkb - 1) / nkb;
}

void pack_panel(const float* b, Eigen::Index ldb, bool tb, Eigen::Index k0, Eigen::Index j0, Eigen::Index kc,
                Eigen::Index nr, float* bp) {
  if (tb) {
    pack_b_t(b + j0 * ldb + k0, ldb, kc, nr, bp);
  } else {
    pack_b_n(b + k0 * ldb + j0, ldb, kc, nr, bp);
  }
}

// Columns [j_begin, j_end) of C (a multiple of kNR wide, but for the last panel). With
// `prepacked` (PackedB's layout for all n columns) the panels are read from there;
// otherwise each is packed from b into the thread's panel buffer just before use.
void gemm_columns(Eigen::Index j_begin, Eigen::Index j_end, Eigen::Index m, Eigen::Index n, Eigen::Index k,
                  const float* a, Eigen::Index lda, bool ta, const float* b, Eigen::Index ldb, bool tb,
                  const float* prepacked, float* c, Eigen::Index ldc, bool accumulate) {
  float* buffer = prepacked ? nullptr : b_panel_buffer();
  const Eigen::Index kc_nominal = nominal_kc(k);
  const Eigen::Index panels = (n + kNR - 1) / kNR;
  for (Eigen::Index k0 = 0; k0 < k; k0 += kc_nominal) {
    const Eigen::Index kc = std::min(kc_nominal, k - k0);
    const bool load_c = accumulate || k0 > 0;
    // A's k offset: columns (k0) of row-major A, or rows of the transposed storage.
    const float* ak = ta ? a + k0 * lda : a + k0;
    for (Eigen::Index j0 = j_begin; j0 < j_end; j0 += kNR) {
      const Eigen::Index nr = std::min<Eigen::Index>(kNR, j_end - j0);
      const float* bp = buffer;
      if (prepacked) {
        bp = prepacked + (k0 * panels + (j0 / kNR) * kc) * kNR;
      } else {
        pack_panel(b, ldb, tb, k0, j0, kc, nr, buffer);
      }
      const __mmask16 m0 = lane_mask(nr), m1 = lane_mask(nr - 16);
      if (ta) {
        row_panels<true>(m, kc, ak, lda, bp, c + j0, ldc, m0, m1, load_c);
      } else {
        row_panels<false>(m, kc, ak, lda, bp, c + j0, ldc, m0, m1, load_c);
      }
    }
  }
}

// Below this many flops the hand-off to the second thread costs more than it saves.
constexpr double kParallelFlops = 2.0e6;

bool narrow_nt(Eigen::Index n, Eigen::Index k, bool ta, bool tb) { return tb && !ta && n <= 8 && k >= 64; }

void gemm_avx512_part(Eigen::Index m, Eigen::Index n, Eigen::Index k, const float* a, Eigen::Index lda, bool ta,
                      const float* b, Eigen::Index ldb, bool tb, float* c, Eigen::Index ldc, bool accumulate, int part,
                      int parts) {
  if (narrow_nt(n, k, ta, tb)) {
    // Rows of C, in the tiles of four rows the kernel uses anyway.
    const auto [r0, r1] = part_range(m, part, parts, 4);
    if (r1 > r0) small_n_nt(r1 - r0, n, k, a + r0 * lda, lda, b, ldb, c + r0 * ldc, ldc, accumulate);
    return;
  }
  // Column panels: each C element sums its k products in the same order whichever part
  // computes it.
  const Eigen::Index panels = (n + kNR - 1) / kNR;
  const auto [p0, p1] = part_range(panels, part, parts);
  if (p1 > p0) {
    gemm_columns(p0 * kNR, std::min(n, p1 * kNR), m, n, k, a, lda, ta, b, ldb, tb, nullptr, c, ldc, accumulate);
  }
}

void gemm_avx512(Eigen::Index m, Eigen::Index n, Eigen::Index k, const float* a, Eigen::Index lda, bool ta,
                 const float* b, Eigen::Index ldb, bool tb, float* c, Eigen::Index ldc, bool accumulate) {
  const bool worth_it = 2.0 * static_cast<double>(m) * static_cast<double>(n) * static_cast<double>(k) >= kParallelFlops;
  const bool splits = narrow_nt(n, k, ta, tb) ? m >= 8 : n > kNR;
  for_each_part(worth_it && splits, [&](int part, int parts) {
    gemm_avx512_part(m, n, k, a, lda, ta, b, ldb, tb, c, ldc, accumulate, part, parts);
  });
}

#if defined(__AVX512BF16__)

// ---------------------------------------------------------------------------------------
// bf16 operands, fp32 accumulation (Precision::kBf16).
//
// VDPBF16PS adds to each fp32 lane the products of one bf16 pair of A and one of B: k is
// consumed two at a time. Both operands are packed as 32-bit "pairs" (low half k even, high
// half k odd, rounded from fp32 with round-to-nearest-even; a missing odd k is zero):
//   A block (m × kp pairs, row i at ap + i·kp), packed once per k block by every part;
//   B panel (kp pairs × 32 columns, k-major), as the fp32 panel but of pairs.
// The micro-tile is the fp32 one (8 rows × 32 columns, 16 accumulators); K is split into
// blocks of at most kMaxKcBf16 (even but the last), and each element of C sums its pairs in
// increasing k, block by block: the order depends only on the shapes.
// ---------------------------------------------------------------------------------------

constexpr Eigen::Index kMaxKcBf16 = 512;

// K blocks of the bf16 path: nkb blocks of an even kc_nominal (the last may be shorter).
Eigen::Index nominal_kc_bf16(Eigen::Index k) {
  const Eigen::Index nkb = (k + kMaxKcBf16 - 1) / kMaxKcBf16;
  const Eigen::Index kc = (k + nkb - 1) / nkb;
  return kc + (kc & 1);
}

struct AlignedFreeU32 {
  void operator()(uint32_t* p) const { std::free(p); }
};

uint32_t* bf16_panel_buffer() {
  thread_local std::unique_ptr<uint32_t, AlignedFreeU32> buf(
      static_cast<uint32_t*>(std::aligned_alloc(64, sizeof(uint32_t) * (kMaxKcBf16 / 2) * kNR)));
  return buf.get();
}

// A thread's buffer of at least `n` pairs; it only grows.
uint32_t* bf16_a_buffer(std::size_t n) {
  thread_local std::vector<uint32_t> buf;
  if (buf.size() < n) buf.resize(n);
  return buf.data();
}

// 16 floats → 16 bf16 (RNE) zero-extended into the low halves of 16 dwords.
inline __m512i bf16_low(__m512 x) {
  return _mm512_cvtepu16_epi32((__m256i)_mm512_cvtneps_pbh(x));
}
// Pairs (lo[l], hi[l]) of 16 lanes.
inline __m512i bf16_pairs(__m512 lo, __m512 hi) {
  return _mm512_or_si512(bf16_low(lo), _mm512_slli_epi32(bf16_low(hi), 16));
}
// 2·count contiguous floats of x (count ≤ 16 pairs; a missing odd element is zero) as pairs.
inline __m512i bf16_contiguous_pairs(const float* x, Eigen::Index floats) {
  const __m512 lo = _mm512_maskz_loadu_ps(lane_mask(floats), x);
  const __m512 hi = _mm512_maskz_loadu_ps(lane_mask(floats - 16), x + 16);
  // cvtne2ps_pbh(hi, lo): bf16 0..15 from lo, 16..31 from hi: the floats in memory order.
  return (__m512i)_mm512_cvtne2ps_pbh(hi, lo);
}

inline void transpose16i(__m512i r[16]) { transpose16(reinterpret_cast<__m512*>(r)); }

// Pairs of rows [0, rows) of a block whose k runs along memory (row i at x + i·ld, kc floats):
// out[i·kp + p] = pair (x[i][2p], x[i][2p+1]).
void pack_pairs_along_rows(const float* x, Eigen::Index ld, Eigen::Index rows, Eigen::Index kc, uint32_t* out,
                           Eigen::Index kp) {
  for (Eigen::Index i = 0; i < rows; ++i) {
    const float* xr = x + i * ld;
    uint32_t* o = out + i * kp;
    for (Eigen::Index p = 0; p < kp; p += 16) {
      const Eigen::Index floats = std::min<Eigen::Index>(32, kc - 2 * p);
      _mm512_mask_storeu_epi32(o + p, lane_mask(kp - p), bf16_contiguous_pairs(xr + 2 * p, floats));
    }
  }
}

// Pairs of a block whose k runs across rows (k row kk at x + kk·ld, `cols` floats each):
// out[j·kp + p] = pair (x[2p][j], x[2p+1][j]) for j in [0, cols).
void pack_pairs_across_rows(const float* x, Eigen::Index ld, Eigen::Index cols, Eigen::Index kc, uint32_t* out,
                            Eigen::Index kp) {
  for (Eigen::Index j0 = 0; j0 < cols; j0 += 16) {
    const __mmask16 jm = lane_mask(cols - j0);
    for (Eigen::Index p0 = 0; p0 < kp; p0 += 16) {
      __m512i r[16];
      for (int q = 0; q < 16; ++q) {
        const Eigen::Index kk = 2 * (p0 + q);
        const __m512 lo = kk < kc ? _mm512_maskz_loadu_ps(jm, x + kk * ld + j0) : _mm512_setzero_ps();
        const __m512 hi = kk + 1 < kc ? _mm512_maskz_loadu_ps(jm, x + (kk + 1) * ld + j0) : _mm512_setzero_ps();
        r[q] = bf16_pairs(lo, hi);  // lanes: columns j0.., pair p0 + q
      }
      transpose16i(r);  // r[l]: column j0 + l, pairs p0..p0+15
      const __mmask16 pm = lane_mask(kp - p0);
      for (Eigen::Index l = 0; l < 16 && j0 + l < cols; ++l) _mm512_mask_storeu_epi32(out + (j0 + l) * kp + p0, pm, r[l]);
    }
  }
}

// B panel of pairs: bp[p·32 + c] = pair (B(k0 + 2p, j0 + c), B(k0 + 2p + 1, j0 + c)), zero for c ≥ nr.
void pack_panel_bf16(const float* b, Eigen::Index ldb, bool tb, Eigen::Index k0, Eigen::Index j0, Eigen::Index kc,
                     Eigen::Index nr, uint32_t* bp) {
  const Eigen::Index kp = (kc + 1) / 2;
  if (!tb) {
    // B stored k×n: a pair comes from two rows.
    const float* src = b + k0 * ldb + j0;
    const __mmask16 m0 = lane_mask(nr), m1 = lane_mask(nr - 16);
    for (Eigen::Index p = 0; p < kp; ++p) {
      const float* lo = src + 2 * p * ldb;
      const bool has_hi = 2 * p + 1 < kc;
      const float* hi = lo + ldb;
      for (int h = 0; h < 2; ++h) {
        const __mmask16 m = h ? m1 : m0;
        const __m512 l = _mm512_maskz_loadu_ps(m, lo + 16 * h);
        const __m512 u = has_hi ? _mm512_maskz_loadu_ps(m, hi + 16 * h) : _mm512_setzero_ps();
        _mm512_store_si512(bp + p * kNR + 16 * h, bf16_pairs(l, u));
      }
    }
    return;
  }
  // W stored n×k: a pair is two neighbours of one row of W; 16×16 blocks of pairs transposed.
  const float* w = b + j0 * ldb + k0;
  for (int half = 0; half < 2; ++half) {
    const Eigen::Index c0 = half * 16;
    const Eigen::Index rows = std::clamp<Eigen::Index>(nr - c0, 0, 16);
    for (Eigen::Index p0 = 0; p0 < kp; p0 += 16) {
      __m512i r[16];
      const Eigen::Index floats = std::min<Eigen::Index>(32, kc - 2 * p0);
      for (int i = 0; i < 16; ++i)
        r[i] = i < rows ? bf16_contiguous_pairs(w + (c0 + i) * ldb + 2 * p0, floats) : _mm512_setzero_si512();
      transpose16i(r);  // r[q]: pair p0 + q, columns c0..c0+15
      for (Eigen::Index q = 0; q < 16 && p0 + q < kp; ++q) _mm512_store_si512(bp + (p0 + q) * kNR + c0, r[q]);
    }
  }
}

// C tile (MR × 32, masked columns) (+)= A pairs × B pair panel over kp pairs.
template <int MR>
inline void micro_kernel_bf16(Eigen::Index kp, const uint32_t* __restrict a, Eigen::Index lda,
                              const uint32_t* __restrict bp, float* __restrict c, Eigen::Index ldc, __mmask16 m0,
                              __mmask16 m1, bool load_c) {
  __m512 c0[MR], c1[MR];
  if (load_c) {
#pragma GCC unroll 16
    for (int r = 0; r < MR; ++r) {
      c0[r] = _mm512_maskz_loadu_ps(m0, c + r * ldc);
      c1[r] = _mm512_maskz_loadu_ps(m1, c + r * ldc + 16);
    }
  } else {
#pragma GCC unroll 16
    for (int r = 0; r < MR; ++r) {
      c0[r] = _mm512_setzero_ps();
      c1[r] = _mm512_setzero_ps();
    }
  }
  const uint32_t* ar[MR];
#pragma GCC unroll 16
  for (int r = 0; r < MR; ++r) ar[r] = a + r * lda;
  for (Eigen::Index p = 0; p < kp; ++p) {
    const __m512bh b0 = (__m512bh)(_mm512_load_si512(bp + p * kNR));
    const __m512bh b1 = (__m512bh)(_mm512_load_si512(bp + p * kNR + 16));
#pragma GCC unroll 16
    for (int r = 0; r < MR; ++r) {
      const __m512bh av = (__m512bh)(_mm512_set1_epi32(static_cast<int>(ar[r][p])));
      c0[r] = _mm512_dpbf16_ps(c0[r], av, b0);
      c1[r] = _mm512_dpbf16_ps(c1[r], av, b1);
    }
  }
#pragma GCC unroll 16
  for (int r = 0; r < MR; ++r) {
    _mm512_mask_storeu_ps(c + r * ldc, m0, c0[r]);
    _mm512_mask_storeu_ps(c + r * ldc + 16, m1, c1[r]);
  }
}

template <int R>
inline void remainder_rows_bf16(Eigen::Index rows, Eigen::Index kp, const uint32_t* a, Eigen::Index lda,
                                const uint32_t* bp, float* c, Eigen::Index ldc, __mmask16 m0, __mmask16 m1,
                                bool load_c) {
  if constexpr (R >= 1) {
    if (rows == R) {
      micro_kernel_bf16<R>(kp, a, lda, bp, c, ldc, m0, m1, load_c);
    } else {
      remainder_rows_bf16<R - 1>(rows, kp, a, lda, bp, c, ldc, m0, m1, load_c);
    }
  }
}

// Columns [j_begin, j_end) of C in bf16; `prepacked`: PackedB's bf16 panels for all n columns.
void gemm_columns_bf16(Eigen::Index j_begin, Eigen::Index j_end, Eigen::Index m, Eigen::Index n, Eigen::Index k,
                       const float* a, Eigen::Index lda, bool ta, const float* b, Eigen::Index ldb, bool tb,
                       const uint32_t* prepacked, float* c, Eigen::Index ldc, bool accumulate) {
  uint32_t* buffer = prepacked ? nullptr : bf16_panel_buffer();
  const Eigen::Index kc_nominal = nominal_kc_bf16(k);
  const Eigen::Index kp_nominal = kc_nominal / 2;
  uint32_t* ap = bf16_a_buffer(static_cast<std::size_t>(m * kp_nominal));
  const Eigen::Index panels = (n + kNR - 1) / kNR;
  for (Eigen::Index k0 = 0; k0 < k; k0 += kc_nominal) {
    const Eigen::Index kc = std::min(kc_nominal, k - k0);
    const Eigen::Index kp = (kc + 1) / 2;
    const bool load_c = accumulate || k0 > 0;
    if (ta) {
      pack_pairs_across_rows(a + k0 * lda, lda, m, kc, ap, kp);
    } else {
      pack_pairs_along_rows(a + k0, lda, m, kc, ap, kp);
    }
    for (Eigen::Index j0 = j_begin; j0 < j_end; j0 += kNR) {
      const Eigen::Index nr = std::min<Eigen::Index>(kNR, j_end - j0);
      const uint32_t* bp = buffer;
      if (prepacked) {
        bp = prepacked + ((k0 / 2) * panels + (j0 / kNR) * kp) * kNR;
      } else {
        pack_panel_bf16(b, ldb, tb, k0, j0, kc, nr, buffer);
      }
      const __mmask16 m0 = lane_mask(nr), m1 = lane_mask(nr - 16);
      Eigen::Index i = 0;
      for (; i + kMR <= m; i += kMR) micro_kernel_bf16<kMR>(kp, ap + i * kp, kp, bp, c + i * ldc + j0, ldc, m0, m1, load_c);
      if (i < m) remainder_rows_bf16<kMR - 1>(m - i, kp, ap + i * kp, kp, bp, c + i * ldc + j0, ldc, m0, m1, load_c);
    }
  }
}

// Narrow Y = X·Wᵀ (n ≤ 8) in bf16: W's rows are converted once per call (zero-padded to whole
// 32-element chunks), X's on the fly; 16-lane pair sums in k order, then a fixed-order
// horizontal sum, as the fp32 narrow path.
void small_n_nt_bf16(Eigen::Index m, Eigen::Index n, Eigen::Index k, const float* a, Eigen::Index lda, const float* w,
                     Eigen::Index ldw, float* c, Eigen::Index ldc, bool accumulate) {
  const Eigen::Index chunks = (k + 31) / 32, kp = chunks * 16;
  thread_local std::vector<uint32_t> wbuf;
  if (wbuf.size() < static_cast<std::size_t>(n * kp)) wbuf.resize(static_cast<std::size_t>(n * kp));
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index q = 0; q < chunks; ++q)
      _mm512_storeu_si512(wbuf.data() + j * kp + q * 16,
                          bf16_contiguous_pairs(w + j * ldw + 32 * q, std::min<Eigen::Index>(32, k - 32 * q)));
  constexpr int R = 4;
  auto tile = [&](auto rows_tag, auto cols_tag, Eigen::Index i, Eigen::Index j) {
    constexpr int RR = decltype(rows_tag)::value, C = decltype(cols_tag)::value;
    __m512 acc[RR][C];
    for (int r = 0; r < RR; ++r)
      for (int jj = 0; jj < C; ++jj) acc[r][jj] = _mm512_setzero_ps();
    for (Eigen::Index q = 0; q < chunks; ++q) {
      __m512bh wv[C];
      for (int jj = 0; jj < C; ++jj)
        wv[jj] = (__m512bh)(_mm512_loadu_si512(wbuf.data() + (j + jj) * kp + q * 16));
      const Eigen::Index floats = std::min<Eigen::Index>(32, k - 32 * q);
      for (int r = 0; r < RR; ++r) {
        const __m512bh av = (__m512bh)(bf16_contiguous_pairs(a + (i + r) * lda + 32 * q, floats));
        for (int jj = 0; jj < C; ++jj) acc[r][jj] = _mm512_dpbf16_ps(acc[r][jj], av, wv[jj]);
      }
    }
    for (int r = 0; r < RR; ++r) {
      for (int jj = 0; jj < C; ++jj) {
        const float v = _mm512_reduce_add_ps(acc[r][jj]);
        float& out = c[(i + r) * ldc + j + jj];
        out = accumulate ? out + v : v;
      }
    }
  };
  auto rows = [&](auto cols_tag, Eigen::Index j) {
    Eigen::Index i = 0;
    for (; i + R <= m; i += R) tile(std::integral_constant<int, R>{}, cols_tag, i, j);
    for (; i < m; ++i) tile(std::integral_constant<int, 1>{}, cols_tag, i, j);
  };
  for (Eigen::Index j = 0; j < n; j += 4) {
    switch (std::min<Eigen::Index>(4, n - j)) {
      case 1: rows(std::integral_constant<int, 1>{}, j); break;
      case 2: rows(std::integral_constant<int, 2>{}, j); break;
      case 3: rows(std::integral_constant<int, 3>{}, j); break;
      default: rows(std::integral_constant<int, 4>{}, j); break;
    }
  }
}

void gemm_bf16_part(Eigen::Index m, Eigen::Index n, Eigen::Index k, const float* a, Eigen::Index lda, bool ta,
                    const float* b, Eigen::Index ldb, bool tb, float* c, Eigen::Index ldc, bool accumulate, int part,
                    int parts) {
  if (narrow_nt(n, k, ta, tb)) {
    const auto [r0, r1] = part_range(m, part, parts, 4);
    if (r1 > r0) small_n_nt_bf16(r1 - r0, n, k, a + r0 * lda, lda, b, ldb, c + r0 * ldc, ldc, accumulate);
    return;
  }
  const Eigen::Index panels = (n + kNR - 1) / kNR;
  const auto [p0, p1] = part_range(panels, part, parts);
  if (p1 > p0) {
    gemm_columns_bf16(p0 * kNR, std::min(n, p1 * kNR), m, n, k, a, lda, ta, b, ldb, tb, nullptr, c, ldc, accumulate);
  }
}

void gemm_bf16(Eigen::Index m, Eigen::Index n, Eigen::Index k, const float* a, Eigen::Index lda, bool ta,
               const float* b, Eigen::Index ldb, bool tb, float* c, Eigen::Index ldc, bool accumulate) {
  const bool worth_it = 2.0 * static_cast<double>(m) * static_cast<double>(n) * static_cast<double>(k) >= kParallelFlops;
  const bool splits = narrow_nt(n, k, ta, tb) ? m >= 8 : n > kNR;
  for_each_part(worth_it && splits, [&](int part, int parts) {
    gemm_bf16_part(m, n, k, a, lda, ta, b, ldb, tb, c, ldc, accumulate, part, parts);
  });
}

#endif  // __AVX512BF16__

#else  // !__AVX512F__: Eigen's blocked kernel over thread-local packing buffers.

namespace ei = Eigen::internal;

class PersistentBlocking : public ei::level3_blocking<float, float> {
 public:
  PersistentBlocking(Eigen::Index rows, Eigen::Index cols, Eigen::Index depth) {
    this->m_mc = rows;
    this->m_nc = cols;
    this->m_kc = depth;
    ei::computeProductBlockingSizes<float, float, 1, Eigen::Index>(this->m_kc, this->m_mc, this->m_nc,
                                                                   Eigen::Index(1));
    thread_local FloatBuffer pack_a;
    thread_local FloatBuffer pack_b;
    const std::size_t size_a = static_cast<std::size_t>(this->m_mc * this->m_kc);
    const std::size_t size_b = static_cast<std::size_t>(this->m_kc * this->m_nc);
    if (pack_a.size() < size_a) pack_a.resize(size_a);
    if (pack_b.size() < size_b) pack_b.resize(size_b);
    this->m_blockA = pack_a.data();
    this->m_blockB = pack_b.data();
  }
};

template <int LhsOrder, int RhsOrder>
void run_colmajor(Eigen::Index rows, Eigen::Index cols, Eigen::Index depth, const float* lhs, Eigen::Index lhs_stride,
                  const float* rhs, Eigen::Index rhs_stride, float* res, Eigen::Index res_stride) {
  PersistentBlocking blocking(rows, cols, depth);
  ei::general_matrix_matrix_product<Eigen::Index, float, LhsOrder, false, float, RhsOrder, false, Eigen::ColMajor,
                                    1>::run(rows, cols, depth, lhs, lhs_stride, rhs, rhs_stride, res, 1, res_stride,
                                            1.0f, blocking, nullptr);
}

#endif

#if !defined(__AVX512BF16__)
[[noreturn]] void no_bf16_kernel() { DSP_FAIL(precision_unavailable(Precision::kBf16, bf16_available())); }
#endif

}  // namespace

const char* precision_name(Precision precision) { return precision == Precision::kBf16 ? "bf16" : "fp32"; }

Precision parse_precision(const std::string& name) {
  if (name == "fp32") return Precision::kFp32;
  if (name == "bf16") return Precision::kBf16;
  DSP_FAIL("precision must be 'fp32' or 'bf16', got '" << name << "'");
}

bool bf16_available() {
#if defined(__AVX512BF16__)
  return __builtin_cpu_supports("avx512bf16");
#else
  return false;
#endif
}

std::string precision_unavailable(Precision precision, bool cpu_has_bf16) {
  if (precision != Precision::kBf16) return "";
#if defined(__AVX512BF16__)
  if (cpu_has_bf16) return "";
  return "precision = \"bf16\" needs a CPU with AVX-512 BF16 (avx512_bf16 in /proc/cpuinfo), and this one has none; "
         "use precision = \"fp32\" (bf16 is never replaced by fp32 silently)";
#else
  (void)cpu_has_bf16;
  return "precision = \"bf16\" needs a build with AVX-512 BF16 (-march=native on a CPU with avx512_bf16), and this "
         "build has none; use precision = \"fp32\" (bf16 is never replaced by fp32 silently)";
#endif
}

void require_precision(Precision precision) {
  const std::string why = precision_unavailable(precision, bf16_available());
  DSP_DEMAND(why.empty(), why);
}

void gemm_part(const ConstRefRM& a, Op op_a, const ConstRefRM& b, Op op_b, RefRM c, bool accumulate, int part,
               int parts, Precision precision) {
  if (precision == Precision::kBf16) {
#if defined(__AVX512BF16__)
    const bool ta = op_a == Op::kTranspose, tb = op_b == Op::kTranspose;
    const Eigen::Index m = ta ? a.cols() : a.rows();
    const Eigen::Index k = ta ? a.rows() : a.cols();
    const Eigen::Index n = tb ? b.rows() : b.cols();
    DSP_ASSERT((tb ? b.cols() : b.rows()) == k && c.rows() == m && c.cols() == n, "gemm shapes");
    if (m == 0 || n == 0) return;
    if (k == 0) {
      if (!accumulate && part == 0) c.setZero();
      return;
    }
    gemm_bf16_part(m, n, k, a.data(), a.outerStride(), ta, b.data(), b.outerStride(), tb, c.data(), c.outerStride(),
                   accumulate, part, parts);
    return;
#else
    no_bf16_kernel();
#endif
  }
#if defined(__AVX512F__)
  const bool ta = op_a == Op::kTranspose, tb = op_b == Op::kTranspose;
  const Eigen::Index m = ta ? a.cols() : a.rows();
  const Eigen::Index k = ta ? a.rows() : a.cols();
  const Eigen::Index n = tb ? b.rows() : b.cols();
  DSP_ASSERT((tb ? b.cols() : b.rows()) == k && c.rows() == m && c.cols() == n, "gemm shapes");
  if (m == 0 || n == 0) return;
  if (k == 0) {
    if (!accumulate && part == 0) c.setZero();
    return;
  }
  gemm_avx512_part(m, n, k, a.data(), a.outerStride(), ta, b.data(), b.outerStride(), tb, c.data(), c.outerStride(),
                   accumulate, part, parts);
#else
  // Eigen's kernel cannot be split without changing its sums: part 0 does all of it.
  if (part == 0) {
    const ScopedComputeThreads one(1);
    gemm(a, op_a, b, op_b, c, accumulate);
  }
#endif
}

void gemm(const ConstRefRM& a, Op op_a, const ConstRefRM& b, Op op_b, RefRM c, bool accumulate,
          Precision precision) {
  const bool ta = op_a == Op::kTranspose, tb = op_b == Op::kTranspose;
  const Eigen::Index m = ta ? a.cols() : a.rows();
  const Eigen::Index k = ta ? a.rows() : a.cols();
  const Eigen::Index n = tb ? b.rows() : b.cols();
  DSP_ASSERT((tb ? b.cols() : b.rows()) == k && c.rows() == m && c.cols() == n, "gemm shapes");
  if (m == 0 || n == 0) return;
  if (k == 0) {
    if (!accumulate) c.setZero();
    return;
  }
  if (precision == Precision::kBf16) {
#if defined(__AVX512BF16__)
    gemm_bf16(m, n, k, a.data(), a.outerStride(), ta, b.data(), b.outerStride(), tb, c.data(), c.outerStride(),
              accumulate);
    return;
#else
    no_bf16_kernel();
#endif
  }
#if defined(__AVX512F__)
  gemm_avx512(m, n, k, a.data(), a.outerStride(), ta, b.data(), b.outerStride(), tb, c.data(), c.outerStride(),
              accumulate);
#else
  if (!accumulate) c.setZero();
  // The row-major C (m×n) is, in memory, the column-major Cᵀ (n×m) = op(b)ᵀ·op(a)ᵀ; a
  // row-major operand read column-major is its own transpose, hence the storage orders.
  const float* lhs = b.data();
  const float* rhs = a.data();
  const Eigen::Index ls = b.outerStride(), rs = a.outerStride(), cs = c.outerStride();
  if (!tb && !ta) {
    run_colmajor<Eigen::ColMajor, Eigen::ColMajor>(n, m, k, lhs, ls, rhs, rs, c.data(), cs);
  } else if (tb && !ta) {
    run_colmajor<Eigen::RowMajor, Eigen::ColMajor>(n, m, k, lhs, ls, rhs, rs, c.data(), cs);
  } else if (!tb && ta) {
    run_colmajor<Eigen::ColMajor, Eigen::RowMajor>(n, m, k, lhs, ls, rhs, rs, c.data(), cs);
  } else {
    run_colmajor<Eigen::RowMajor, Eigen::RowMajor>(n, m, k, lhs, ls, rhs, rs, c.data(), cs);
  }
#endif
}

void PackedB::pack(const ConstRefRM& b, Op op_b, Precision precision) {
  const bool tb = op_b == Op::kTranspose;
  k_ = tb ? b.cols() : b.rows();
  n_ = tb ? b.rows() : b.cols();
  precision_ = precision;
  if (k_ == 0 || n_ == 0) return;  // nothing to pack; gemm_packed handles the empty product
  if (precision == Precision::kBf16) {
#if defined(__AVX512BF16__)
    // gemm_columns_bf16's panels, one after the other per k block: kp pairs × 32 per panel.
    const Eigen::Index panels = (n_ + kNR - 1) / kNR;
    const Eigen::Index pairs = (k_ + 1) / 2;
    const std::size_t size = static_cast<std::size_t>(pairs * panels * kNR);
    if (data_.size() < size) data_.resize(size);
    auto* packed = reinterpret_cast<uint32_t*>(data_.data());
    const Eigen::Index kc_nominal = nominal_kc_bf16(k_);
    for (Eigen::Index k0 = 0; k0 < k_; k0 += kc_nominal) {
      const Eigen::Index kc = std::min(kc_nominal, k_ - k0);
      const Eigen::Index kp = (kc + 1) / 2;
      for (Eigen::Index p = 0; p < panels; ++p) {
        const Eigen::Index j0 = p * kNR;
        pack_panel_bf16(b.data(), b.outerStride(), tb, k0, j0, kc, std::min<Eigen::Index>(kNR, n_ - j0),
                        packed + ((k0 / 2) * panels + p * kp) * kNR);
      }
    }
    return;
#else
    no_bf16_kernel();
#endif
  }
#if defined(__AVX512F__)
  const Eigen::Index panels = (n_ + kNR - 1) / kNR;
  const std::size_t size = static_cast<std::size_t>(k_ * panels * kNR);
  if (data_.size() < size) data_.resize(size);
  const Eigen::Index kc_nominal = nominal_kc(k_);
  for (Eigen::Index k0 = 0; k0 < k_; k0 += kc_nominal) {
    const Eigen::Index kc = std::min(kc_nominal, k_ - k0);
    for (Eigen::Index p = 0; p < panels; ++p) {
      const Eigen::Index j0 = p * kNR;
      pack_panel(b.data(), b.outerStride(), tb, k0, j0, kc, std::min<Eigen::Index>(kNR, n_ - j0),
                 data_.data() + (k0 * panels + p * kc) * kNR);
    }
  }
#else
  // Eigen's kernel packs internally: keep op(B) itself, row-major k×n.
  const std::size_t size = static_cast<std::size_t>(k_ * n_);
  if (data_.size() < size) data_.resize(size);
  MapRM stored(data_.data(), k_, n_);
  if (tb) {
    stored = b.transpose();
  } else {
    stored = b;
  }
#endif
}

void gemm_packed(const ConstRefRM& a, Op op_a, const PackedB& b, RefRM c, bool accumulate) {
  const bool ta = op_a == Op::kTranspose;
  const Eigen::Index m = ta ? a.cols() : a.rows();
  const Eigen::Index k = ta ? a.rows() : a.cols();
  const Eigen::Index n = b.n();
  DSP_DEMAND(b.k() == k && c.rows() == m && c.cols() == n,
             "gemm_packed: op(a) is " << m << "x" << k << ", B " << b.k() << "x" << b.n() << ", c " << c.rows()
                                      << "x" << c.cols());
  if (m == 0 || n == 0) return;
  if (k == 0) {
    if (!accumulate) c.setZero();
    return;
  }
  if (b.precision() == Precision::kBf16) {
#if defined(__AVX512BF16__)
    const bool worth_it = 2.0 * static_cast<double>(m) * static_cast<double>(n) * static_cast<double>(k) >= kParallelFlops;
    const Eigen::Index panels = (n + kNR - 1) / kNR;
    const auto* packed = reinterpret_cast<const uint32_t*>(b.data());
    for_each_part(worth_it && panels > 1, [&](int part, int parts) {
      const auto [p0, p1] = part_range(panels, part, parts);
      if (p1 > p0) {
        gemm_columns_bf16(p0 * kNR, std::min(n, p1 * kNR), m, n, k, a.data(), a.outerStride(), ta, nullptr, 0, false,
                          packed, c.data(), c.outerStride(), accumulate);
      }
    });
    return;
#else
    no_bf16_kernel();
#endif
  }
#if defined(__AVX512F__)
  const bool worth_it = 2.0 * static_cast<double>(m) * static_cast<double>(n) * static_cast<double>(k) >= kParallelFlops;
  const Eigen::Index panels = (n + kNR - 1) / kNR;
  for_each_part(worth_it && panels > 1, [&](int part, int parts) {
    const auto [p0, p1] = part_range(panels, part, parts);
    if (p1 > p0) {
      gemm_columns(p0 * kNR, std::min(n, p1 * kNR), m, n, k, a.data(), a.outerStride(), ta, nullptr, 0, false,
                   b.data(), c.data(), c.outerStride(), accumulate);
    }
  });
#else
  gemm(a, op_a, ConstMapRM(b.data(), b.k(), b.n()), Op::kNone, c, accumulate);
#endif
}

}  // namespace dspbench::nn
