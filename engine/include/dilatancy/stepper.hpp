#pragma once
// The compiled stepper: one specialisation per effect set (effects.hpp). Symplectic Euler,
// as in the paper: v ← v + Δt F(x(t), ·)/m, then x(t+Δt) = x(t) + Δt v.
//
// Translational velocity-dependent forces (the dashpots, and the tangential spring's growth)
// are evaluated with the velocity *at the time of the positions*, u(t) = v + (Δt/2) a(t−Δt),
// not with the stored v. In symplectic Euler v is the velocity over the step just taken, i.e.
// at t − Δt/2 (x(t) − x(t−Δt) = Δt v); using it for the damping makes the dissipation first
// order in Δt and, for the strongly damped contacts of the paper (πβ/ω ≈ 6 for a 0.8–0.8
// pair), moves the restitution coefficient by −78 % at Δt = 0.05 and −2 % at Δt = 0.001; with
// u the mean error over entry phases is +3 % and < 0.01 % (tests/test_collision.cpp).
// Conservative forces and the update of x and v are unchanged, so the scheme stays symplectic
// for the undamped system.
//
// Spins are NOT extrapolated. u = v + (Δt/2)a makes the damping a two-step (Adams–Bashforth-2
// like) scheme whose bound for a purely dissipative mode is γΔt < 1 instead of explicit
// Euler's 2. The rotational damping of a small disk is stiff (ξt R²/I = 2ξt/m per contact,
// 4.1 for d = 0.7), and with the spin extrapolated at the paper's Δt = 0.05 most frictional
// contacts of a relaxed packing flipped the sign of f_t every step, held at ±μ|f_n| by the
// Coulomb cap (85 % of 745 contacts at N = 400, μ = 0.5); with the stored spin none did.
//
// Included by simulation.cpp; the benchmark and the pair-loop tests include it too.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "dilatancy/drivers/body_force_constant.hpp"
#include "dilatancy/drivers/body_force_none.hpp"
#include "dilatancy/drivers/oscillation_none.hpp"
#include "dilatancy/drivers/oscillation_sine.hpp"
#include "dilatancy/drivers/pressure_control.hpp"
#include "dilatancy/drivers/pressure_none.hpp"
#include "dilatancy/laws/normal_linear_dashpot.hpp"
#include "dilatancy/laws/tangential_cundall_strack.hpp"
#include "dilatancy/laws/tangential_none.hpp"
#include "dilatancy/neighbor_list.hpp"
#include "dilatancy/observables.hpp"
#include "dilatancy/simulation.hpp"

// The hot loops are compiled for several instruction sets and picked at load time (gcc's
// function multi-versioning), so the default build runs on any x86-64 and still uses AVX-512
// or AVX2 where the machine has them. A native build (-DDILATANCY_NATIVE=ON) needs no clones.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__AVX2__)
#define DILATANCY_HOT_CLONES \
  [[gnu::noinline, gnu::target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")]]
#else
#define DILATANCY_HOT_CLONES [[gnu::noinline]]
#endif

// The pair loop has a hand-transposed AVX-512 form, used where the CPU has AVX-512 (checked
// once at run time) unless set_pair_loop(portable) says otherwise.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define DILATANCY_HAVE_AVX512_PASS 1
#include "dilatancy/transpose_avx512.hpp"
#else
#define DILATANCY_HAVE_AVX512_PASS 0
#endif

namespace dilatancy {

#if DILATANCY_HAVE_AVX512_PASS
inline bool avx512_available() {
  static const bool yes = __builtin_cpu_supports("x86-64-v4");
  return yes;
}
#endif
bool avx512_pair_loop_selected();  // simulation.cpp: available and not set_pair_loop(portable)

template <class Tangential, bool HasWalls, class Pressure, class Oscillation, class BodyForce>
struct Stepper {
  using Normal = NormalLinearDashpot;
  static constexpr bool friction = Tangential::history_size > 0;
  static constexpr bool spin = Tangential::needs_spin;

  static void run(State& s, const StepSettings& set, long long steps, StepSums& sums,
                  ContactObservation* observe) {
    refresh_hot(s, 0, s.n_total());  // callers may have changed the arrays
    // Largest squared displacement since the last build, kept by the integrator so the
    // rebuild test costs no pass of its own (Verlet: rebuild past half the skin).
    const double limit2 = 0.25 * s.pairs.skin * s.pairs.skin;
    double moved2 = needs_rebuild(s) ? 2 * limit2 + 1 : 0.0;
    // The pair loop adds to zeroed rows. The integrator and the walls zero each row as they
    // read it (no pass of its own), except in the last step: the forces of a run's last step
    // are left for the caller (checks, pictures), and cleared here at the next run's start.
    // A rebuild renumbers rows while they are all zero.
    clear_forces(s);
    for (long long n = 0; n < steps; ++n) {
      if (moved2 > limit2) {
        sync_bulk_from_hot(s);  // the build reads (and wraps, and reorders) the flat arrays
        build_pairs(s);
        refresh_hot(s, 0, s.n_total());  // the build wraps positions into the box
      }
      const bool last = n == steps - 1;
      if (observe && last) {
        *observe = ContactObservation{};
        pair_forces_observed(s, set, observe);
      } else {
        pair_forces_fast(s, set);
      }
      moved2 = last ? integrate_bulk<true>(s, set) : integrate_bulk<false>(s, set);
      if constexpr (HasWalls) moved2 = std::max(moved2, move_walls(s, set, sums, last));
      s.time += set.dt;
      ++s.step;
    }
    sync_bulk_from_hot(s);
  }

  // Between rebuilds the integrator keeps the bulk's positions, u and spin in the hot rows
  // only (fewer streams in its loop); the flat arrays are brought up to date before a build
  // and when the run returns, the only times anything else reads them.
  static void sync_bulk_from_hot(State& s) {
    auto& p = s.particles;
    const HotRow* __restrict hot = p.hot.data();
    for (std::size_t i = 0; i < s.n_bulk; ++i) {
      p.x[i] = hot[i].x;
      p.y[i] = hot[i].y;
      p.ux[i] = hot[i].ux;
      p.uy[i] = hot[i].uy;
      if constexpr (spin) p.spin[i] = hot[i].spin;
    }
  }

  static void refresh_hot(State& s, std::size_t from, std::size_t to) {
    auto& p = s.particles;
    for (std::size_t i = from; i < to; ++i) {
      p.hot[i] = HotRow{p.x[i], p.y[i], p.ux[i], p.uy[i], p.radius[i], p.spin[i], p.x_at_build[i], p.y_at_build[i]};
    }
  }

  // The minimum image as two selects (vectorisable without SSE4.1's round): exact while
  // |d| < 1.5 L, which holds because bulk positions are wrapped at each rebuild and move less
  // than half the skin between rebuilds, and wall disks are wrapped as they are placed.
  static inline double minimum_image(double d, double length, double half) {
    d = d > half ? d - length : d;
    return d < -half ? d + length : d;
  }

  // One pair's contact, with both disks' hot fields given: the force on the first disk, the
  // torques on both, and the updated spring. Shared by every form of the pair loop below.
  struct PairOut {
    double fx, fy, ft;  // force on the first disk; f_t along t_ij (torques −(d/2) f_t on both)
    // For the observing loop only; the fast loops ignore them and the compiler drops them.
    double fn, overlap, rsum;
    bool touching, sliding;
  };
  [[gnu::always_inline]] static inline PairOut pair_math(const ContactParams& c, double dt, double lx, double half_lx,
                                  double ly, double half_ly, double xa, double ya, double uxa,
                                  double uya, double wa, double ra, double xb, double yb,
                                  double uxb, double uyb, double wb, double rb, double& spring) {
    double dx, dy;
    const double r2 = pair_separation(lx, half_lx, ly, half_ly, xa, ya, xb, yb, dx, dy);
    const double r = std::sqrt(r2);
    const double inv_r = 1.0 / (r > 0.0 ? r : 1.0);
    return pair_contact(c, dt, dx, dy, r2, r, inv_r, uxa, uya, wa, ra, uxb, uyb, wb, rb, spring);
  }

  // pair_math in two parts, so that the AVX-512 loop can take r and 1/r from its own root.
  [[gnu::always_inline]] static inline double pair_separation(double lx, double half_lx, double ly,
                                                              double half_ly, double xa, double ya,
                                                              double xb, double yb, double& dx,
                                                              double& dy) {
    dx = minimum_image(xa - xb, lx, half_lx);
    dy = ya - yb;
    if constexpr (!HasWalls) dy = minimum_image(dy, ly, half_ly);
    return dx * dx + dy * dy;
  }
  [[gnu::always_inline]] static inline PairOut pair_contact(const ContactParams& c, double dt,
                                                            double dx, double dy, double r2,
                                                            double r, double inv_r, double uxa,
                                                            double uya, double wa, double ra,
                                                            double uxb, double uyb, double wb,
                                                            double rb, double& spring) {
    const double rsum = ra + rb;
    const bool touching = r2 <= rsum * rsum;  // Θ(d_ij − r_ij), Θ(0) = 1
    const double nx = dx * inv_r, ny = dy * inv_r;
    const double dvx = uxa - uxb, dvy = uya - uyb;
    const double fn = touching ? Normal::force(c, rsum - r, dvx * nx + dvy * ny) : 0.0;
    PairOut out{fn * nx, fn * ny, 0.0, fn, rsum - r, rsum, touching, false};
    if constexpr (friction) {
      const double tx = -ny, ty = nx;
      const double ct = dvx * tx + dvy * ty - (ra * wa + rb * wb);
      const auto t = Tangential::force(c, spring, ct, fn, dt);
      const double ft = touching ? t.force : 0.0;
      spring = touching ? t.spring : 0.0;
      out.fx += ft * tx;
      out.fy += ft * ty;
      out.ft = ft;
      out.sliding = touching && t.sliding;
    }
    return out;
  }

  using Vec4 = double __attribute__((vector_size(32)));
  // Pairs per batch of the AVX-512 loop: each stage (gather, geometry, root, contact, store)
  // runs over the whole batch before the next, so the out-of-order core sees four independent
  // blocks of eight at once instead of one long dependent chain (the root's Newton steps, the
  // law's selects). Measured at N = 4000: 8 → 32 took μ = 1 from 14.8 to 13.0 ns per
  // particle-step; 64 gave no more.
  static constexpr int kBatch = 32;

  // Pointers and constants of the pair loop.
  struct PairPass {
    ContactParams c;
    double dt, lx, half_lx, ly, half_ly;
    const HotRow* row;
    const std::uint32_t* first;
    const std::uint32_t* second;
    double* history;
    ForceRow* force;
    std::size_t n_pairs;
  };

  // Adds the results of a block of pairs to their disks (Newton's third law), in list order:
  // (fx, fy, f_t) as one vector to the first disk's "first" half, (−fx, −fy, f_t) to the
  // second disk's "second" half. A flat loop: a loop per first disk would mispredict its exit
  // at nearly every disk (0 to 5 pairs each, at random).
  [[gnu::always_inline]] static inline void add_block(const PairForce* block,
                                                      const std::uint32_t* first,
                                                      const std::uint32_t* second,
                                                      std::size_t count, ForceRow* force) {
    const Vec4 to_second = {-1.0, -1.0, 1.0, 0.0};
    for (std::size_t l = 0; l < count; ++l) {
      Vec4 f, on_first, on_second;
      __builtin_memcpy(&f, &block[l], sizeof f);
      __builtin_memcpy(&on_first, &force[first[l]].fx_first, sizeof on_first);
      __builtin_memcpy(&on_second, &force[second[l]].fx_second, sizeof on_second);
      on_first += f;
      on_second += f * to_second;
      __builtin_memcpy(&force[first[l]].fx_first, &on_first, sizeof on_first);
      __builtin_memcpy(&force[second[l]].fx_second, &on_second, sizeof on_second);
    }
  }

  // The pair loop, portable form, eight pairs at a time: a flat, branch-free loop over the
  // block that the compiler vectorises (gathering the two rows of each pair field by field),
  // its results left in a small buffer that add_block adds to the disks.
  DILATANCY_HOT_CLONES static void pair_blocks(const PairPass& q, std::size_t from) {
    // Members of q read into locals: read through the reference inside the loop they block
    // vectorisation (the stores might alias them, as far as the compiler knows).
    const HotRow* __restrict row = q.row;
    const std::uint32_t* __restrict first = q.first;
    const std::uint32_t* __restrict second = q.second;
    double* __restrict history = q.history;
    const ContactParams c = q.c;
    const double dt = q.dt, lx = q.lx, half_lx = q.half_lx, ly = q.ly, half_ly = q.half_ly;
    alignas(64) PairForce block[8];
    for (std::size_t k0 = from; k0 < q.n_pairs; k0 += 8) {
      const std::size_t count = std::min<std::size_t>(8, q.n_pairs - k0);
#pragma omp simd
      for (std::size_t l = 0; l < count; ++l) {
        const HotRow& a = row[first[k0 + l]];
        const HotRow& b = row[second[k0 + l]];
        const PairOut o = pair_math(c, dt, lx, half_lx, ly, half_ly, a.x, a.y, a.ux, a.uy, a.spin,
                                    a.radius, b.x, b.y, b.ux, b.uy, b.spin, b.radius, history[k0 + l]);
        block[l] = PairForce{o.fx, o.fy, friction ? o.ft : 0.0, 0.0};
      }
      add_block(block, first + k0, second + k0, count, q.force);
    }
  }

#if DILATANCY_HAVE_AVX512_PASS
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // false positives in gcc 12's own headers
  // The pair loop, AVX-512 form, kBatch pairs at a time: each row loaded whole (one 64-byte
  // load) and each 8×8 block transposed in registers, instead of 96 scalar loads and inserts;
  // the results transposed back into rows for add_block. Returns how many pairs it did; the
  // portable loop does the rest.
  [[gnu::target("arch=x86-64-v4"), gnu::noinline]] static std::size_t pair_blocks_avx512(
      const PairPass& q) {
    constexpr int B = kBatch;
    const std::size_t batches = q.n_pairs / B;
    const ContactParams c = q.c;
    const double dt = q.dt, lx = q.lx, half_lx = q.half_lx, ly = q.ly, half_ly = q.half_ly;
    alignas(64) double fa[6][B], fb[6][B];
    alignas(64) double dx[B], dy[B], r2[B], r[B], inv_r[B];
    alignas(64) double out_x[B], out_y[B], out_t[B] = {};
    alignas(64) PairForce block[B];
    for (std::size_t bt = 0; bt < batches; ++bt) {
      const std::size_t k0 = bt * B;
      for (int b = 0; b < B; b += 8) {
        transpose_rows_avx512<B>(q.row, q.first + k0 + b, &fa[0][b]);
        transpose_rows_avx512<B>(q.row, q.second + k0 + b, &fb[0][b]);
      }
      double* __restrict history = q.history + k0;
#pragma omp simd
      for (int l = 0; l < B; ++l)
        r2[l] = pair_separation(lx, half_lx, ly, half_ly, fa[0][l], fa[1][l], fb[0][l], fb[1][l],
                                dx[l], dy[l]);
      for (int b = 0; b < B; b += 8) root_and_inverse_avx512(r2 + b, r + b, inv_r + b);
#pragma omp simd
      for (int l = 0; l < B; ++l) {
        const PairOut o = pair_contact(c, dt, dx[l], dy[l], r2[l], r[l], inv_r[l], fa[2][l],
                                       fa[3][l], fa[5][l], fa[4][l], fb[2][l], fb[3][l], fb[5][l],
                                       fb[4][l], history[l]);
        out_x[l] = o.fx;
        out_y[l] = o.fy;
        if constexpr (friction) out_t[l] = o.ft;
      }
      for (int b = 0; b < B; b += 8) store_pair_forces_avx512(out_x + b, out_y + b, out_t + b, block + b);
      add_block(block, q.first + k0, q.second + k0, B, q.force);
    }
    return batches * B;
  }

#pragma GCC diagnostic pop
#endif

  // The hot loop: for each block of pairs (8 portable, kBatch AVX-512), a flat, branch-free pass that reads the two
  // packed rows of each pair, computes the force and updates the spring (no dependence
  // between pairs, so it vectorises), then the block's results are added to the disks. One
  // loop, not two passes: a pass storing every pair's result for a second pass streamed 32
  // bytes per pair through memory twice and pushed the step's data out of L2.
  DILATANCY_HOT_CLONES static void pair_forces_fast(State& s, const StepSettings& set) {
    PairList& pl = s.pairs;
    const PairPass q{set.contact,     set.dt,           s.box.lx,          0.5 * s.box.lx,
                     s.box.ly,        0.5 * s.box.ly,   s.particles.hot.data(),
                     pl.first.data(), pl.second.data(), pl.history.data(), s.particles.force.data(),
                     pl.size()};
    std::size_t done = 0;
#if DILATANCY_HAVE_AVX512_PASS
    if (avx512_pair_loop_selected()) done = pair_blocks_avx512(q);
#endif
    pair_blocks(q, done);
  }

  static void clear_forces(State& s) {
    for (ForceRow& f : s.particles.force) f = ForceRow{};
  }

  // The step that is observed (the last of a chunk): the same pair_math in a plain scalar
  // loop that also counts contacts, sliding, elastic energy and the largest overlap.
  static void pair_forces_observed(State& s, const StepSettings& set, ContactObservation* obs) {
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
      const HotRow& a = row[i];
      const HotRow& b = row[j];
      const PairOut o = pair_math(c, dt, lx, 0.5 * lx, ly, 0.5 * ly, a.x, a.y, a.ux, a.uy, a.spin,
                                  a.radius, b.x, b.y, b.ux, b.uy, b.spin, b.radius, history[k]);
      // Summed as add_block sums, so the two loops agree to the last bit.
      force[i].fx_first += o.fx;
      force[i].fy_first += o.fy;
      force[j].fx_second -= o.fx;
      force[j].fy_second -= o.fy;
      if constexpr (friction) {
        force[i].ft_first += o.ft;
        force[j].ft_second += o.ft;
      }
      if (!o.touching) continue;
      ++obs->contacts;
      obs->bulk_contacts += (j < n_bulk) ? 1 : 0;
      obs->elastic_energy += Normal::elastic_energy(c, o.overlap);
      obs->max_overlap = std::max(obs->max_overlap, o.overlap / o.rsum);
      if constexpr (friction) {
        obs->sliding += o.sliding ? 1 : 0;
        obs->elastic_energy += Tangential::elastic_energy(c, history[k]);
        obs->max_coulomb_excess =
            std::max(obs->max_coulomb_excess, std::fabs(o.ft) - c.mu * std::fabs(o.fn));
      }
    }
  }

  // A flat loop with no aliasing, so it vectorises. Positions, u and spin are read from and
  // written to the hot rows alone (sync_bulk_from_hot brings the flat arrays up to date).
  // Returns the largest squared displacement of a bulk disk since the last build.
  template <bool KeepForces>
  DILATANCY_HOT_CLONES static double integrate_bulk(State& s, const StepSettings& set) {
    auto& p = s.particles;
    const double dt = set.dt, half = 0.5 * dt;
    const double ax = BodyForce::ax(set.drive), ay = BodyForce::ay(set.drive);
    const std::size_t n = s.n_bulk;
    double* __restrict vx = p.vx.data();
    double* __restrict vy = p.vy.data();
    ForceRow* __restrict force = p.force.data();
    const double* __restrict inv_m = p.inv_mass.data();
    const double* __restrict inv_i = p.inv_inertia.data();
    HotRow* __restrict hot = p.hot.data();
    double moved2 = 0;
#pragma omp simd reduction(max : moved2)
    for (std::size_t i = 0; i < n; ++i) {
      const double accel_x = force[i].fx() * inv_m[i] + ax, accel_y = force[i].fy() * inv_m[i] + ay;
      const double vxi = vx[i] + dt * accel_x, vyi = vy[i] + dt * accel_y;
      const double xi = hot[i].x + dt * vxi, yi = hot[i].y + dt * vyi;
      const double uxi = vxi + half * accel_x, uyi = vyi + half * accel_y;  // u(t+Δt)
      vx[i] = vxi;
      vy[i] = vyi;
      hot[i].x = xi;
      hot[i].y = yi;
      hot[i].ux = uxi;
      hot[i].uy = uyi;
      // T = −(d/2) Σ f_t, eq. (6)
      if constexpr (spin) hot[i].spin += dt * force[i].torque(hot[i].radius) * inv_i[i];
      if constexpr (!KeepForces) force[i] = ForceRow{};
      const double dx = xi - hot[i].x_at_build, dy = yi - hot[i].y_at_build;  // bulk x is not wrapped between builds
      moved2 = std::max(moved2, dx * dx + dy * dy);
    }
    return moved2;
  }

  // Returns the largest squared displacement of a wall disk since the last build.
  [[gnu::noinline]] static double move_walls(State& s, const StepSettings& set, StepSums& sums,
                                             bool keep_forces) {
    auto& p = s.particles;
    Walls& wl = s.walls;
    const std::size_t nb = s.n_bulk, nw = static_cast<std::size_t>(wl.disks_per_wall);
    double fxb = 0, fyb = 0, fxt = 0, fyt = 0;
    for (std::size_t k = 0; k < nw; ++k) {
      fxb += p.force[nb + k].fx();
      fyb += p.force[nb + k].fy();
      fxt += p.force[nb + nw + k].fx();
      fyt += p.force[nb + nw + k].fy();
    }
    if (!keep_forces)
      for (std::size_t k = nb; k < s.n_total(); ++k) p.force[k] = ForceRow{};
    wl.fx_bottom = fxb;
    wl.fy_bottom = fyb;
    wl.fx_top = fxt;
    wl.fy_top = fyt;
    const double l0 = s.box.lx;
    ++sums.steps;
    sums.pressure_top += fyt / l0;
    sums.pressure_bottom += -fyb / l0;
    sums.shear_stress += (fxb - fxt) / (2.0 * l0);

    Pressure::advance(wl, s.box, set.drive, set.dt);
    Oscillation::advance(wl, set.drive, s.time + set.dt);
    place_wall_disks(s);
    refresh_hot(s, nb, s.n_total());
    double moved2 = 0;
    const double lx = s.box.lx, half_lx = 0.5 * lx;
    for (std::size_t k = nb; k < s.n_total(); ++k) {
      // Wall disks are wrapped as they are placed: their displacement is a minimum image.
      const double dx = minimum_image(p.x[k] - p.x_at_build[k], lx, half_lx);
      const double dy = p.y[k] - p.y_at_build[k];
      moved2 = std::max(moved2, dx * dx + dy * dy);
    }
    return moved2;
  }
};

}  // namespace dilatancy
