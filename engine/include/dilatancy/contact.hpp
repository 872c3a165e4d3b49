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

#include "dilatancy/laws/contact_params.hpp"

namespace dilatancy {

template <class NormalModel, class TangentialModel>
struct Contact {
  using Normal = NormalModel;
  using Tangential = TangentialModel;
  static constexpr bool friction = Tangential::history_size > 0;
  static constexpr bool spin = Tangential::needs_spin;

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
  // velocity at the time of the positions (stepper.hpp), w: the spin, r_a, r_b: the radii. The
  // pair's stored spring is read and updated; it is zeroed when the disks are apart.
  // Branch-free: the selects compile to blends, so the pair loops vectorise over pairs.
  [[gnu::always_inline]] static inline Result evaluate(const ContactParams& c, double dt, double dx,
                                                       double dy, double r2, double r,
                                                       double inv_r, double uxa, double uya,
                                                       double wa, double ra, double uxb,
                                                       double uyb, double wb, double rb,
                                                       double& spring) {
    const double rsum = ra + rb;
    const bool touching = r2 <= rsum * rsum;  // Θ(d_ij − r_ij), Θ(0) = 1: eq. (7)
    const double nx = dx * inv_r, ny = dy * inv_r;
    const double dvx = uxa - uxb, dvy = uya - uyb;
    const double fn = touching ? Normal::force(c, rsum - r, dvx * nx + dvy * ny) : 0.0;
    Result out{fn * nx, fn * ny, 0.0, fn, rsum - r, rsum, touching, false};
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

  // The torque on a disk of radius `radius` whose contacts' f_t sum to ft_sum (eq. (6)).
  static inline double torque(double radius, double ft_sum) { return -radius * ft_sum; }

  // Energy stored in a touching contact: the normal spring, then the tangential one.
  static inline double normal_energy(const ContactParams& c, double overlap) {
    return Normal::elastic_energy(c, overlap);
  }
  static inline double tangential_energy(const ContactParams& c, double spring) {
    if constexpr (friction) return Tangential::elastic_energy(c, spring);
    return 0.0;
  }
};

}  // namespace dilatancy
