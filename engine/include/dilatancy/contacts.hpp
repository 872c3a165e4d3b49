#pragma once
// The contact network of a state, read without changing it: for pictures (the paper's Fig. 1)
// and for checks. Forces are those the next step would apply.
#include <cstdint>
#include <vector>

#include "dilatancy/simulation.hpp"

namespace dilatancy {

struct ContactForce {
  std::uint32_t i, j;     // j ≥ n_bulk: a wall disk
  double normal, tangential;  // f_n and f_t along n_ij and t_ij
  bool sliding;
};

std::vector<ContactForce> contact_forces(const State& s, const EffectSet& e,
                                         const StepSettings& settings);

}  // namespace dilatancy
