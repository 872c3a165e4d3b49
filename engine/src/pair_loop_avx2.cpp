// The pair loop, AVX2 form (pair_loop.hpp has the portable one and the contract; this is the
// counterpart of pair_loop_avx512.cpp for CPUs with AVX2 and FMA but no AVX-512, issue 19):
// kBatch pairs at a time, each row loaded in two pieces and each 4×4 block transposed in
// registers instead of gathered field by field (transpose_avx2.hpp), the geometry and the
// contact in `omp simd` loops over the batch, the results transposed back into rows for
// add_block. In a translation unit of its own, instantiated for every law of laws.hpp, so the
// rest of the engine compiles no AVX2 code outside its target clones.
//
// Compiled with -fno-trapping-math (engine/CMakeLists.txt): without AVX-512's masked
// arithmetic gcc (12) if-converts a select only if it may compute both arms, and under the
// default -ftrapping-math it will not speculate an FP operation that might raise a flag, so
// the `omp simd` loops stayed scalar and branchy ("control flow in loop"); the same holds for
// the portable loop's x86-64-v3 clone. The option changes no value: IEEE results, no
// reassociation. Results agree with the portable loop to round-off (its scalar x86-64-v3
// clone contracts other multiply-adds), ≤ 1e-15 of the largest force in
// tests/test_pair_loop_avx2.cpp.
#include <cstddef>

#include "dilatancy/contact.hpp"
#include "dilatancy/laws/laws.hpp"
#include "dilatancy/step/batch_stages.hpp"
#include "dilatancy/step/pair_loop.hpp"

#if DILATANCY_HAVE_AVX512_LOOP
#include "dilatancy/transpose_avx2.hpp"
#endif

namespace dilatancy {

#if DILATANCY_HAVE_AVX512_LOOP
namespace {

// Pairs per batch: each stage (gather, geometry, root, contact, store) runs over the whole
// batch before the next, so the out-of-order core sees four independent blocks of four at once
// instead of one long dependent chain (as the AVX-512 loop's 32 are four blocks of eight).
// Batches of 8, 24 and 32 measured within the noise of 16, 64 up to 6 % slower
// (dilatancy-pair-loop-bench on a Zen 3 EPYC).
constexpr int kBatch = 16;

template <class Contact, bool HasWalls, bool Split>
[[gnu::target("arch=x86-64-v3"), gnu::noinline]] std::size_t pair_blocks_avx2(const PairLoopArgs& q) {
  constexpr int B = kBatch;
  const std::size_t batches = q.n_pairs / B;
  const ContactParams c = q.c;
  const double dt = q.dt, lx = q.lx, half_lx = q.half_lx, ly = q.ly, half_ly = q.half_ly;
  // fa[field][lane]: x, y, ux, uy, radius, spin of each pair's first disk; fb of its second.
  // The spin lanes are written only where the law reads them (Contact::spin).
  alignas(64) double fa[6][B], fb[6][B];
  alignas(64) double dx[B], dy[B], r2[B], r[B], inv_r[B];
  alignas(64) double ma[Contact::needs_mass ? B : 1], mb[Contact::needs_mass ? B : 1];  // inverse masses
  alignas(64) double out_x[B], out_y[B], out_t[B] = {};
  alignas(64) PairForce block[B];
  if constexpr (!Contact::spin)
    for (int l = 0; l < B; ++l) fa[5][l] = fb[5][l] = 0.0;  // passed to evaluate, never read
  for (std::size_t bt = 0; bt < batches; ++bt) {
    const std::size_t k0 = bt * B;
    for (int b = 0; b < B; b += 4) {
      transpose_rows_avx2<B, Contact::spin>(q.row, q.first + k0 + b, &fa[0][b]);
      transpose_rows_avx2<B, Contact::spin>(q.row, q.second + k0 + b, &fb[0][b]);
    }
    using Stages = BatchStages<Contact, HasWalls, B>;
    Stages::separations(lx, half_lx, ly, half_ly, fa, fb, dx, dy, r2);
    for (int b = 0; b < B; b += 4) root_and_inverse_avx2(r2 + b, r + b, inv_r + b);
    if constexpr (Contact::needs_mass)
      for (int b = 0; b < B; ++b) {  // a law that needs m* gathers the masses; the others never do
        ma[b] = q.inv_mass[q.first[k0 + b]];
        mb[b] = q.inv_mass[q.second[k0 + b]];
      }
    Stages::contacts(c, dt, fa, fb, dx, dy, r2, r, inv_r, ma, mb, q.history + k0, out_x, out_y, out_t);
    for (int b = 0; b < B; b += 4) store_pair_forces_avx2(out_x + b, out_y + b, out_t + b, block + b);
    PairForces<Contact, HasWalls>::template add_block<Split>(block, q.first + k0, q.second + k0, B,
                                                             q.force, q);
  }
  return batches * B;
}

}  // namespace

VectorPairLoop avx2_pair_loop(NormalLaw normal, TangentialLaw tangential, bool walls, bool split) {
  return with_contact(normal, tangential, [&]<class C>() -> VectorPairLoop {
    if (split) return walls ? &pair_blocks_avx2<C, true, true> : &pair_blocks_avx2<C, false, true>;
    return walls ? &pair_blocks_avx2<C, true, false> : &pair_blocks_avx2<C, false, false>;
  });
}

#else

VectorPairLoop avx2_pair_loop(NormalLaw, TangentialLaw, bool, bool) { return nullptr; }

#endif

}  // namespace dilatancy
