#pragma once
// Advancing a state: the run-level entry point. It picks the compiled stepper for the given
// effect set once, then runs `steps` symplectic-Euler steps of length dt.
#include <cstddef>

#include "dilatancy/drivers/drive_params.hpp"
#include "dilatancy/effects.hpp"
#include "dilatancy/laws/contact_params.hpp"
#include "dilatancy/observables.hpp"
#include "dilatancy/state.hpp"

namespace dilatancy {

struct StepSettings;

// Looks at the state every `every` steps of a run (a trajectory, dump.hpp): advance stops at
// each step that is a multiple of `every` — counted by State::step, so over every phase of a
// run — and calls on_step there (also at the start of a run at step 0). The steps themselves
// are the same bits as without an observer: a chunk split at a frame runs its part before the
// frame without observing, exactly as that step ran inside the chunk.
struct StepObserver {
  long long every = 0;  // ≤ 0: never called
  virtual void on_step(const State& s, const EffectSet& effects, const StepSettings& settings) = 0;
  virtual ~StepObserver() = default;
};

struct StepSettings {
  ContactParams contact;
  DriveParams drive;
  double dt = 0.05;
  double max_overlap = 0.25;  // δ/d_ij beyond this is reported as unstable
  StepObserver* observer = nullptr;  // not physics: who watches the run (none by default)
  // Threads one run's steps use (stepper.hpp, run_team): the same bits for the same count;
  // other counts differ by round-off in the order of some force sums, a chaotic packing then
  // taking another path as a new seed would. Fewer are used for a small bulk.
  int threads = 1;
  // The velocity the dashpots and the tangential spring's growth see (stepper.hpp): true, u =
  // v + (Δt/2) a, the velocity at the time of the positions (the default); false, the stored v
  // of the symplectic Euler step, as the paper's "symplectic Euler method" reads literally
  // (ProtocolParams::damping_velocity, issue 29).
  bool extrapolate_velocity = true;
};

// Runs `steps` steps. Wall readings of every step are added to `sums`; when `observe` is given
// the last step also fills it from the pair loop. Throws UnstableRun when the state stops being
// finite, a kinetic energy blows up (check_kinetic_energy) or an overlap passes
// settings.max_overlap — checked after the chunk, so callers choose how often by its length.
void advance(State& s, const EffectSet& effects, const StepSettings& settings, long long steps,
             StepSums& sums, ContactObservation* observe = nullptr);

// Which form of the pair loop advance uses: `fastest` (the default) is the AVX-512 loop where
// the CPU has AVX-512, else the AVX2 loop where it has AVX2, else the portable one; `avx2`
// takes the AVX2 loop even where AVX-512 would run (to compare them on one machine); `portable`
// forces the portable loop. All compute the same physics and agree to round-off, so tests and
// the benchmarks can check and time each on any machine that has it. Process-wide; set it
// before running.
enum class PairLoop { fastest, avx2, portable };
void set_pair_loop(PairLoop loop);
// The loop advance runs now: "avx512", "avx2" or "portable".
const char* pair_loop_in_use();

// Fewest bulk disks per thread for a run to use a team: below it the barriers cost more than
// the threads save (docs/performance.md, "Threads"), and the run takes one thread, with one thread's bits.
inline constexpr std::size_t kMinDisksPerThread = 1000;

// The threads advance uses: settings.threads, fewer where the bulk is too small for them.
int step_threads(const State& s, const StepSettings& settings);

// Puts wall disks where the walls are (after changing wall fields by hand).
void place_wall_disks(State& s);

}  // namespace dilatancy
