#pragma once
// Four packed particle rows (HotRow, 64 bytes each) to lane arrays, out[field][lane] for x, y,
// ux, uy, radius, spin: the AVX2 counterpart of transpose_avx512.hpp, for the AVX2 form of the
// pair loop (src/pair_loop_avx2.cpp), which also stores its results the other way round
// (store_pair_forces_avx2) and takes r and 1/r from root_and_inverse_avx2. Each row's first
// half (x, y, ux, uy) is one 256-bit load and the 4×4 block is transposed in registers
// (unpack, then a 128-bit-lane permute); radius and spin come from two 128-bit loads per pair
// of rows and one unpack each. Instead of 24 scalar loads and inserts per four rows.
#include <immintrin.h>

#include <cstdint>

#include "dilatancy/state.hpp"

namespace dilatancy {

// out[f * Stride + lane]: the lane arrays of a batch of several blocks side by side. Spin:
// whether the spin is read (the frictional laws); without it its lanes are not written.
template <int Stride, bool Spin>
[[gnu::target("arch=x86-64-v3"), gnu::always_inline]] inline void transpose_rows_avx2(
    const HotRow* row, const std::uint32_t* idx, double* out) {
  const double* p0 = &row[idx[0]].x;
  const double* p1 = &row[idx[1]].x;
  const double* p2 = &row[idx[2]].x;
  const double* p3 = &row[idx[3]].x;
  // The first halves: a0 = (x0 y0 ux0 uy0), and so on. Pairs of rows interleaved within each
  // 128-bit lane: t0 = (x0 x1 ux0 ux1), t1 = (y0 y1 uy0 uy1); t2, t3 the same of rows 2, 3.
  const __m256d a0 = _mm256_load_pd(p0), a1 = _mm256_load_pd(p1);
  const __m256d a2 = _mm256_load_pd(p2), a3 = _mm256_load_pd(p3);
  const __m256d t0 = _mm256_unpacklo_pd(a0, a1), t1 = _mm256_unpackhi_pd(a0, a1);
  const __m256d t2 = _mm256_unpacklo_pd(a2, a3), t3 = _mm256_unpackhi_pd(a2, a3);
  // The low 128-bit lanes of a pair give fields 0 and 1, the high ones fields 2 and 3.
  _mm256_store_pd(out + 0 * Stride, _mm256_permute2f128_pd(t0, t2, 0x20));  // x
  _mm256_store_pd(out + 1 * Stride, _mm256_permute2f128_pd(t1, t3, 0x20));  // y
  _mm256_store_pd(out + 2 * Stride, _mm256_permute2f128_pd(t0, t2, 0x31));  // ux
  _mm256_store_pd(out + 3 * Stride, _mm256_permute2f128_pd(t1, t3, 0x31));  // uy
  // Radius and spin, the low quarter of the second halves: 128-bit loads of rows 0 and 2 (1 and
  // 3) joined into one register, b0 = (radius0 spin0 radius2 spin2), then one unpack each.
  const __m256d b0 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_load_pd(p0 + 4)), _mm_load_pd(p2 + 4), 1);
  const __m256d b1 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_load_pd(p1 + 4)), _mm_load_pd(p3 + 4), 1);
  _mm256_store_pd(out + 4 * Stride, _mm256_unpacklo_pd(b0, b1));  // radius
  if constexpr (Spin) _mm256_store_pd(out + 5 * Stride, _mm256_unpackhi_pd(b0, b1));  // spin
}

// Three lane arrays (fx, fy, f_t of four pairs) to four PairForce rows {fx, fy, f_t, 0}: four
// 256-bit stores (whole rows, so that add_block's 256-bit loads of them are forwarded from the
// store buffer; two 128-bit stores per row would not forward to one 256-bit load).
[[gnu::target("arch=x86-64-v3"), gnu::always_inline]] inline void store_pair_forces_avx2(
    const double* fx, const double* fy, const double* ft, PairForce* out) {
  const __m256d x = _mm256_load_pd(fx), y = _mm256_load_pd(fy), t = _mm256_load_pd(ft);
  const __m256d zero = _mm256_setzero_pd();
  // a = (x0 y0 x2 y2), b = (x1 y1 x3 y3), c = (t0 0 t2 0), d = (t1 0 t3 0).
  const __m256d a = _mm256_unpacklo_pd(x, y), b = _mm256_unpackhi_pd(x, y);
  const __m256d c = _mm256_unpacklo_pd(t, zero), d = _mm256_unpackhi_pd(t, zero);
  double* o = &out[0].fx;
  _mm256_store_pd(o + 0, _mm256_permute2f128_pd(a, c, 0x20));   // row 0
  _mm256_store_pd(o + 4, _mm256_permute2f128_pd(b, d, 0x20));   // row 1
  _mm256_store_pd(o + 8, _mm256_permute2f128_pd(a, c, 0x31));   // row 2
  _mm256_store_pd(o + 12, _mm256_permute2f128_pd(b, d, 0x31));  // row 3
}

// r = √r2 and 1/r of four squared distances, as the portable loop takes them (std::sqrt, then
// 1.0 / r with 1 where r = 0, so that coincident centres give finite zeros): vsqrtpd and
// vdivpd, the same correctly rounded values. A divider-free form (the 12-bit vrsqrtps estimate
// of r2 rounded to float, or the integer-shift estimate, refined by three or four Newton steps
// to within 2 ulp) ran the frictional loop 4–6 % slower and the frictionless one no more than
// 2 % faster (dilatancy-pair-loop-bench on a Zen 3 EPYC): unlike the AVX-512 loop, this one is
// not held up by the divider.
[[gnu::target("arch=x86-64-v3"), gnu::always_inline]] inline void root_and_inverse_avx2(
    const double* r2_in, double* r_out, double* inv_out) {
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d r = _mm256_sqrt_pd(_mm256_load_pd(r2_in));
  const __m256d positive = _mm256_cmp_pd(r, _mm256_setzero_pd(), _CMP_GT_OQ);
  _mm256_store_pd(r_out, r);
  _mm256_store_pd(inv_out, _mm256_div_pd(one, _mm256_blendv_pd(one, r, positive)));
}

}  // namespace dilatancy
