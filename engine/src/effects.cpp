#include "dilatancy/effects.hpp"

#include "dilatancy/laws/laws.hpp"

namespace dilatancy {

EffectSet minimal_effects(const ContactParams& contact, const DriveParams& drive, bool walls,
                          bool pressure_control) {
  EffectSet e;
  e.normal = contact.normal_law;
  e.tangential = with_law(TangentialLaws{}, contact.tangential_law, [&]<class Law>() {
    return Law::needed(contact) ? Law::id : TangentialLaw::none;
  });
  e.walls = walls;
  e.pressure = walls && pressure_control;
  e.oscillation = walls && drive.amplitude != 0.0 && drive.omega != 0.0;
  e.body_force = drive.gravity_x != 0.0 || drive.gravity_y != 0.0;
  return e;
}

std::string describe(const EffectSet& e) {
  std::string s;
  if (e.normal != ContactParams{}.normal_law)
    s = with_law(NormalLaws{}, e.normal, []<class Law>() { return std::string(Law::name) + "+"; });
  s += with_law(TangentialLaws{}, e.tangential, []<class Law>() { return std::string(Law::name); });
  if (e.walls) s += "+walls";
  if (e.pressure) s += "+pressure";
  if (e.oscillation) s += "+oscillation";
  if (e.body_force) s += "+body_force";
  return s;
}

}  // namespace dilatancy
