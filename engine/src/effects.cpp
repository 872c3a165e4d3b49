#include "dilatancy/effects.hpp"

namespace dilatancy {

EffectSet minimal_effects(const ContactParams& contact, const DriveParams& drive, bool walls,
                          bool pressure_control) {
  EffectSet e;
  e.tangential = contact.mu > 0.0 ? TangentialLaw::cundall_strack : TangentialLaw::none;
  e.walls = walls;
  e.pressure = walls && pressure_control;
  e.oscillation = walls && drive.amplitude != 0.0 && drive.omega != 0.0;
  e.body_force = drive.gravity_x != 0.0 || drive.gravity_y != 0.0;
  return e;
}

std::string describe(const EffectSet& e) {
  std::string s = e.tangential == TangentialLaw::cundall_strack ? "cundall_strack" : "frictionless";
  if (e.walls) s += "+walls";
  if (e.pressure) s += "+pressure";
  if (e.oscillation) s += "+oscillation";
  if (e.body_force) s += "+body_force";
  return s;
}

}  // namespace dilatancy
