#include "dilatancy/protocol.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>
#include <limits>
#include <numbers>

#include "dilatancy/checkpoint.hpp"
#include "dilatancy/errors.hpp"
#include "dilatancy/moduli.hpp"
#include "dilatancy/neighbor_list.hpp"
#include "dilatancy/placement.hpp"
#include "dilatancy/step/team.hpp"
#include "dilatancy/test_hooks.hpp"
#include "dilatancy/version.hpp"

namespace dilatancy {

namespace {

constexpr double kDiameters[4] = {1.0, 0.9, 0.8, 0.7};  // d0, 0.9 d0, 0.8 d0, 0.7 d0
constexpr int kGrowthIncrements = 100;
constexpr long long kRampStride = 100;  // steps a ramped pressure is held (pressure_ramp_steps)

// The paper places disks at 0.6, 0.5, 0.4 and 0.3 d0 — the final sizes minus 0.4 d0 — and
// grows them to 1, 0.9, 0.8, 0.7 d0. Growth is linear in that offset.
double placement_diameter(double final_d, double progress) {
  return final_d - 0.4 * (1.0 - progress);
}

void set_growth(State& s, const std::vector<double>& final_d, double progress) {
  for (std::size_t i = 0; i < s.n_bulk; ++i)
    s.particles.radius[i] = 0.5 * placement_diameter(final_d[i], progress);
}

// The frictionless pair loop neither reads nor writes the tangential springs.
void clear_springs(State& s) { std::fill(s.pairs.history.begin(), s.pairs.history.end(), 0.0); }

void call_progress(const ProgressFn& progress, const ProtocolProgress& p) {
  if (progress && !progress(p)) throw Cancelled();
}

bool file_exists(const std::string& path) {
  std::error_code ec;
  return std::filesystem::exists(path, ec);
}

// The test-only hold (test_hooks.hpp), at a safe point after its checkpoint (if any): waits
// until the release file exists, or a stop: the progress callback says stop (Cancelled), or a
// checkpoint that comes due says stop when written (a signal, a worker's final checkpoint:
// `write_due` throws). A periodic checkpoint that comes due is written and the hold goes on.
template <class WriteDue>
void hold_for_test(const RunControl& control, const ProtocolCheckpoint& ck, bool checkpoint_written,
                   const WriteDue& write_due) {
  const TestHooks& t = control.test;
  std::fprintf(stderr, "test hold: held at %s (fraction %.4f)%s; %s\n", ck.where().c_str(),
               ck.cursor.progress_fraction, checkpoint_written ? " after a checkpoint" : "",
               t.hold_release_file.empty() ? "until stopped"
                                           : ("until " + t.hold_release_file + " exists").c_str());
  std::fflush(stderr);
  ProtocolProgress still;
  still.phase = phase_name(ck.cursor.phase);
  still.fraction = ck.cursor.progress_fraction;
  still.phi = area_fraction(ck.state);
  still.cycles_total = ck.params.transient_cycles + ck.params.measured_cycles;
  still.cycle = ck.cursor.shear_samples_done / static_cast<double>(ck.params.samples_per_cycle);
  still.phi_cycles = ck.cursor.phi_cycles;
  for (;;) {
    if (!t.hold_release_file.empty() && file_exists(t.hold_release_file)) break;
    call_progress(control.progress, still);
    if (control.checkpoint_due && control.checkpoint && control.checkpoint_due()) write_due();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::fprintf(stderr, "test hold: released\n");
  std::fflush(stderr);
}

}  // namespace

int protocol_wall_disks(int n, double phi_ini) {
  double area = 0;  // N/4 disks of each size
  for (double d : kDiameters) area += (n / 4) * std::numbers::pi * d * d / 4.0;
  // L0 = N_w d0: the wall disks touch, giving a rough wall; N_w is chosen so the box is about
  // square at φ_ini (L_y ≈ L0), and at least 4 so the periodic cell list has room.
  return std::max(4, static_cast<int>(std::lround(std::sqrt(area / phi_ini))));
}

double protocol_box_height(double bulk_area, int n_wall, double phi_ini, int region) {
  const double d0 = 1.0, l0 = n_wall * d0;
  switch (region) {
    case 1: return bulk_area / (phi_ini * l0);
    case 2: return bulk_area / (phi_ini * l0) + d0;  // the walls' inner edges are d0/2 inside
    default: return (bulk_area + n_wall * std::numbers::pi * d0 * d0 / 4.0) / (phi_ini * l0);  // eq. (10)
  }
}

double applied_pressure(const ProtocolParams& prm, double step) {
  if (prm.pressure_ramp_steps <= 0) return prm.pressure;
  return prm.pressure * std::clamp(step / static_cast<double>(prm.pressure_ramp_steps), 0.0, 1.0);
}

State make_protocol_state(const ProtocolParams& prm) {
  validate(prm);
  State s;
  const std::size_t n = static_cast<std::size_t>(prm.n);
  s.n_bulk = n;
  double area = 0;
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) {
    d[i] = kDiameters[(4 * i) / n];  // N/4 disks of each size
    area += std::numbers::pi * d[i] * d[i] / 4.0;
  }
  const double d0 = 1.0;
  const int n_wall = protocol_wall_disks(prm.n, prm.phi_ini);
  const double l0 = n_wall * d0;
  const double ly = protocol_box_height(area, n_wall, prm.phi_ini, prm.phi_ini_region);

  s.box.lx = l0;
  s.box.ly = ly;
  s.box.periodic_y = false;
  Walls& w = s.walls;
  w.present = true;
  w.disks_per_wall = n_wall;
  w.diameter = d0;
  w.mass = n_wall * 1.0;  // m_w = N_w m0
  w.damping = prm.wall_damping;  // ξ_d of eq. (2); the paper's ξ_d = ξ_n = 1
  w.y_bottom = -ly / 2;
  w.y_top = ly / 2;
  w.base_x.resize(n_wall);
  for (int k = 0; k < n_wall; ++k) w.base_x[k] = (k + 0.5) * d0;

  auto& p = s.particles;
  p.resize(n + 2 * static_cast<std::size_t>(n_wall));
  for (std::size_t i = 0; i < n; ++i) {
    const double m = d[i] * d[i];  // mass ∝ d², m0 = 1
    p.inv_mass[i] = 1.0 / m;
    p.inv_inertia[i] = 8.0 / (m * d[i] * d[i]);  // I = m d²/8
  }
  for (std::size_t k = n; k < p.size(); ++k) p.radius[k] = d0 / 2;

  std::vector<double> start_r(n);
  for (std::size_t i = 0; i < n; ++i) start_r[i] = 0.5 * placement_diameter(d[i], 0.0);
  Random rng(static_cast<std::uint64_t>(prm.seed));
  std::vector<double> x, y;
  place_random(start_r, l0, w.y_bottom + d0 / 2, w.y_top - d0 / 2, rng, x, y);
  for (std::size_t i = 0; i < n; ++i) {
    p.x[i] = x[i];
    p.y[i] = y[i];
    p.radius[i] = start_r[i];
  }
  s.pairs.skin = prm.skin;
  place_wall_disks(s);
  return s;
}

ProtocolResult run_protocol(const ProtocolParams& prm, const ProgressFn& progress) {
  RunControl control;
  control.progress = progress;
  return run_protocol(prm, control);
}

// The run's whole state lives in one ProtocolCheckpoint, so that any safe point can hand it out
// as it is; a resumed run starts from a copy and skips what its cursor says is done.
ProtocolResult run_protocol(const ProtocolParams& params, const RunControl& control) {
  const auto t_start = std::chrono::steady_clock::now();
  validate(params);
  // The step counts the run uses: the parameters' own but under the test-only shortening
  // (test_hooks.hpp), which the checkpoint and the result do not record as parameters.
  const ProtocolParams prm = shortened_for_test(params, control.test.shorten);
  const ProgressFn& progress = control.progress;
  ProtocolCheckpoint ck;
  if (control.resume) {
    check_resumable(*control.resume, params);
    ck = *control.resume;
  } else {
    ck.params = params;
    ck.result.params = params;
    ck.state = make_protocol_state(params);  // placement only: no step count
    ck.result.l0 = ck.state.box.lx;
    ck.result.wall_disks = ck.state.walls.disks_per_wall;
    ck.cursor.relax_phi_prev = std::numeric_limits<double>::quiet_NaN();
  }
  {
    const BuildInfo& b = build_info();
    ck.engine_version = b.version;
    ck.git_commit = b.git_commit;
    ck.build_type = b.build_type;
    ck.pair_loop = pair_loop_in_use();
  }
  const double wall_before = ck.wall_time_s;
  const auto elapsed = [&] {
    return wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  };
  State& s = ck.state;
  ProtocolResult& res = ck.result;
  ProtocolCursor& cur = ck.cursor;
  const auto write_checkpoint = [&] {
    ck.wall_time_s = elapsed();
    if (!control.checkpoint(ck)) throw Cancelled();
  };
  // A resumed run past the hold does not hold again (its earlier attempt held there).
  bool hold_ahead = control.test.hold_at > 0 && cur.progress_fraction < control.test.hold_at;
  const auto safe_point = [&] {
    if (hold_ahead && cur.progress_fraction >= control.test.hold_at) {
      hold_ahead = false;
      const bool checkpoints = control.checkpoint_due && control.checkpoint;
      if (checkpoints) write_checkpoint();
      hold_for_test(control, ck, checkpoints, write_checkpoint);
    }
    if (!control.checkpoint_due || !control.checkpoint || !control.checkpoint_due()) return;
    write_checkpoint();
  };
  std::vector<double> final_d(s.n_bulk);  // read during growth only, before any reordering
  for (std::size_t i = 0; i < s.n_bulk; ++i)
    final_d[i] = kDiameters[(4 * i) / s.n_bulk];

  StepSettings set;
  set.dt = prm.dt;
  set.contact = protocol_contact(prm);  // the laws, their coefficients and μ
  set.max_overlap = prm.max_overlap;
  set.drive.pressure = prm.pressure;
  set.extrapolate_velocity = prm.damping_velocity == 0;
  set.observer = control.observer;  // a trajectory's frames (dump.hpp); not physics
  if (control.threads < 1 || control.threads > kMaxThreads)
    throw InvalidParameter("threads", "must be an integer in [1, " + std::to_string(kMaxThreads) +
                                          "], got " + std::to_string(control.threads));
  set.threads = control.threads;
  StepSums sums;
  RelaxationCriterion crit;
  crit.window_steps = std::max<long long>(10, crit.window_steps / std::max(1, control.test.shorten));

  const double omega = 2 * std::numbers::pi * prm.frequency;
  const double steps_per_cycle = 2 * std::numbers::pi / (omega * prm.dt);
  // A checkpoint records the parameters as given, not a test-only shortening (test_hooks.hpp):
  // one made under another DILATANCY_TEST_SHORTEN has counts that do not fit this run's.
  if (control.resume &&
      (std::llround(cur.shear_samples_done * (steps_per_cycle / prm.samples_per_cycle)) != cur.shear_steps_done ||
       res.relaxation.steps % (10 * (crit.window_steps / 10)) != 0))
    throw CheckpointError("its step counts do not fit this run's (made under another DILATANCY_TEST_SHORTEN?)");
  const int cycles_total = prm.transient_cycles + prm.measured_cycles;
  const double shear_steps = steps_per_cycle * cycles_total;
  ProtocolProgress pg;
  pg.cycles_total = cycles_total;
  pg.phi_cycles = cur.phi_cycles;
  // Steps done over steps expected: until it ends, the relaxation is expected to take at least
  // 20 windows, but never more than relax_max_steps; the fraction reported never decreases, and
  // reaches 1 at the run's end.
  const double relax_expected = std::min<double>(
      static_cast<double>(prm.relax_max_steps),
      std::max<double>({20.0 * crit.window_steps, static_cast<double>(prm.relax_min_steps),
                        static_cast<double>(prm.pressure_ramp_steps)}));
  auto progress_fraction = [&](double done_steps) {
    // Once the shear has started the relaxation's length is known (the fraction may jump up).
    const double relax = cur.phase == ProtocolCursor::Phase::shear
                             ? static_cast<double>(res.relaxation.steps)
                             : std::max<double>(relax_expected, res.relaxation.steps);
    const double total = 1.25 * prm.growth_steps + relax + shear_steps;
    cur.progress_fraction = std::max(cur.progress_fraction, std::min(1.0, done_steps / total));
    return cur.progress_fraction;
  };

  // 1. Growth between fixed walls, frictionless by default (friction would freeze a loose
  //    structure in; growth_friction = 1 keeps μ).
  if (cur.phase == ProtocolCursor::Phase::growth) {
    StepSettings grow = set;
    if (!prm.growth_friction) grow.contact.mu = 0;
    const EffectSet e = minimal_effects(grow.contact, grow.drive, true, false);
    const long long per = std::max<long long>(1, prm.growth_steps / kGrowthIncrements);
    const int threads = step_threads(s, grow);  // the steps' team builds the lists too
    for (int k = cur.growth_done + 1; k <= kGrowthIncrements; ++k) {
      set_growth(s, final_d, static_cast<double>(k) / kGrowthIncrements);
      build_pairs(s, threads > 1 ? &team_of(threads) : nullptr);  // radii changed: the list's reach must follow
      ContactObservation obs;  // observed so the overlap bound is checked during growth too
      advance(s, e, grow, per, sums, &obs);
      cur.growth_done = k;
      safe_point();
    }
    // Let the grown packing (below jamming at φ_ini = 0.82) shed the overlaps growth left, so
    // the walls do not start by flying outward under a transient internal pressure.
    ContactObservation obs;
    advance(s, e, grow, prm.growth_steps / 4, sums, &obs);
    pg.phase = "growth";
    pg.phi = area_fraction(s);
    pg.fraction = progress_fraction(1.25 * prm.growth_steps);
    call_progress(progress, pg);
    // What the relaxation starts with, done here so that a checkpoint between the phases
    // holds it: from here on the disks' indices carry no meaning, and a frictional growth's
    // springs must not outlive a frictionless relaxation.
    s.pairs.sort_spatially = true;
    if (!prm.relax_friction) clear_springs(s);
    cur.phase = ProtocolCursor::Phase::relaxation;
    safe_point();
  }

  // 2. Relaxation under P until consecutive windows agree (RelaxationCriterion), and at least
  //    relax_min_steps; with μ by default (relax_friction = 0: frictionless, so φ0 depends on
  //    P̂ alone, the paper's notation φ0(P̂)). Frictionless steps keep no tangential springs, so
  //    the shear then starts with none.
  if (cur.phase == ProtocolCursor::Phase::relaxation) {
    StepSettings relax = set;
    if (!prm.relax_friction) relax.contact.mu = 0;
    const EffectSet e = minimal_effects(relax.contact, relax.drive, true, true);
    pg.phase = "relaxation";
    while (res.relaxation.steps < prm.relax_max_steps) {
      sums.clear();
      double phi_sum = 0;
      const long long sub = crit.window_steps / 10;
      for (int k = 0; k < 10; ++k) {
        const long long first = res.relaxation.steps + k * sub;
        if (first < prm.pressure_ramp_steps) {
          // The ramp: P̂ (t) = P̂ min(1, t / K), held for kRampStride steps at its value at their
          // midpoint (a function of the step count alone, so a resumed run applies the same).
          for (long long done = 0; done < sub;) {
            const long long chunk = std::min(kRampStride, sub - done);
            const double mid = static_cast<double>(first + done) + 0.5 * static_cast<double>(chunk);
            relax.drive.pressure = applied_pressure(prm, mid);
            ContactObservation obs;
            advance(s, e, relax, chunk, sums, &obs);
            done += chunk;
          }
          relax.drive.pressure = prm.pressure;
        } else {
          ContactObservation obs;
          advance(s, e, relax, sub, sums, &obs);
        }
        phi_sum += area_fraction(s);
      }
      res.relaxation.steps += 10 * sub;
      const double phi_mean = phi_sum / 10;
      const double pt = sums.pressure_top / sums.steps, pb = sums.pressure_bottom / sums.steps;
      const double ke = translational_kinetic_energy(s) / s.n_bulk;
      res.relaxation.pressure_top = pt;
      res.relaxation.pressure_bottom = pb;
      res.relaxation.kinetic_energy = ke;
      const bool converged =
          std::fabs(phi_mean - cur.relax_phi_prev) < crit.phi_change &&
          std::fabs(pt - prm.pressure) < crit.pressure_tolerance * prm.pressure &&
          std::fabs(pb - prm.pressure) < crit.pressure_tolerance * prm.pressure;
      cur.relax_phi_prev = phi_mean;
      pg.phi = area_fraction(s);
      pg.fraction = progress_fraction(1.25 * prm.growth_steps + res.relaxation.steps);
      call_progress(progress, pg);
      if (converged && res.relaxation.steps >= prm.relax_min_steps && res.relaxation.steps >= prm.pressure_ramp_steps) {
        res.relaxation.converged = true;
        break;
      }
      safe_point();
    }
    res.phi0 = res.relaxation.phi0 = area_fraction(s);
    if (!prm.relax_friction) clear_springs(s);  // friction starts with the shear, from rest
    cur.time_origin = s.time;                   // t = 0 of the shear
    cur.phase = ProtocolCursor::Phase::shear;
    safe_point();
  }

  // 3. Oscillatory shear: N_ini transient cycles, then N_meas measured ones. t = 0 here.
  set.drive.amplitude = prm.gamma * s.box.lx / 2;  // γ0,eff = 2A/L0
  set.drive.omega = omega;
  set.drive.time_origin = cur.time_origin;
  const EffectSet e = minimal_effects(set.contact, set.drive, true, true);
  res.shear_effects = e;
  const long long samples_total = static_cast<long long>(prm.samples_per_cycle) * cycles_total;
  const double steps_per_sample = steps_per_cycle / prm.samples_per_cycle;
  long long done = cur.shear_steps_done;
  std::vector<double>& fit_t = cur.fit_t;
  std::vector<double>& fit_stress = cur.fit_stress;
  pg.phase = "shear";
  for (long long k = cur.shear_samples_done + 1; k <= samples_total; ++k) {
    const long long target = std::llround(k * steps_per_sample);
    sums.clear();
    ContactObservation obs;
    const double t_begin = s.time - set.drive.time_origin;
    advance(s, e, set, target - done, sums, &obs);
    done = target;
    const double t = s.time - set.drive.time_origin;
    Series& sr = res.series;
    const double phi = area_fraction(s);
    const double stress = sums.shear_stress / sums.steps;
    sr.time.push_back(t);
    sr.strain.push_back(prm.gamma * std::sin(omega * t));
    sr.phi.push_back(phi);
    sr.pressure_top.push_back(sums.pressure_top / sums.steps);
    sr.pressure_bottom.push_back(sums.pressure_bottom / sums.steps);
    sr.shear_stress.push_back(stress);
    sr.coordination.push_back(static_cast<double>(obs.bulk_contacts + obs.contacts) / s.n_bulk);
    sr.sliding_fraction.push_back(obs.contacts ? static_cast<double>(obs.sliding) / obs.contacts : 0.0);
    sr.kinetic_energy.push_back(kinetic_energy(s));
    const bool measuring = k > static_cast<long long>(prm.samples_per_cycle) * prm.transient_cycles;
    if (measuring) {
      fit_t.push_back(0.5 * (t_begin + t));
      fit_stress.push_back(stress);
    }
    if (k % prm.samples_per_cycle == 0) {
      (measuring ? res.phi_cycles : res.transient_phi_cycles).push_back(phi);
      pg.phi_cycles.push_back(phi);
      cur.phi_cycles.push_back(phi);
    }
    pg.cycle = static_cast<double>(k) / prm.samples_per_cycle;
    pg.phi = phi;
    pg.fraction = progress_fraction(1.25 * prm.growth_steps + res.relaxation.steps + done);
    call_progress(progress, pg);
    cur.shear_samples_done = k;
    cur.shear_steps_done = done;
    if (k < samples_total) safe_point();
  }
  if (hold_ahead)  // a hold past the last safe point: said, so that a test waiting for it fails at once
    std::fprintf(stderr, "test hold: never reached (no safe point at or past fraction %g)\n", control.test.hold_at);

  // δφ = ⟨φ(Ωt = 2nπ)⟩ − φ0 (eq. (11)), with the standard error of that mean.
  const double nm = static_cast<double>(res.phi_cycles.size());
  double mean = 0;
  for (double v : res.phi_cycles) mean += v;
  mean /= nm;
  double var = 0;
  for (double v : res.phi_cycles) var += (v - mean) * (v - mean);
  res.delta_phi = mean - res.phi0;
  res.delta_phi_err = nm > 1 ? std::sqrt(var / (nm - 1) / nm) : std::numeric_limits<double>::quiet_NaN();

  const Moduli mod = fit_moduli(fit_t, fit_stress, omega, prm.gamma, steps_per_sample * prm.dt);
  res.storage_modulus = mod.storage;
  res.loss_modulus = mod.loss;

  res.steps = s.step;
  res.threads = step_threads(s, set);
  res.final_settings = set;
  res.final_settings.observer = nullptr;  // the observer does not outlive the run
  res.final_state = std::move(s);
  res.wall_time_s = elapsed();
  return std::move(res);
}

}  // namespace dilatancy
