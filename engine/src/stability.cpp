#include "dilatancy/stability.hpp"

#include <algorithm>
#include <cmath>

namespace dilatancy {

double mode_dt_limit(double stiffness, double damping, double reduced_mass) {
  const double w2 = stiffness / reduced_mass;
  const double beta = damping / (2 * reduced_mass);
  return 2 * (std::sqrt(beta * beta + w2) - beta) / w2;
}

double stable_dt_limit(const ContactParams& c, double d_min, bool friction) {
  const double m = d_min * d_min;  // mass ∝ d², m0 = 1
  const double m_eff = m / 2;      // the pair d_min–d_min
  double limit = mode_dt_limit(c.kn, c.xi_n, m_eff);
  if (friction && c.kt > 0) limit = std::min(limit, mode_dt_limit(c.kt, c.xi_t, m_eff / 3));
  return limit;
}

}  // namespace dilatancy
