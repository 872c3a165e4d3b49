#pragma once
// An explicit scene: disks listed one by one, the contact law, the drivers, the duration.
// The paper's protocol is the other kind of run (protocol.hpp); a scene file names one or the
// other. Small scenes (two disks colliding, a disk rolling on a wall) are written by hand.
#include <optional>
#include <vector>

#include "dilatancy/effects.hpp"
#include "dilatancy/simulation.hpp"
#include "dilatancy/state.hpp"

namespace dilatancy {

struct DiskSpec {
  double x = 0, y = 0, vx = 0, vy = 0, spin = 0;
  double diameter = 1;
};

// A bottom and a top row of touching disks (lx / diameter of them per row), as in the paper.
struct WallsSpec {
  double diameter = 1;
  double y_bottom = 0, y_top = 0;
  double damping = 1;                // ξ_d
  std::optional<double> pressure;    // given: the walls move under it (eq. (2)); else fixed
};

struct Scene {
  double lx = 0, ly = 0;             // ly only for the fully periodic box (no walls)
  std::vector<DiskSpec> particles;
  ContactParams contact;
  std::optional<WallsSpec> walls;
  double gamma = 0, frequency = 0;   // oscillatory shear through the walls
  double gravity_x = 0, gravity_y = 0;
  double dt = 0.05;
  long long steps = 0;
  long long sample_every = 0;        // 0: only the final state
  double skin = 0.15;
};

struct SceneSetup {
  State state;
  EffectSet effects;
  StepSettings settings;
};

struct SceneSample {
  long long step = 0;
  double time = 0, phi = 0, kinetic_energy = 0, elastic_energy = 0;
  double momentum_x = 0, momentum_y = 0;
  long long contacts = 0, sliding = 0;
  double pressure_top = 0, pressure_bottom = 0, shear_stress = 0;  // means over the interval
};

struct SceneResult {
  std::vector<SceneSample> samples;
  SceneSetup final;
  double wall_time_s = 0;
};

// Validates every field (InvalidParameter names it, e.g. "particles[3].diameter") and builds
// the state with the smallest effect set the scene calls for.
SceneSetup prepare_scene(const Scene& scene);
// observer: called every observer->every steps (a trajectory, simulation.hpp); not physics.
SceneResult run_scene(const Scene& scene, StepObserver* observer = nullptr);

}  // namespace dilatancy
