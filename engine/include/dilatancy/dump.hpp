#pragma once
// Dumps of a state that standard tools read: a Frame captured from the state (every disk with
// its identity, kind, position, velocity, spin, diameter, force and torque; every contact with
// its forces), and writers of the LAMMPS text dump (`dump custom`, for LAMMPS's read_dump and
// OVITO), its contacts as a LAMMPS `dump local`, and VTK XML UnstructuredGrid files (.vtu, a
// .pvd collection for a trajectory; ParaView). JSON is engine/json's business (dump_json,
// frame_from_json); nothing here knows JSON.
//
// Numbers are written in their shortest form that reads back as the same double
// (std::to_chars), so every reader gets exactly the numbers of the JSON dump. Units: d0 = m0 =
// kn = 1 (engine.hpp); LAMMPS's `units lj` with these as its σ, m and ε/σ² (kn = 1).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dilatancy/effects.hpp"
#include "dilatancy/simulation.hpp"
#include "dilatancy/state.hpp"

namespace dilatancy {

// The LAMMPS atom type and the VTU `kind` of a disk.
enum class DiskKind : int { bulk = 1, bottom_wall = 2, top_wall = 3 };
const char* kind_name(DiskKind k);  // "bulk", "bottom_wall", "top_wall"

struct FrameDisk {
  std::uint64_t id = 0;  // 1 + the disk's index when the run started (State::particles.tag)
  DiskKind kind = DiskKind::bulk;
  double x = 0, y = 0;    // x in [0, lx); y in [0, ly) when periodic in y
  double vx = 0, vy = 0;  // the velocity at the time of the positions (u, stepper.hpp)
  double omega = 0;       // spin (z); 0 for wall disks
  double diameter = 0;
  double fx = 0, fy = 0;  // the sum of its contacts' forces (those listed), no body force
  double torque = 0;      // −(d/2) Σ f_t over its contacts (eq. (6))
};

struct FrameContact {
  std::uint32_t i = 0, j = 0;  // indices into Frame::disks (i < j; i is a bulk disk)
  double normal = 0;           // f_n along n_ij (from j to i): positive pushes i and j apart
  double tangential = 0;       // f_t along t_ij = ẑ × n_ij, on i
  bool sliding = false;        // at the Coulomb limit
};

struct Frame {
  long long step = 0;
  double time = 0;
  double lx = 0;            // the period in x: the box is [0, lx)
  double ly = 0;            // with walls: y_top − y_bottom; without: the period in y
  bool periodic_y = false;  // no walls
  bool walls = false;
  double wall_diameter = 0, y_bottom = 0, y_top = 0;  // the wall rows' diameter and heights
  // Bulk disks first (engine order), then the bottom wall's row, then the top's: the engine's
  // particle arrays, so a contact's i and j are engine indices too.
  std::vector<FrameDisk> disks;
  std::vector<FrameContact> contacts;

  std::size_t count(DiskKind k) const;
  // The box as LAMMPS and the pictures bound it: x [0, lx); y [0, ly) when periodic, else from
  // the bottom row's lower edge to the top row's upper edge (y_bottom − d_w/2, y_top + d_w/2).
  double y_lo() const;
  double y_hi() const;
};

// Forces are those the next step would apply (contact_forces); velocities are u.
Frame capture_frame(const State& s, const EffectSet& e, const StepSettings& settings);

enum class DumpFormat { json, lammps, vtu };
std::optional<DumpFormat> parse_dump_format(std::string_view name);  // "json", "lammps", "vtu"
inline constexpr const char* kDumpFormats = "json, lammps or vtu";

// The shortest text that reads back as the same double ("nan", "inf" where not finite).
std::string format_number(double v);

// ---- LAMMPS (text dumps as `dump custom` and `dump local` write them) --------------------
// One frame of `dump custom`, appended to `out`:
//   ITEM: UNITS / lj
//   ITEM: TIME / t
//   ITEM: TIMESTEP / step
//   ITEM: NUMBER OF ATOMS / n
//   ITEM: BOX BOUNDS pp ff pp   (pp pp pp without walls) / 0 lx / y_lo y_hi / -0.5 0.5
//   ITEM: ATOMS id type x y vx vy radius omegaz fx fy tqz
// type: DiskKind (1 bulk, 2 bottom wall, 3 top wall); radius = diameter / 2 (exact). No z
// columns: LAMMPS's read_dump takes no z fields in 2D (`read_dump FILE STEP x y vx vy fx fy
// box yes`), and OVITO reads a dump without one as a 2D system (the columns map to its
// Position, Velocity, Radius, Angular Velocity.Z, Force, Torque.Z). Atoms in Frame order.
// Frames of a trajectory are appended to one file.
void append_lammps_atoms(std::string& out, const Frame& f);
// One frame of the contacts as `dump local`, appended to `out` (same UNITS, TIME, TIMESTEP and
// BOX BOUNDS items), then
//   ITEM: NUMBER OF ENTRIES / m
//   ITEM: ENTRIES index id1 id2 fn ft sliding
// index from 1; id1, id2 the atom ids of i and j; fn, ft as FrameContact; sliding 0 or 1.
void append_lammps_local(std::string& out, const Frame& f);

// ---- VTK XML (ASCII UnstructuredGrid; ParaView, VTK's readers) ---------------------------
// The disks: a point per disk at (x, y, 0), one VTK_VERTEX cell each; point data id (Int64),
// kind (Int32, DiskKind), velocity (3 components), omega, diameter, force (3), torque (Float64);
// field data TimeValue and step.
std::string vtu_disks(const Frame& f);
// The contacts: a VTK_LINE cell per contact between two points of its own, the centre of i
// and the centre of j's nearest periodic image (so a contact across the x seam ends outside
// [0, lx)); cell data id1, id2 (Int64), normal, tangential (Float64), sliding (UInt8).
std::string vtu_contacts(const Frame& f);
// A ParaView collection: each frame's disks as part 0 and contacts as part 1, at its time.
struct PvdEntry {
  double time = 0;
  std::string disks_file, contacts_file;  // relative to the .pvd
};
std::string pvd_collection(const std::vector<PvdEntry>& entries);
// FILE.vtu -> FILE.contacts.vtu; any other name gets ".contacts.vtu" appended.
std::string vtu_contacts_path(const std::string& disks_path);

}  // namespace dilatancy
