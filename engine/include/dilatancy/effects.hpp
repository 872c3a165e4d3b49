#pragma once
// Which effects a run simulates. The choice is made once per run (`minimal_effects`) and
// selects one compiled specialisation of the stepper, so an absent effect costs nothing in the
// inner loops: no virtual calls and no per-contact flag branches.
#include <string>

#include "dilatancy/drivers/drive_params.hpp"
#include "dilatancy/laws/contact_params.hpp"
#include "dilatancy/laws/law_ids.hpp"

namespace dilatancy {

struct EffectSet {
  NormalLaw normal = NormalLaw::linear_dashpot;
  TangentialLaw tangential = TangentialLaw::none;
  bool walls = false;        // particle walls; without them the box is periodic in y too
  bool pressure = false;     // walls move under constant pressure (eq. (2))
  bool oscillation = false;  // walls shear sideways, x_G^± = ±A sin Ωt
  bool body_force = false;   // constant body acceleration

  bool operator==(const EffectSet&) const = default;
};

// The smallest set that reproduces the given values: the contact's laws (ContactParams), each
// replaced by its slot's none law where the law says it is not needed (friction when μ = 0),
// the drive only when its amplitude is non-zero, and so on. A caller may pass a larger set (the general path);
// the results are then the same up to round-off (tests check it).
EffectSet minimal_effects(const ContactParams& contact, const DriveParams& drive, bool walls,
                          bool pressure_control);

// The laws' names joined by '+', e.g. "cundall_strack+walls+pressure+oscillation"; the normal
// law is named only when it is not the default (ContactParams: the paper's), so the words of
// runs stored before the normal slot existed still mean the same.
std::string describe(const EffectSet& e);

}  // namespace dilatancy
