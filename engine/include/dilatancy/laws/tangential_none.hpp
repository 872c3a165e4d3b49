#pragma once
// The "none" choice of the tangential slot: frictionless contacts (μ = 0). It needs no history
// and no spin, so the integrator compiles both out.
namespace dilatancy {

struct TangentialNone {
  static constexpr int history_size = 0;
  static constexpr bool needs_spin = false;
};

}  // namespace dilatancy
