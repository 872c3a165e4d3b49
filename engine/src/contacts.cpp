#include "dilatancy/contacts.hpp"

#include <cmath>

#include "dilatancy/laws/normal_linear_dashpot.hpp"
#include "dilatancy/laws/tangential_cundall_strack.hpp"

namespace dilatancy {

std::vector<ContactForce> contact_forces(const State& s, const EffectSet& e,
                                         const StepSettings& settings) {
  std::vector<ContactForce> out;
  const auto& p = s.particles;
  const double lx = s.box.lx, ly = s.box.ly;
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const std::uint32_t i = s.pairs.first[k], j = s.pairs.second[k];
    double dx = p.x[i] - p.x[j];
    dx -= lx * std::nearbyint(dx / lx);
    double dy = p.y[i] - p.y[j];
    if (s.box.periodic_y) dy -= ly * std::nearbyint(dy / ly);
    const double r = std::sqrt(dx * dx + dy * dy);
    const double rsum = p.radius[i] + p.radius[j];
    if (r > rsum || r == 0.0) continue;
    const double nx = dx / r, ny = dy / r;
    const double dvx = p.ux[i] - p.ux[j], dvy = p.uy[i] - p.uy[j];
    ContactForce c{i, j, NormalLinearDashpot::force(settings.contact, rsum - r, dvx * nx + dvy * ny),
                   0.0, false};
    if (e.tangential == TangentialLaw::cundall_strack) {
      const double ct = -dvx * ny + dvy * nx - (p.radius[i] * p.spin[i] + p.radius[j] * p.spin[j]);
      const auto t = TangentialCundallStrack::force(settings.contact, s.pairs.history[k], ct,
                                                    c.normal, settings.dt);
      c.tangential = t.force;
      c.sliding = t.sliding;
    }
    out.push_back(c);
  }
  return out;
}

}  // namespace dilatancy
