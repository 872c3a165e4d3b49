#pragma once
// The paper's protocol (section 2): random placement at the final diameters less 0.4 d0
// (0.6, 0.5, 0.4 and 0.3 d0), growth to 1, 0.9, 0.8 and 0.7 d0 (φ_ini) between fixed walls, a
// settling of a quarter of the growth's steps, relaxation under the pressure P to a steady
// state (φ0, RelaxationCriterion), N_ini transient cycles of oscillatory shear, then N_meas
// measured cycles.
#include <functional>
#include <string>
#include <vector>

#include "dilatancy/effects.hpp"
#include "dilatancy/params.hpp"
#include "dilatancy/simulation.hpp"
#include "dilatancy/state.hpp"
#include "dilatancy/protocol_geometry.hpp"
#include "dilatancy/test_hooks.hpp"

namespace dilatancy {

struct ProtocolProgress {
  std::string phase;     // "growth", "relaxation", "shear"
  double cycle = 0;      // shear cycles done (fractional)
  int cycles_total = 0;  // transient + measured
  // Of the whole run, by steps, never decreasing. The relaxation's length is known only at its
  // end: it is counted as 20 criterion windows (or relax_min_steps, if more; relax_max_steps at
  // most) until it runs longer or ends.
  double fraction = 0;
  double phi = 0;
  std::vector<double> phi_cycles;  // φ at the end of each cycle so far
};

// Return false to stop the run (it then throws Cancelled).
using ProgressFn = std::function<bool(const ProtocolProgress&)>;

// Sampled during shear; each value but `phi`, `coordination`, `sliding_fraction` and
// `kinetic_energy` (read at the sample) is a mean over the interval ending at `time`.
struct Series {
  std::vector<double> time;  // since the start of shear
  std::vector<double> strain;  // γ0,eff sin Ωt at `time`
  std::vector<double> phi, pressure_top, pressure_bottom, shear_stress;
  std::vector<double> coordination, sliding_fraction, kinetic_energy;
};

struct Relaxation {
  long long steps = 0;
  bool converged = false;
  double phi0 = 0;
  double pressure_top = 0, pressure_bottom = 0;  // means over the last window
  double kinetic_energy = 0;                     // translational, per disk, at the end
};

struct ProtocolResult {
  ProtocolParams params;
  double l0 = 0;             // box width (periodic in x)
  int wall_disks = 0;        // N_w per wall
  EffectSet shear_effects;   // the specialisation that ran the shear
  Relaxation relaxation;
  double phi0 = 0;
  std::vector<double> transient_phi_cycles;  // φ at Ωt = 2nπ during the transient cycles
  std::vector<double> phi_cycles;            // φ at Ωt = 2nπ, n = 1 … N_meas
  double delta_phi = 0, delta_phi_err = 0;   // mean − φ0, standard error of the mean
  double storage_modulus = 0, loss_modulus = 0;  // NaN without shear
  // The stroboscopic displacement (stroboscopic.hpp), cycle n of the measured ones from the
  // end of cycle n − 1 (the first from the last transient cycle's end, or the shear's start):
  // the bulk disks' mean square non-affine displacement, in d0², and the fraction of them that
  // did not come back within kReturnTolerance; and their means over the measured cycles.
  std::vector<double> stroboscopic_msd_cycles, irreversible_fraction_cycles;
  double stroboscopic_msd = 0, irreversible_fraction = 0;
  Series series;
  long long steps = 0;
  double wall_time_s = 0;
  State final_state;
  StepSettings final_settings;
  int threads = 1;  // the threads the shear ran on (step_threads: fewer for a small bulk)
};

ProtocolResult run_protocol(const ProtocolParams& params, const ProgressFn& progress = {});

// Checkpoints and restart (checkpoint.hpp). A safe point comes after every chunk of steps: each
// growth increment, the settling, each relaxation window, each shear sample. At each one
// `checkpoint_due` is asked; when it says yes, `checkpoint` receives the run's whole state, and
// returns whether to go on (false: the run throws Cancelled right after it). Writing
// checkpoints changes nothing in the run. With `resume` the run goes on from that checkpoint
// (check_resumable first: CheckpointError) and ends with the bits of the uninterrupted run.
struct ProtocolCheckpoint;
struct RunControl {
  ProgressFn progress;
  const ProtocolCheckpoint* resume = nullptr;
  std::function<bool()> checkpoint_due;
  std::function<bool(const ProtocolCheckpoint&)> checkpoint;
  // Called every observer->every steps over the whole run (simulation.hpp): a trajectory.
  StepObserver* observer = nullptr;
  // Threads for the run's steps, growth and relaxation included (StepSettings::threads), in
  // [1, kMaxThreads]. Not a parameter of the physics: the same bits for the same count, other
  // counts within round-off of each other at every step (docs/performance.md, "Threads").
  int threads = 1;
  // Test-only: a hold at a progress fraction, a shortened protocol (test_hooks.hpp). Callers
  // that honour the environment's DILATANCY_TEST_* set it from test_hooks_from_environment().
  TestHooks test;
};
inline constexpr int kMaxThreads = 1024;
ProtocolResult run_protocol(const ProtocolParams& params, const RunControl& control);

// The pressure the walls apply at relaxation step `step` (counted from the relaxation's start,
// fractional for a midpoint): P̂ min(1, step / pressure_ramp_steps), or P̂ without a ramp.
double applied_pressure(const ProtocolParams& params, double step);

// The state after placement (before growth): sizes, box, walls. Exposed for tests.
State make_protocol_state(const ProtocolParams& params);

// The relaxation under P is steady when two consecutive windows of `window_steps` have mean
// area fractions within `phi_change` and both mean wall pressures are within
// `pressure_tolerance` of P. Kinetic energy is reported, not required: frictional packings at
// low P creep slowly, and rattlers keep moving on contacts that carry almost no load.
struct RelaxationCriterion {
  long long window_steps = 10000;
  double phi_change = 1e-5;
  double pressure_tolerance = 0.01;
};

}  // namespace dilatancy
