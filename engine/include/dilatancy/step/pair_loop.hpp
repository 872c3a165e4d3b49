#pragma once
// The pair loop: every pair of the Verlet list through Contact::evaluate, the results added to
// both disks. Four forms, one physics: the portable loop (every CPU; vectorised by the compiler
// where it may if-convert, which gcc 12 does only for the AVX-512 clone), the
// AVX-512 loop (pair_loop_avx512.cpp; most pairs where the CPU has AVX-512, the portable loop
// doing the rest), its AVX2 counterpart (pair_loop_avx2.cpp, the same way round) and the
// observed loop (a plain scalar loop for the last step of a chunk, which also counts contacts,
// sliding, energy and the largest overlap). The portable and observed loops agree to the last
// bit: the same evaluate, summed in the same order; the hand-vectorised ones take r and 1/r
// their own way and agree to round-off.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "dilatancy/laws/contact_params.hpp"
#include "dilatancy/observables.hpp"
#include "dilatancy/simulation.hpp"
#include "dilatancy/state.hpp"
#include "dilatancy/step/cpu_dispatch.hpp"
#include "dilatancy/step/pair_geometry.hpp"

namespace dilatancy {

// What the fast forms of the pair loop read: the contact coefficients, the box, the rows and
// the list. The loops read the members into locals first: read through the reference inside a
// loop they block vectorisation (the stores might alias them, as far as the compiler knows).
// A pair's push on its second disk that a member of a thread team may not add itself, the disk
// being in another member's range (stepper.hpp): kept in pair order, added after the loop.
struct SpilledForce {
  PairForce force;  // as add_block adds it to the second half
  std::uint32_t disk;
};
using SpillList = std::vector<SpilledForce>;

struct PairLoopArgs {
  ContactParams c;
  double dt, lx, half_lx, ly, half_ly;
  const HotRow* row;
  const std::uint32_t* first;
  const std::uint32_t* second;
  double* history;
  ForceRow* force;
  std::size_t n_pairs;
  // The split loops (Split = true) add to second disks below this index, and to the wall
  // disks in [direct_walls_begin, direct_walls_end) (those no other member touches), and spill
  // the rest.
  std::uint32_t direct_below = 0;
  std::uint32_t direct_walls_begin = 0, direct_walls_end = 0;
  SpillList* spill = nullptr;
  // The disks' inverse masses, in row order (0 for wall disks): read only by contacts whose laws
  // need m* (Contact::needs_mass).
  const double* inv_mass = nullptr;
};

// A hand-vectorised form of the loop for one contact, wall and split choice
// (pair_loop_avx512.cpp, pair_loop_avx2.cpp): does whole batches from the start of the list
// and returns how many pairs it did; the portable loop does the rest.
using VectorPairLoop = std::size_t (*)(const PairLoopArgs&);
// The AVX-512 loop for these laws, or nullptr where the build has none.
VectorPairLoop avx512_pair_loop(NormalLaw normal, TangentialLaw tangential, bool walls,
                                bool split = false);
// The vector loop advance runs (simulation.cpp: set_pair_loop and the CPU choose the AVX-512,
// the AVX2 or no vector loop), for these laws; nullptr: the portable loop does every pair.
VectorPairLoop vector_pair_loop(NormalLaw normal, TangentialLaw tangential, bool walls,
                                bool split = false);
// The AVX2 form of the same loop (pair_loop_avx2.cpp: four-row transposes, for CPUs with
// AVX2 and FMA but no AVX-512; run it only where avx2_available()), the same contract and
// type: whole batches from the start of the list, returning how many pairs it did; nullptr
// where the build has none. It agrees with the portable loop to round-off, not to the bit.
VectorPairLoop avx2_pair_loop(NormalLaw normal, TangentialLaw tangential, bool walls,
                              bool split = false);

template <class Contact, bool HasWalls>
struct PairForces {
  static constexpr bool friction = Contact::friction;
  using Vec4 = double __attribute__((vector_size(32)));

  // Adds the results of a block of pairs to their disks, in list order: (fx, fy, f_t) as one
  // vector to the first disk's "first" half, its third-law image to the second disk's
  // "second" half (ForceRow). A flat loop: a loop per first disk would mispredict its exit at
  // nearly every disk (0 to 5 pairs each, at random).
  // Split: second disks at or past q.direct_below, but for the member's own wall disks, are
  // spilled to q.spill instead.
  template <bool Split>
  [[gnu::always_inline]] static inline void add_block(const PairForce* block,
                                                      const std::uint32_t* first,
                                                      const std::uint32_t* second,
                                                      std::size_t count, ForceRow* force,
                                                      const PairLoopArgs& q) {
    const Vec4 to_second = {Contact::second_force_sign, Contact::second_force_sign,
                            Contact::second_ft_sign, 0.0};
    for (std::size_t l = 0; l < count; ++l) {
      Vec4 f, on_first, on_second;
      __builtin_memcpy(&f, &block[l], sizeof f);
      __builtin_memcpy(&on_first, &force[first[l]].fx_first, sizeof on_first);
      if constexpr (Split) {
        if (second[l] >= q.direct_below &&
            (second[l] < q.direct_walls_begin || second[l] >= q.direct_walls_end)) [[unlikely]] {
          on_first += f;
          __builtin_memcpy(&force[first[l]].fx_first, &on_first, sizeof on_first);
          const Vec4 g = f * to_second;
          SpilledForce out;
          __builtin_memcpy(&out.force, &g, sizeof g);
          out.disk = second[l];
          q.spill->push_back(out);
          continue;
        }
      }
      __builtin_memcpy(&on_second, &force[second[l]].fx_second, sizeof on_second);
      on_first += f;
      on_second += f * to_second;
      __builtin_memcpy(&force[first[l]].fx_first, &on_first, sizeof on_first);
      __builtin_memcpy(&force[second[l]].fx_second, &on_second, sizeof on_second);
    }
  }

  // One pair from its two rows: geometry, then the contact.
  [[gnu::always_inline]] static inline typename Contact::Result pair(
      const ContactParams& c, double dt, double lx, double half_lx, double ly, double half_ly,
      const HotRow& a, const HotRow& b, double inv_ma, double inv_mb, double& spring) {
    double dx, dy;
    const double r2 = pair_separation<HasWalls>(lx, half_lx, ly, half_ly, a.x, a.y, b.x, b.y, dx, dy);
    const double r = std::sqrt(r2);
    const double inv_r = 1.0 / (r > 0.0 ? r : 1.0);
    return Contact::evaluate(c, dt, dx, dy, r2, r, inv_r, a.ux, a.uy, a.spin, a.radius, b.ux, b.uy,
                             b.spin, b.radius, inv_ma, inv_mb, spring);
  }

  // The portable form, eight pairs at a time from pair `from` on: a flat, branch-free loop
  // over the block that the compiler vectorises (gathering the two rows of each pair field by
  // field), its results left in a small buffer that add_block adds to the disks.
  template <bool Split>
  DILATANCY_HOT_CLONES static void portable(const PairLoopArgs& q, std::size_t from) {
    const HotRow* __restrict row = q.row;
    const std::uint32_t* __restrict first = q.first;
    const std::uint32_t* __restrict second = q.second;
    double* __restrict history = q.history;
    const double* __restrict inv_mass = q.inv_mass;
    const ContactParams c = q.c;
    const double dt = q.dt, lx = q.lx, half_lx = q.half_lx, ly = q.ly, half_ly = q.half_ly;
    alignas(64) PairForce block[8];
    for (std::size_t k0 = from; k0 < q.n_pairs; k0 += 8) {
      const std::size_t count = std::min<std::size_t>(8, q.n_pairs - k0);
#pragma omp simd
      for (std::size_t l = 0; l < count; ++l) {
        const double inv_ma = Contact::needs_mass ? inv_mass[first[k0 + l]] : 0.0;
        const double inv_mb = Contact::needs_mass ? inv_mass[second[k0 + l]] : 0.0;
        const auto o = pair(c, dt, lx, half_lx, ly, half_ly, row[first[k0 + l]], row[second[k0 + l]],
                            inv_ma, inv_mb, history[k0 + l]);
        block[l] = PairForce{o.fx, o.fy, friction ? o.ft : 0.0, 0.0};
      }
      add_block<Split>(block, first + k0, second + k0, count, q.force, q);
    }
  }

  // The step's forces, fastest form: one loop, not two passes (a pass storing every pair's
  // result for a second pass streams 32 bytes per pair through memory twice and pushes the
  // step's data out of L2). vector_loop: the hand-vectorised loop to use, or nullptr.
  DILATANCY_HOT_CLONES static void fast(State& s, const StepSettings& set, VectorPairLoop vector_loop) {
    const PairLoopArgs q = args(s, set, 0, s.pairs.size());
    const std::size_t done = vector_loop ? vector_loop(q) : 0;
    portable<false>(q, done);
  }

  static PairLoopArgs args(State& s, const StepSettings& set, std::size_t from, std::size_t to) {
    PairList& pl = s.pairs;
    PairLoopArgs q{set.contact,            set.dt,
                   s.box.lx,               0.5 * s.box.lx,
                   s.box.ly,               0.5 * s.box.ly,
                   s.particles.hot.data(), pl.first.data() + from,
                   pl.second.data() + from, pl.history.data() + from,
                   s.particles.force.data(), to - from};
    q.inv_mass = s.particles.inv_mass.data();
    return q;
  }

  // The observed step: the same evaluate in a plain scalar loop that also fills `obs`.
  static void observed(State& s, const StepSettings& set, ContactObservation* obs) {
    const ContactParams c = set.contact;
    const double dt = set.dt, lx = s.box.lx, ly = s.box.ly;
    const HotRow* row = s.particles.hot.data();
    ForceRow* force = s.particles.force.data();
    const std::uint32_t* first = s.pairs.first.data();
    const std::uint32_t* second = s.pairs.second.data();
    double* history = s.pairs.history.data();
    const std::uint32_t n_bulk = static_cast<std::uint32_t>(s.n_bulk);
    for (std::size_t k = 0; k < s.pairs.size(); ++k) {
      const std::uint32_t i = first[k], j = second[k];
      const double inv_ma = Contact::needs_mass ? s.particles.inv_mass[i] : 0.0;
      const double inv_mb = Contact::needs_mass ? s.particles.inv_mass[j] : 0.0;
      const auto o = pair(c, dt, lx, 0.5 * lx, ly, 0.5 * ly, row[i], row[j], inv_ma, inv_mb, history[k]);
      // Summed as add_block sums, so the loops agree to the last bit.
      force[i].fx_first += o.fx;
      force[i].fy_first += o.fy;
      force[j].fx_second += Contact::second_force_sign * o.fx;
      force[j].fy_second += Contact::second_force_sign * o.fy;
      if constexpr (friction) {
        force[i].ft_first += o.ft;
        force[j].ft_second += Contact::second_ft_sign * o.ft;
      }
      if (!o.touching) continue;
      ++obs->contacts;
      obs->bulk_contacts += (j < n_bulk) ? 1 : 0;
      // R* for the laws that need it (the energies only: the forces had it in evaluate).
      const double r_eff = Contact::needs_effective_radius ? row[i].radius * row[j].radius / o.rsum : 0.0;
      obs->elastic_energy += Contact::normal_energy(c, o.overlap, r_eff);
      obs->max_overlap = std::max(obs->max_overlap, o.overlap / o.rsum);
      if constexpr (friction) {
        obs->sliding += o.sliding ? 1 : 0;
        obs->elastic_energy += Contact::tangential_energy(c, history[k], o.overlap, r_eff);
        obs->max_coulomb_excess = std::max(
            obs->max_coulomb_excess, Contact::Tangential::coulomb_excess(c, o.ft, o.fn));
      }
    }
  }
};

inline void clear_forces(State& s) {
  for (ForceRow& f : s.particles.force) f = ForceRow{};
}

}  // namespace dilatancy
