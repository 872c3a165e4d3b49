// The pair loop, AVX-512 form (pair_loop.hpp has the portable one and the contract): kBatch
// pairs at a time, each row loaded whole (one 64-byte load) and each 8×8 block transposed in
// registers instead of 96 scalar loads and inserts, the results transposed back into rows for
// add_block. In a translation unit of its own, instantiated for every law of laws.hpp, so the
// rest of the engine compiles no AVX-512 code (Box2D's contact_solver.c / solver.c split).
#include <cstddef>

#include "dilatancy/contact.hpp"
#include "dilatancy/laws/laws.hpp"
#include "dilatancy/step/batch_stages.hpp"
#include "dilatancy/step/pair_loop.hpp"

#if DILATANCY_HAVE_AVX512_LOOP
#include "dilatancy/transpose_avx512.hpp"
#endif

namespace dilatancy {

#if DILATANCY_HAVE_AVX512_LOOP
namespace {

// Pairs per batch: each stage (gather, geometry, root, contact, store) runs over the whole
// batch before the next, so the out-of-order core sees four independent blocks of eight at
// once instead of one long dependent chain (the root's Newton steps, the law's selects).
// Measured in docs/performance.md, "Speed".
constexpr int kBatch = 32;

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // false positives in gcc 12's own headers
template <class Contact, bool HasWalls, bool Split>
[[gnu::target("arch=x86-64-v4"), gnu::noinline]] std::size_t pair_blocks_avx512(const PairLoopArgs& q) {
  constexpr int B = kBatch;
  const std::size_t batches = q.n_pairs / B;
  const ContactParams c = q.c;
  const double dt = q.dt, lx = q.lx, half_lx = q.half_lx, ly = q.ly, half_ly = q.half_ly;
  // fa[field][lane]: x, y, ux, uy, radius, spin of each pair's first disk; fb of its second.
  alignas(64) double fa[6][B], fb[6][B];
  alignas(64) double dx[B], dy[B], r2[B], r[B], inv_r[B];
  alignas(64) double ma[Contact::needs_mass ? B : 1], mb[Contact::needs_mass ? B : 1];  // inverse masses
  alignas(64) double out_x[B], out_y[B], out_t[B] = {};
  alignas(64) PairForce block[B];
  for (std::size_t bt = 0; bt < batches; ++bt) {
    const std::size_t k0 = bt * B;
    for (int b = 0; b < B; b += 8) {
      transpose_rows_avx512<B>(q.row, q.first + k0 + b, &fa[0][b]);
      transpose_rows_avx512<B>(q.row, q.second + k0 + b, &fb[0][b]);
    }
    using Stages = BatchStages<Contact, HasWalls, B>;
    Stages::separations(lx, half_lx, ly, half_ly, fa, fb, dx, dy, r2);
    for (int b = 0; b < B; b += 8) root_and_inverse_avx512(r2 + b, r + b, inv_r + b);
    if constexpr (Contact::needs_mass)
      for (int b = 0; b < B; ++b) {  // a law that needs m* gathers the masses; the others never do
        ma[b] = q.inv_mass[q.first[k0 + b]];
        mb[b] = q.inv_mass[q.second[k0 + b]];
      }
    Stages::contacts(c, dt, fa, fb, dx, dy, r2, r, inv_r, ma, mb, q.history + k0, out_x, out_y, out_t);
    for (int b = 0; b < B; b += 8) store_pair_forces_avx512(out_x + b, out_y + b, out_t + b, block + b);
    PairForces<Contact, HasWalls>::template add_block<Split>(block, q.first + k0, q.second + k0, B,
                                                             q.force, q);
  }
  return batches * B;
}
#pragma GCC diagnostic pop

}  // namespace

VectorPairLoop avx512_pair_loop(NormalLaw normal, TangentialLaw tangential, bool walls, bool split) {
  return with_contact(normal, tangential, [&]<class C>() -> VectorPairLoop {
    if (split) return walls ? &pair_blocks_avx512<C, true, true> : &pair_blocks_avx512<C, false, true>;
    return walls ? &pair_blocks_avx512<C, true, false> : &pair_blocks_avx512<C, false, false>;
  });
}

#else

VectorPairLoop avx512_pair_loop(NormalLaw, TangentialLaw, bool, bool) { return nullptr; }

#endif

}  // namespace dilatancy
