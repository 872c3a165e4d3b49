#pragma once
// One contact between two disks a and b, from its geometry, velocities and spring to the forces
// and torques on both: the one place the contact physics is composed (HOOMD-blue's pair
// evaluator; MercuryDPM's species made of a normal and a tangential part). Every form of the
// pair loop (portable, AVX-512, observed) and the reference path (contacts.cpp) call it.
//
// Conventions, as in the paper (section 2):
//  * n = (x_a − x_b)/r points from b to a; t = ẑ × n = (−n_y, n_x).
//  * The force on a is F = f_n n + f_t t; on b it is −F (Newton's third law).
//  * f_t acts at the contact point, −r_a n from a's centre and +r_b n from b's, so the torques
//    are T_a = −r_a f_t and T_b = −r_b f_t: the same sign on both (eq. (6)). A disk therefore
//    sums f_t over its contacts, whichever side it is on, and its torque is −r Σ f_t.
//  * The relative velocity of the contact point along t is
//    c_t = (u_a − u_b)·t − (r_a ω_a + r_b ω_b), which the tangential law integrates.
#include <cmath>

#include "dilatancy/laws/contact_geometry.hpp"
#include "dilatancy/laws/contact_params.hpp"

namespace dilatancy {

template <class NormalModel, class TangentialModel>
struct Contact {
  using Normal = NormalModel;
  using Tangential = TangentialModel;
  static constexpr bool friction = Tangential::history_size > 0;
  static constexpr bool spin = Tangential::needs_spin;
  // Whether a law of the contact reads R* or m* (ContactGeometry): the loops then pass the
  // disks' inverse masses, and evaluate computes them; otherwise neither is touched.
  static constexpr bool needs_effective_radius =
      Normal::needs_effective_radius || Tangential::needs_effective_radius;
  static constexpr bool needs_mass = Normal::needs_effective_mass || Tangential::needs_effective_mass;

  // Newton's third law in the pair loops' sums: disk b adds (−fx, −fy) and +f_t.
  static constexpr double second_force_sign = -1.0;
  static constexpr double second_ft_sign = 1.0;

  struct Result {
    double fx, fy, ft;  // the force on a; f_t along t
    // For the observing loop only; the fast loops ignore them and the compiler drops them.
    double fn, overlap, rsum;
    bool touching, sliding;
  };

  // dx, dy: x_a − x_b (a minimum image); r2 = dx² + dy², r = √r2, inv_r = 1/r (1 where r = 0,
  // so that coincident centres give finite zeros instead of NaN). u: the translational
  // velocity at the time of the positions (stepper.hpp), w: the spin, r_a, r_b: the radii,
  // inv_m_a, inv_m_b: the inverse masses (0 for a wall disk; read only where needs_mass). The
  // pair's stored spring is read and updated; it is zeroed when the disks are apart.
  // Branch-free: the selects compile to blends, so the pair loops vectorise over pairs.
  [[gnu::always_inline]] static inline Result evaluate(const ContactParams& c, double dt, double dx,
                                                       double dy, double r2, double r,
                                                       double inv_r, double uxa, double uya,
                                                       double wa, double ra, double uxb,
                                                       double uyb, double wb, double rb,
                                                       double inv_ma, double inv_mb,
                                                       double& spring) {
    const double rsum = ra + rb;
    const bool touching = r2 <= rsum * rsum;  // Θ(d_ij − r_ij), Θ(0) = 1: eq. (7)
    const double nx = dx * inv_r, ny = dy * inv_r;
    const double dvx = uxa - uxb, dvy = uya - uyb;
    if constexpr (needs_effective_radius || needs_mass) {
      ContactGeometry g{rsum - r, dvx * nx + dvy * ny, 0.0, 0.0};
      if constexpr (needs_effective_radius) g.r_eff = ra * rb / rsum;
      if constexpr (needs_mass) g.m_eff = 1.0 / (inv_ma + inv_mb);  // the first disk is bulk: > 0
      const double fn = touching ? Normal::force(c, g) : 0.0;
      Result out{fn * nx, fn * ny, 0.0, fn, rsum - r, rsum, touching, false};
      if constexpr (friction) {
        const double ct = dvx * -ny + dvy * nx - (ra * wa + rb * wb);
        add_tangential(out, Tangential::force(c, g, spring, ct, fn, dt), touching, nx, ny, spring);
      }
      return out;
    } else {
      // The laws that see only δ and v_n (the linear spring-dashpot): this form, as it was
      // before the geometry existed, keeps their bits (gcc contracts it to the same FMAs).
      (void)inv_ma;
      (void)inv_mb;
      const double fn = touching ? Normal::force(c, rsum - r, dvx * nx + dvy * ny) : 0.0;
      Result out{fn * nx, fn * ny, 0.0, fn, rsum - r, rsum, touching, false};
      if constexpr (friction) {
        const double ct = dvx * -ny + dvy * nx - (ra * wa + rb * wb);
        add_tangential(out, Tangential::force(c, spring, ct, fn, dt), touching, nx, ny, spring);
      }
      return out;
    }
  }

  // f_t along t = ẑ × n = (−n_y, n_x) added to the force on a; the spring kept while touching,
  // zeroed when apart.
  template <class TangentialResult>
  [[gnu::always_inline]] static inline void add_tangential(Result& out, const TangentialResult& t, bool touching,
                                                           double nx, double ny, double& spring) {
    const double ft = touching ? t.force : 0.0;
    spring = touching ? t.spring : 0.0;
    out.fx += ft * -ny;
    out.fy += ft * nx;
    out.ft = ft;
    out.sliding = touching && t.sliding;
  }

  // The torque on a disk of radius `radius` whose contacts' f_t sum to ft_sum (eq. (6)).
  static inline double torque(double radius, double ft_sum) { return -radius * ft_sum; }

  // Energy stored in a touching contact: the normal spring, then the tangential one (r_eff:
  // the pair's R*, where the laws need it).
  static inline double normal_energy(const ContactParams& c, double overlap, double r_eff = 0.0) {
    return Normal::elastic_energy(c, ContactGeometry{overlap, 0.0, r_eff, 0.0});
  }
  static inline double tangential_energy(const ContactParams& c, double spring, double overlap = 0.0,
                                         double r_eff = 0.0) {
    if constexpr (friction) return Tangential::elastic_energy(c, ContactGeometry{overlap, 0.0, r_eff, 0.0}, spring);
    return 0.0;
  }
};

}  // namespace dilatancy
