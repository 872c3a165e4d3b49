#pragma once
// The stages of a hand-vectorised pair loop's batch that come between its transposes
// (pair_loop_avx512.cpp, pair_loop_avx2.cpp): from the lane arrays of the pairs' two disks to
// the forces' lane arrays. Always inlined into the loops' target functions, so they are
// vectorised for that target; the transposes, the root and the stores are each target's own.
// Lane arrays fa[field][lane], fb[field][lane]: x, y, ux, uy, radius, spin.
#include "dilatancy/laws/contact_params.hpp"
#include "dilatancy/step/pair_geometry.hpp"

namespace dilatancy {

template <class Contact, bool HasWalls, int B>
struct BatchStages {
  // d = x_a − x_b as a minimum image and |d|², lane by lane.
  [[gnu::always_inline]] static inline void separations(double lx, double half_lx, double ly,
                                                        double half_ly, const double (&fa)[6][B],
                                                        const double (&fb)[6][B], double* dx,
                                                        double* dy, double* r2) {
#pragma omp simd
    for (int l = 0; l < B; ++l)
      r2[l] = pair_separation<HasWalls>(lx, half_lx, ly, half_ly, fa[0][l], fa[1][l], fb[0][l],
                                        fb[1][l], dx[l], dy[l]);
  }

  // Contact::evaluate lane by lane, given r and 1/r: the force on the first disk and f_t. ma,
  // mb: the pairs' inverse masses, read only where Contact::needs_mass (else may be null).
  [[gnu::always_inline]] static inline void contacts(const ContactParams& c, double dt,
                                                     const double (&fa)[6][B],
                                                     const double (&fb)[6][B], const double* dx,
                                                     const double* dy, const double* r2,
                                                     const double* r, const double* inv_r,
                                                     const double* ma, const double* mb,
                                                     double* __restrict history, double* out_x,
                                                     double* out_y, double* out_t) {
#pragma omp simd
    for (int l = 0; l < B; ++l) {
      const double inv_ma = Contact::needs_mass ? ma[l] : 0.0, inv_mb = Contact::needs_mass ? mb[l] : 0.0;
      const auto o = Contact::evaluate(c, dt, dx[l], dy[l], r2[l], r[l], inv_r[l], fa[2][l],
                                       fa[3][l], fa[5][l], fa[4][l], fb[2][l], fb[3][l], fb[5][l],
                                       fb[4][l], inv_ma, inv_mb, history[l]);
      out_x[l] = o.fx;
      out_y[l] = o.fy;
      if constexpr (Contact::friction) out_t[l] = o.ft;
    }
  }
};

}  // namespace dilatancy
