#pragma once
// Where a protocol run stands, between two chunks of steps: the phase it is in, and beside each
// phase what that phase has done (protocol_run.cpp runs them; a checkpoint stores all of it,
// checkpoint.hpp). A resumed run starts each phase from its cursor.
#include <cstdint>
#include <vector>

#include "dilatancy/stroboscopic.hpp"

namespace dilatancy {

// 1. Growth between fixed walls: increments of the diameters, then the settling chunk.
struct GrowthCursor {
  int increments_done = 0;  // of kGrowthIncrements (100)
};

// 2. Relaxation under P, window by window.
struct RelaxationCursor {
  double phi_prev = 0;  // the last window's mean φ (NaN before the first)
};

// 3. Oscillatory shear, sample by sample.
struct ShearCursor {
  long long samples_done = 0;
  long long steps_done = 0;
  double time_origin = 0;                 // State::time at the start of the shear (t = 0)
  std::vector<double> fit_t, fit_stress;  // the measured cycles' stress, for G′ and G″
  StroboscopicFrame strobe;               // the bulk at the last cycle's end (empty before)
};

struct ProtocolCursor {
  enum class Phase : std::uint32_t { growth = 0, relaxation = 1, shear = 2 };
  Phase phase = Phase::growth;
  double progress_fraction = 0;    // the fraction reported last (it never decreases)
  std::vector<double> phi_cycles;  // φ at each cycle's end so far (ProtocolProgress)
  GrowthCursor growth;
  RelaxationCursor relaxation;
  ShearCursor shear;
};

}  // namespace dilatancy
