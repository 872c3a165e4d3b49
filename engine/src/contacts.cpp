#include "dilatancy/contacts.hpp"

#include <cmath>

#include "dilatancy/contact.hpp"
#include "dilatancy/errors.hpp"
#include "dilatancy/laws/laws.hpp"

namespace dilatancy {

namespace {

// The state's geometry in a plain form of its own (nearbyint for the minimum image, a
// division for n), so that checks comparing it with the stepper's pair loops test their
// geometry and sums; the contact itself is the stepper's Contact::evaluate.
template <class C>
std::vector<ContactForce> evaluate_all(const State& s, const StepSettings& settings) {
  std::vector<ContactForce> out;
  const auto& p = s.particles;
  const double lx = s.box.lx, ly = s.box.ly;
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const std::uint32_t i = s.pairs.first[k], j = s.pairs.second[k];
    double dx = p.x[i] - p.x[j];
    dx -= lx * std::nearbyint(dx / lx);
    double dy = p.y[i] - p.y[j];
    if (s.box.periodic_y) dy -= ly * std::nearbyint(dy / ly);
    const double r2 = dx * dx + dy * dy, r = std::sqrt(r2);
    if (r > p.radius[i] + p.radius[j] || r == 0.0) continue;
    double spring = C::friction ? s.pairs.history[k] : 0.0;  // a copy: the state stays as it is
    const auto o = C::evaluate(settings.contact, settings.dt, dx, dy, r2, r, 1.0 / r, p.ux[i],
                               p.uy[i], p.spin[i], p.radius[i], p.ux[j], p.uy[j], p.spin[j],
                               p.radius[j], p.inv_mass[i], p.inv_mass[j], spring);
    if (!o.touching) continue;
    out.push_back(ContactForce{i, j, o.fn, o.ft, o.sliding});
  }
  return out;
}

}  // namespace

std::vector<ContactForce> contact_forces(const State& s, const EffectSet& e,
                                         const StepSettings& settings) {
  using Evaluate = std::vector<ContactForce> (*)(const State&, const StepSettings&);
  const Evaluate evaluate =
      with_contact(e.normal, e.tangential, [&]<class C>() -> Evaluate { return &evaluate_all<C>; });
  if (!evaluate) throw InvalidParameter("effects", "names a contact law that laws.hpp does not list");
  return evaluate(s, settings);
}

}  // namespace dilatancy
