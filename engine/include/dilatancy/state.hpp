#pragma once
// The simulation state as plain data. Hot per-particle fields are flat arrays (structure of
// arrays) so the pair and integration loops stream through memory; cold data sits apart.
//
// Particle indices: [0, n_bulk) are the mobile disks; [n_bulk, n_bulk + n_wall) the bottom
// wall's disks, then [.., n_total) the top wall's. Wall disks sit in the same arrays so the
// pair loop treats every contact alike; the stepper's stages tell them apart by range: the
// bulk integrator moves [0, n_bulk), the walls' motion (step/wall_motion.hpp) the rest.
#include <cstdint>
#include <vector>

namespace dilatancy {

// What the pair loop reads of a particle, packed in one 64-byte row so that a pair costs two
// cache-line gathers instead of twelve scattered loads. Inside a run the rows are the truth
// for the bulk's x, y, u and spin, and the arrays below lag behind; the stepper copies the rows
// back before each neighbour-list build and when the run returns (step/hot_rows.hpp), so
// outside advance() the arrays are current and the rows may be stale.
// The order matters: the frictionless loop reads the first five fields, the frictional one the
// first six, and gcc vectorises the row reads only when the fields read are contiguous.
// The last two fields are the position at the last build, for the integrator's rebuild test.
struct alignas(64) HotRow {
  double x, y, ux, uy, radius, spin, x_at_build, y_at_build;
};

// Force and torque on a particle, accumulated by the pair loop in two halves of one cache
// line: pairs that list the disk first add to the first half, pairs that list it second to
// the second. Apart, the two adds never wait on each other; in one field, a pair (i, i+1)
// followed by a pair (i+1, ·) — common once disks are sorted in cell order — made each add
// wait for the previous store. Each half is (fx, fy, Σ f_t, 0), one vector: f_t is summed
// whichever side of a pair the disk is on, and Contact::torque (contact.hpp) makes the torque.
struct alignas(64) ForceRow {
  double fx_first, fy_first, ft_first, unused_first;
  double fx_second, fy_second, ft_second, unused_second;
  double fx() const { return fx_first + fx_second; }
  double fy() const { return fy_first + fy_second; }
  double ft_sum() const { return ft_first + ft_second; }
};

// One pair's result, as the pair loop hands it from its vectorised part to the disks: the
// force on the first disk and f_t along t_ij. Four doubles, so it moves as one vector.
struct alignas(32) PairForce {
  double fx, fy, ft, zero;
};

struct Particles {
  std::vector<double> x, y, vx, vy, spin;  // spin: z-component of the angular velocity
  // Translational velocities at the time of the positions (stepper.hpp): what the
  // dashpots see.
  std::vector<double> ux, uy;
  std::vector<ForceRow> force;
  std::vector<double> radius;
  std::vector<double> inv_mass, inv_inertia;  // 0 for wall disks (never integrated)
  std::vector<double> x_at_build, y_at_build;  // positions at the last neighbour-list build
  std::vector<HotRow> hot;  // see HotRow
  // Who each row is: the index the disk had when the state was made. The spatial sort
  // renumbers rows (PairList::sort_spatially) and carries the tag along, so a disk keeps its
  // identity across frames of a trajectory (dump.hpp). Bookkeeping only: nothing reads it in
  // the step.
  std::vector<std::uint32_t> tag;

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
};

// Rigid walls made of disk rows (the paper's section 2). The walls' own dynamics live here.
struct Walls {
  bool present = false;
  int disks_per_wall = 0;       // N_w
  double diameter = 1.0;        // d0
  double mass = 0.0;            // m_w = N_w m0
  double damping = 1.0;         // ξ_d
  double y_bottom = 0, y_top = 0;    // heights of the rows, ±L_y/2 in the paper
  double v_bottom = 0, v_top = 0;    // their y velocities
  double x_shift_bottom = 0, x_shift_top = 0;  // x_G^∓(t)
  double vx_bottom = 0, vx_top = 0;
  std::vector<double> base_x;   // x of each disk of a row at zero shift
  // Forces the bulk exerted on each wall in the last step (summed over its disks).
  double fx_bottom = 0, fy_bottom = 0, fx_top = 0, fy_top = 0;
};

// Periodic box: x always periodic with length lx; y periodic only without walls.
struct Box {
  double lx = 0, ly = 0;
  bool periodic_y = false;
};

// Verlet list with skin, compressed by first index (pairs i < j). Tangential history is kept
// beside the pairs, one scalar per pair, and carried across rebuilds.
struct PairList {
  std::vector<std::uint32_t> first, second;
  std::vector<double> history;   // stored tangential spring ξ_t, along the current tangent
  std::vector<std::uint32_t> begin;  // pairs of particle i are [begin[i], begin[i+1])
  double skin = 0.15;
  long long builds = 0;
  // Renumber the bulk disks in cell order at each build, so that neighbours sit close in
  // memory. Off where disk indices mean something to the caller (explicit scenes, growth).
  bool sort_spatially = false;
  std::size_t size() const { return first.size(); }
};

struct State {
  Particles particles;
  Walls walls;
  Box box;
  PairList pairs;
  std::size_t n_bulk = 0;
  double time = 0;
  long long step = 0;
  std::size_t n_total() const { return particles.size(); }
};

}  // namespace dilatancy
