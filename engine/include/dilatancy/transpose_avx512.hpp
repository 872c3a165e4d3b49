#pragma once
// Eight packed particle rows (HotRow, 64 bytes each) to six lane arrays, out[field][lane]
// for x, y, ux, uy, radius, spin: each row is one 512-bit load and the 8×8 block is
// transposed in registers (unpack, two-source permute, 128-bit-lane shuffle), instead of
// gathering 48 scalars. For the AVX-512 form of the pair loop (src/pair_loop_avx512.cpp), which also
// stores its results the other way round (store_pair_forces_avx512) and takes r and 1/r from
// root_and_inverse_avx512.
#include <immintrin.h>

#include <cstdint>

#include "dilatancy/state.hpp"

namespace dilatancy {

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // false positives in gcc 12's own headers
// out[f * Stride + lane]: the lane arrays of a batch of several blocks side by side.
template <int Stride>
[[gnu::target("arch=x86-64-v4"), gnu::always_inline]] inline void transpose_rows_avx512(
    const HotRow* row, const std::uint32_t* idx, double* out) {
  const __m512d r0 = _mm512_load_pd(&row[idx[0]]), r1 = _mm512_load_pd(&row[idx[1]]);
  const __m512d r2 = _mm512_load_pd(&row[idx[2]]), r3 = _mm512_load_pd(&row[idx[3]]);
  const __m512d r4 = _mm512_load_pd(&row[idx[4]]), r5 = _mm512_load_pd(&row[idx[5]]);
  const __m512d r6 = _mm512_load_pd(&row[idx[6]]), r7 = _mm512_load_pd(&row[idx[7]]);
  // Pairs of rows interleaved: t0 = (r0.0 r1.0 r0.2 r1.2 r0.4 r1.4 r0.6 r1.6), and so on.
  const __m512d t0 = _mm512_unpacklo_pd(r0, r1), t1 = _mm512_unpackhi_pd(r0, r1);
  const __m512d t2 = _mm512_unpacklo_pd(r2, r3), t3 = _mm512_unpackhi_pd(r2, r3);
  const __m512d t4 = _mm512_unpacklo_pd(r4, r5), t5 = _mm512_unpackhi_pd(r4, r5);
  const __m512d t6 = _mm512_unpacklo_pd(r6, r7), t7 = _mm512_unpackhi_pd(r6, r7);
  // Four rows: u0 = (r0..3 field 0, r0..3 field 4), u1 = fields 1 and 5, u2 = 2 and 6.
  const __m512i even = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);
  const __m512i odd = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
  const __m512d u0 = _mm512_permutex2var_pd(t0, even, t2), u1 = _mm512_permutex2var_pd(t1, even, t3);
  const __m512d u2 = _mm512_permutex2var_pd(t0, odd, t2), u3 = _mm512_permutex2var_pd(t1, odd, t3);
  const __m512d u4 = _mm512_permutex2var_pd(t4, even, t6), u5 = _mm512_permutex2var_pd(t5, even, t7);
  const __m512d u6 = _mm512_permutex2var_pd(t4, odd, t6), u7 = _mm512_permutex2var_pd(t5, odd, t7);
  // Eight rows: the low halves give fields 0–3, the high halves fields 4–7.
  _mm512_store_pd(out + 0 * Stride, _mm512_shuffle_f64x2(u0, u4, 0x44));
  _mm512_store_pd(out + 1 * Stride, _mm512_shuffle_f64x2(u1, u5, 0x44));
  _mm512_store_pd(out + 2 * Stride, _mm512_shuffle_f64x2(u2, u6, 0x44));
  _mm512_store_pd(out + 3 * Stride, _mm512_shuffle_f64x2(u3, u7, 0x44));
  _mm512_store_pd(out + 4 * Stride, _mm512_shuffle_f64x2(u0, u4, 0xEE));
  _mm512_store_pd(out + 5 * Stride, _mm512_shuffle_f64x2(u1, u5, 0xEE));
}

// Three lane arrays (fx, fy, f_t of eight pairs) to eight PairForce rows {fx, fy, f_t, 0}:
// four 512-bit stores instead of 32 scalar ones (unaligned: the rows are 32-byte aligned).
[[gnu::target("arch=x86-64-v4"), gnu::always_inline]] inline void store_pair_forces_avx512(
    const double* fx, const double* fy, const double* ft, PairForce* out) {
  const __m512d x = _mm512_load_pd(fx), y = _mm512_load_pd(fy), t = _mm512_load_pd(ft);
  const __m512d zero = _mm512_setzero_pd();
  // a = (x0 y0 x2 y2 x4 y4 x6 y6), b = (x1 y1 x3 y3 …), c = (t0 0 t2 0 …), d = (t1 0 t3 0 …)
  const __m512d a = _mm512_unpacklo_pd(x, y), b = _mm512_unpackhi_pd(x, y);
  const __m512d c = _mm512_unpacklo_pd(t, zero), d = _mm512_unpackhi_pd(t, zero);
  // Rows 0 and 2 from a and c (row 0 = a.lane0 c.lane0, row 2 = a.lane1 c.lane1), and so on.
  const __m512i low = _mm512_set_epi64(11, 10, 3, 2, 9, 8, 1, 0);
  const __m512i high = _mm512_set_epi64(15, 14, 7, 6, 13, 12, 5, 4);
  const __m512d rows02 = _mm512_permutex2var_pd(a, low, c), rows13 = _mm512_permutex2var_pd(b, low, d);
  const __m512d rows46 = _mm512_permutex2var_pd(a, high, c), rows57 = _mm512_permutex2var_pd(b, high, d);
  double* o = &out[0].fx;
  _mm512_storeu_pd(o, _mm512_shuffle_f64x2(rows02, rows13, 0x44));       // rows 0, 1
  _mm512_storeu_pd(o + 8, _mm512_shuffle_f64x2(rows02, rows13, 0xEE));   // rows 2, 3
  _mm512_storeu_pd(o + 16, _mm512_shuffle_f64x2(rows46, rows57, 0x44));  // rows 4, 5
  _mm512_storeu_pd(o + 24, _mm512_shuffle_f64x2(rows46, rows57, 0xEE));  // rows 6, 7
}

// r = √r2 and 1/r of eight squared distances (1/r = 1 where r2 = 0, as in the portable loop) without
// the divider: the 14-bit estimate of 1/√r2 refined by two Newton steps
// y ← y (3 − r2 y²)/2 (each squares the relative error: 2^-14 → 2^-27 → below 2^-52), so r and
// 1/r are within a few units in the last place of the correctly rounded values. A vsqrtpd
// and a vdivpd per eight pairs held the pair loop up.
[[gnu::target("arch=x86-64-v4"), gnu::always_inline]] inline void root_and_inverse_avx512(
    const double* r2_in, double* r_out, double* inv_out) {
  const __m512d r2 = _mm512_load_pd(r2_in);
  const __m512d one = _mm512_set1_pd(1.0), half = _mm512_set1_pd(0.5), three = _mm512_set1_pd(3.0);
  const __mmask8 positive = _mm512_cmp_pd_mask(r2, _mm512_setzero_pd(), _CMP_GT_OQ);
  const __m512d x = _mm512_mask_blend_pd(positive, one, r2);  // 1 where r2 = 0
  // The zero-masked form: the plain one starts from _mm512_undefined_pd, which gcc 12 warns of.
  __m512d y = _mm512_maskz_rsqrt14_pd(0xFF, x);
  for (int step = 0; step < 2; ++step) {
    const __m512d xyy = _mm512_mul_pd(_mm512_mul_pd(x, y), y);
    y = _mm512_mul_pd(_mm512_mul_pd(half, y), _mm512_sub_pd(three, xyy));
  }
  _mm512_store_pd(inv_out, y);
  _mm512_store_pd(r_out, _mm512_mul_pd(r2, y));  // 0 where r2 = 0
}
#pragma GCC diagnostic pop

}  // namespace dilatancy
