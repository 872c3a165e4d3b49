#include "dilatancy/stability.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>

#include "dilatancy/errors.hpp"
#include "dilatancy/laws/laws.hpp"

namespace dilatancy {

namespace {

using Step = std::function<Eigen::VectorXd(const Eigen::VectorXd&, double dt)>;

double spectral_radius(const Step& step, int dim, double dt) {
  Eigen::MatrixXd m(dim, dim);
  for (int c = 0; c < dim; ++c) m.col(c) = step(Eigen::VectorXd::Unit(dim, c), dt);
  return m.eigenvalues().cwiseAbs().maxCoeff();
}

// The first Δt at which the spectral radius exceeds 1: scan upward, then bisect.
double first_unstable_dt(const Step& step, int dim, double scale) {
  const double tol = 1e-12;
  double lo = 0, hi = 0;
  for (double dt = scale * 1e-3;; dt *= 1.02) {
    if (spectral_radius(step, dim, dt) > 1 + tol) {
      hi = dt;
      break;
    }
    lo = dt;
    if (dt > 1e3 * scale) return dt;
  }
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (spectral_radius(step, dim, mid) > 1 + tol ? hi : lo) = mid;
  }
  return lo;
}

struct LinearisedContact {
  LinearisedLaw normal, tangential;
};

// The d_min–d_min pair's laws about `overlap`: two disks of mass d_min², R* = d_min/4,
// m* = d_min²/2, at rest relative to each other.
LinearisedContact linearise(const ContactParams& c, double d_min, bool friction, double overlap) {
  const ContactGeometry g{overlap, 0.0, d_min / 4, d_min * d_min / 2};
  const TangentialLaw tangential = friction ? c.tangential_law : TangentialLaw::none;
  bool listed = false;
  LinearisedContact out{};
  with_contact(c.normal_law, tangential, [&]<class C>() {
    out = {C::Normal::linearised(c, g), C::Tangential::linearised(c, g)};
    listed = true;
  });
  if (!listed)
    throw InvalidParameter("normal_law", std::string("the normal law ") +
                                             with_law(NormalLaws{}, c.normal_law, []<class L>() { return L::name; }) +
                                             " does not pair with the tangential law " +
                                             with_law(TangentialLaws{}, tangential, []<class L>() { return L::name; }));
  return out;
}

}  // namespace

double normal_mode_dt_limit(double k, double xi, double m) {
  // State: (s, c, c_prev). u = c + (c − c_prev)/2; f = −k s − ξ u; c' = c + Δt f/m; s' = s + Δt c'.
  const Step step = [=](const Eigen::VectorXd& x, double dt) {
    const double u = x(1) + 0.5 * (x(1) - x(2));
    const double f = -k * x(0) - xi * u;
    const double c = x(1) + dt * f / m;
    Eigen::VectorXd y(3);
    y << x(0) + dt * c, c, x(1);
    return y;
  };
  return first_unstable_dt(step, 3, std::sqrt(m / k));
}

double tangential_mode_dt_limit(double k, double xi, double m_eff) {
  // State: (ξ, a, a_prev, b): spring, translational and rotational parts of the slip velocity.
  // c = a + (a − a_prev)/2 + b; ξ' = ξ + Δt c; f = −k ξ' − ξt c; a' = a + Δt f/m_eff;
  // b' = b + Δt 2f/m_eff.
  const Step step = [=](const Eigen::VectorXd& x, double dt) {
    const double c = x(1) + 0.5 * (x(1) - x(2)) + x(3);
    const double spring = x(0) + dt * c;
    const double f = -k * spring - xi * c;
    Eigen::VectorXd y(4);
    y << spring, x(1) + dt * f / m_eff, x(1), x(3) + dt * 2 * f / m_eff;
    return y;
  };
  return first_unstable_dt(step, 4, std::sqrt(m_eff / (3 * k)));
}

double stable_dt_limit(const ContactParams& c, double d_min, bool friction, double overlap) {
  const double m = d_min * d_min;  // mass ∝ d², m0 = 1
  const double m_eff = m / 2;      // the pair d_min–d_min
  const LinearisedContact law = linearise(c, d_min, friction, overlap);
  double limit = normal_mode_dt_limit(law.normal.stiffness, law.normal.damping, m_eff);
  if (law.tangential.stiffness > 0)
    limit = std::min(limit, tangential_mode_dt_limit(law.tangential.stiffness, law.tangential.damping, m_eff));
  return limit;
}

double scene_dt_limit(const ContactParams& c, double d_min, bool friction, double overlap) {
  return kSceneSafety * stable_dt_limit(c, d_min, friction, overlap);
}

double packing_dt_limit(const ContactParams& c, double d_min, bool friction, int contacts, double overlap) {
  const double m = d_min * d_min;
  const double z = contacts;
  const LinearisedContact law = linearise(c, d_min, friction, overlap);
  double limit = normal_mode_dt_limit(z * law.normal.stiffness, z * law.normal.damping, m);
  if (law.tangential.stiffness > 0)
    limit = std::min(limit,
                     tangential_mode_dt_limit(z * law.tangential.stiffness, z * law.tangential.damping, m));
  return kPackingSafety * limit;
}

double packing_reference_overlap(const ContactParams& c, double d_min, double pressure) {
  const double force = kPackingForceFactor * pressure;  // × d0 = 1
  return with_law(NormalLaws{}, c.normal_law,
                  [&]<class Law>() { return Law::overlap_at_force(c, d_min / 4, force); });
}

}  // namespace dilatancy
