#pragma once
// The one adapter between engine types and JSON: scene files and parameter objects in, results,
// dumps and errors out. Every door (CLI, REST) reads and writes JSON through this file only.
//
// Input is strict: unknown keys, wrong types, duplicate keys and missing required keys are
// InvalidParameter errors whose field is the dotted path of the offending value
// ("particles[2].colour", "contact.friction", "protocol.mu"), so a typo never runs silently.
//
// A scene file is one JSON object of either kind:
//
//   protocol scene: {"protocol": {"n": 100, "mu": 0.5, ...}}
//     keys exactly those of protocol_param_specs(); absent keys keep their defaults.
//
//   explicit scene (required: box.lx, particles[].{x,y,diameter}, steps; box.ly without walls):
//     {"box": {"lx": 20, "ly": 20},
//      "particles": [{"x": 1, "y": 2, "vx": 0, "vy": 0, "spin": 0, "diameter": 1}, ...],
//      "contact": {"mu": 0.5, "kt": 0.5, "xi_n": 1, "xi_t": 1},
//      "walls": {"diameter": 1, "y_bottom": -5, "y_top": 5, "damping": 1, "pressure": 0.002},
//      "shear": {"gamma": 0.01, "frequency": 0.001},
//      "gravity": [0, -0.001],
//      "dt": 0.05, "steps": 1000, "sample_every": 10, "skin": 0.15}
//     Absent optional keys take the defaults of dilatancy::Scene. No "walls": a box periodic
//     in x and y (box.ly required, and then the only place ly may appear). "walls" present:
//     walls.y_bottom and walls.y_top required; no walls.pressure means fixed walls.
//
// Either kind may also carry "description": a string for people, ignored by the engine.
// scene_from_json validates fully (it calls prepare_scene once), so a bad file fails when it
// is read rather than when it is run.
#include <cstddef>
#include <exception>
#include <string_view>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "dilatancy/dump.hpp"
#include "dilatancy/params.hpp"
#include "dilatancy/protocol.hpp"
#include "dilatancy/scene.hpp"

namespace dilatancy::json {

inline constexpr std::size_t kMaxTextBytes = std::size_t{256} << 20;  // 256 MiB
inline constexpr int kMaxDepth = 64;

// Parses JSON text, rejecting texts over kMaxTextBytes, nesting deeper than kMaxDepth,
// duplicate keys and numbers too large for a double. Errors are InvalidParameter(`field`, …),
// with the path of the offending value appended where there is one.
nlohmann::json parse(std::string_view text, std::string_view field = "json");

ProtocolParams protocol_params_from_json(const nlohmann::json& j);
nlohmann::json to_json(const ProtocolParams& p);  // every ParamSpec key; integers as integers

Scene scene_from_json(const nlohmann::json& j);  // an explicit scene, validated

using SceneFile = std::variant<ProtocolParams, Scene>;
SceneFile scene_file_from_json(const nlohmann::json& j);

// Results. Numbers that are not finite are written as null, never as numbers.
nlohmann::json to_json(const ProtocolResult& r);
nlohmann::json to_json(const SceneResult& r);
// The keys to_json(ProtocolResult) writes, for the strict reader of a reported result.
const std::vector<std::string>& protocol_result_keys();

// A frame of a state (dump.hpp's Frame; `dilatancy-run --dump`, the stored snapshot of a job),
// every number as the engine has it (the shortest text that reads back as the same double):
//   {"step", "time",
//    "box": {"lx", "ly", "periodic_y"},                              ly: wall separation with walls
//    "particles": {"id", "x", "y", "vx", "vy", "omega", "diameter", "fx", "fy", "torque"},
//                                                                     bulk disks, x in [0, lx)
//    "walls": {"diameter", "y_bottom", "y_top",                       only with walls
//              "bottom": {"id", "x", "y", "vx", "vy", "omega", "fx", "fy", "torque"},
//              "top": {same}},
//    "contacts": [{"i", "j", "normal", "tangential", "sliding", "wall"}, ...]}
// Each group is columns of equal length. id: the disk's identity, 1 + its index when the run
// started (stable over a trajectory; the LAMMPS atom id). vx, vy: the velocity at the time of
// the positions; omega: the spin (0 for wall disks); fx, fy: the sum of the disk's contacts'
// forces, torque −(d/2) Σ f_t (no body force). In a contact, i and j index the engine's
// particle arrays: j < n_bulk is a bulk disk, and for "wall": true j ≥ n_bulk is a wall disk,
// "row" ("bottom" or "top") and "k" (its index in that row's columns) say which. normal: f_n
// along n_ij (positive: repulsive); tangential: f_t along t_ij = ẑ × n_ij, on i. Forces are
// those the next step would apply. Non-finite numbers are null.
nlohmann::json dump_json(const Frame& f);
nlohmann::json dump_json(const State& s, const EffectSet& e, const StepSettings& settings);
// The frame back from dump_json's object (a stored snapshot, for the LAMMPS and VTU writers).
// A key dump_json does not write is refused, naming it; a missing or mistyped value is an InvalidParameter naming its path
// ("particles.vx": a snapshot written before dumps carried velocities); null reads as NaN.
Frame frame_from_json(const nlohmann::json& j);

// {"error": what(), "kind": "invalid_parameter", "field": field or null} for InvalidParameter,
// {"error": what(), "kind": "unstable", "step": N} for UnstableRun, and
// {"error": what(), "kind": "cancelled" | "error"} for anything else.
nlohmann::json error_json(const std::exception& e);

// The engine's provenance: {"version", "git_commit", "build_type"}.
nlohmann::json engine_json();

}  // namespace dilatancy::json
