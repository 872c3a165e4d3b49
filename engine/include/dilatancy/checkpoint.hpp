#pragma once
// Checkpoints of a protocol run (issue 16): everything run_protocol needs to go on bit for bit
// from a point between two chunks of steps, and its binary file format.
//
// File format, version 2 (all integers little-endian, doubles as their IEEE-754 bits, so every
// value comes back exact):
//
//   offset  size  field
//        0     8  magic "DILCKPT\n"
//        8     4  u32 format version (kCheckpointFormatVersion)
//       12     4  u32 reserved, 0
//       16     8  u64 payload length in bytes
//       24     8  u64 FNV-1a 64 of bytes [0, 24) followed by the payload
//       32     …  payload
//
// The payload, in order (str: u32 length + bytes; vec: u64 count + items; bool: u8 0 or 1):
//   engine:     str version, str git_commit, str build_type, str pair_loop ("avx512"/"portable")
//   wall_time:  f64 seconds the run had taken when the checkpoint was written
//   params:     u32 count, then count × (str key, f64 value): every ProtocolParams key
//   cursor:     u32 phase, i32 growth.increments_done, f64 relaxation.phi_prev,
//               i64 shear.samples_done, i64 shear.steps_done, f64 progress_fraction,
//               f64 shear.time_origin, vec<f64> shear.fit_t, vec<f64> shear.fit_stress,
//               vec<f64> phi_cycles, vec<f64> shear.strobe.x, vec<f64> shear.strobe.y,
//               f64 shear.strobe.{lx, y_bottom, height}   (protocol_cursor.hpp)
//   result:     f64 l0, i32 wall_disks, i64 relaxation.steps, bool relaxation.converged,
//               f64 relaxation.{phi0, pressure_top, pressure_bottom, kinetic_energy}, f64 phi0,
//               vec<f64> transient_phi_cycles, vec<f64> phi_cycles,
//               9 × vec<f64> series (time, strain, phi, pressure_top, pressure_bottom,
//               shear_stress, coordination, sliding_fraction, kinetic_energy),
//               vec<f64> stroboscopic_msd_cycles, vec<f64> irreversible_fraction_cycles
//   state:      u64 n_bulk, f64 time, i64 step, f64 box.lx, f64 box.ly, bool box.periodic_y,
//               walls: bool present, i32 disks_per_wall, f64 diameter, mass, damping, y_bottom,
//                 y_top, v_bottom, v_top, x_shift_bottom, x_shift_top, vx_bottom, vx_top,
//                 vec<f64> base_x, f64 fx_bottom, fy_bottom, fx_top, fy_top,
//               particles: u64 n, then 12 arrays of n f64 (x, y, vx, vy, spin, ux, uy, radius,
//                 inv_mass, inv_inertia, x_at_build, y_at_build), n force rows of 8 f64
//                 and vec<u32> tag (each disk's identity; 0 or n of them),
//               pairs: f64 skin, i64 builds, bool sort_spatially, vec<u32> first,
//                 vec<u32> second, vec<f64> history (the tangential springs), vec<u32> begin
// The payload must be consumed exactly. The pair list is stored as it is, in its order, with
// the particles in theirs (sorted in cell order after growth): the pair loop's sums, and so
// the bits, depend on both. The hot rows are a copy of the flat arrays and are rebuilt.
// No random numbers are drawn after the placement, so there is no generator state to keep.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "dilatancy/params.hpp"
#include "dilatancy/protocol.hpp"
#include "dilatancy/protocol_cursor.hpp"
#include "dilatancy/state.hpp"

namespace dilatancy {

inline constexpr char kCheckpointMagic[8] = {'D', 'I', 'L', 'C', 'K', 'P', 'T', '\n'};
// 2: the stroboscopic displacement's reference and cycles (issue 31); 1 is refused.
inline constexpr std::uint32_t kCheckpointFormatVersion = 2;

// A checkpoint that cannot be used: damaged (bad magic, checksum, truncated), of another format
// version, or made by another engine version or with other parameters. what() is the reason.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ProtocolCheckpoint {
  // The engine that wrote it (build_info() when written by run_protocol).
  std::string engine_version, git_commit, build_type, pair_loop;
  double wall_time_s = 0;  // the run's wall time up to the checkpoint
  ProtocolParams params;
  ProtocolCursor cursor;
  ProtocolResult result;   // what is accumulated so far; its final_state is left empty
  State state;

  // "relaxation, step 123456", "shear, cycle 3.5 of 20", "growth, increment 40 of 100"
  std::string where() const;
};

// The file's bytes. Never fails.
std::string encode_checkpoint(const ProtocolCheckpoint& c);

// Throws CheckpointError naming what is wrong: "not a dilatancy checkpoint (bad magic)",
// "truncated: …", "checksum mismatch: …", "format version 7, this engine reads 1", or a payload
// that does not describe a consistent state.
ProtocolCheckpoint decode_checkpoint(std::string_view bytes);

// Throws CheckpointError unless `c` can continue a run of `params` with this engine: the same
// engine version and every parameter equal ("made with mu = 0.5; this run has mu = 1").
// A checkpoint of another git commit or pair loop of the same version is accepted (the pair
// loops agree to round-off only, so the result is then not bit-identical to an uninterrupted
// run on one machine); `note`, when given, receives a sentence saying so, else "".
void check_resumable(const ProtocolCheckpoint& c, const ProtocolParams& params,
                     std::string* note = nullptr);

// Reads and decodes a file (CheckpointError: cannot open, unreadable, or as decode_checkpoint).
ProtocolCheckpoint read_checkpoint_file(const std::string& path);

// Base64 (RFC 4648, with padding) for carrying a checkpoint in JSON (the worker routes).
std::string base64_encode(std::string_view bytes);
// Throws CheckpointError on a character outside the alphabet or a bad length.
std::string base64_decode(std::string_view text);

// The phase's name: "growth", "relaxation", "shear".
const char* phase_name(ProtocolCursor::Phase phase);

// Writes `bytes` to PATH atomically: PATH.tmp, fsync, rename over PATH, fsync of the directory.
// Throws std::runtime_error naming the path and errno's text.
void write_file_atomically(const std::string& path, std::string_view bytes);

}  // namespace dilatancy
