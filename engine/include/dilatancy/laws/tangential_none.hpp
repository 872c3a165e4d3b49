#pragma once
// The "none" choice of the tangential slot: frictionless contacts (μ = 0). It needs no history
// and no spin, so the integrator compiles both out.
#include "dilatancy/laws/contact_geometry.hpp"
#include "dilatancy/laws/contact_params.hpp"
#include "dilatancy/laws/law_ids.hpp"

namespace dilatancy {

struct TangentialNone {
  static constexpr TangentialLaw id = TangentialLaw::none;
  static constexpr const char* name = "frictionless";
  static constexpr int history_size = 0;
  static constexpr bool needs_spin = false;
  static constexpr bool needs_effective_radius = false;
  static constexpr bool needs_effective_mass = false;
  static constexpr bool needed(const ContactParams&) { return false; }
  static inline LinearisedLaw linearised(const ContactParams&, const ContactGeometry&) { return {0.0, 0.0}; }
};

}  // namespace dilatancy
