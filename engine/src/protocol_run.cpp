// The paper's protocol (section 2) as one run object: growth, relaxation under P and
// oscillatory shear are its named steps, each starting from its cursor (protocol_cursor.hpp)
// and leaving the run at the next; `finish` measures δφ and the moduli. The run's whole state
// lives in one ProtocolCheckpoint, so that any safe point can hand it out as it is; a resumed
// run starts from a copy and skips what its cursor says is done.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>
#include <thread>

#include "dilatancy/checkpoint.hpp"
#include "dilatancy/errors.hpp"
#include "dilatancy/moduli.hpp"
#include "dilatancy/neighbor_list.hpp"
#include "dilatancy/protocol.hpp"
#include "dilatancy/protocol_geometry.hpp"
#include "dilatancy/step/team.hpp"
#include "dilatancy/stroboscopic.hpp"
#include "dilatancy/test_hooks.hpp"
#include "dilatancy/version.hpp"

namespace dilatancy {

namespace {

constexpr int kGrowthIncrements = 100;
constexpr long long kRampStride = 100;  // steps a ramped pressure is held (pressure_ramp_steps)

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
  still.cycle = ck.cursor.shear.samples_done / static_cast<double>(ck.params.samples_per_cycle);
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

class ProtocolRun {
 public:
  ProtocolRun(const ProtocolParams& params, const RunControl& control);

  ProtocolResult run() {
    if (ck_.cursor.phase == ProtocolCursor::Phase::growth) grow();
    if (ck_.cursor.phase == ProtocolCursor::Phase::relaxation) relax();
    shear();
    return finish();
  }

 private:
  void grow();
  void relax();
  void relaxation_window(StepSettings& relax, const EffectSet& e, double& phi_sum);
  void shear();
  void shear_sample(long long k, const EffectSet& e, double t_begin);
  ProtocolResult finish();

  // Between two chunks: the test's hold, then a checkpoint if one is due.
  void safe_point();
  void write_checkpoint() {
    ck_.wall_time_s = elapsed();
    if (!control_.checkpoint(ck_)) throw Cancelled();
  }
  double elapsed() const {
    return wall_before_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start_).count();
  }
  // Steps done over steps expected: until it ends, the relaxation is expected to take at least
  // 20 windows, but never more than relax_max_steps; the fraction reported never decreases, and
  // reaches 1 at the run's end.
  double progress_fraction(double done_steps);

  std::chrono::steady_clock::time_point t_start_;
  const RunControl& control_;
  // The step counts the run uses: the parameters' own but under the test-only shortening
  // (test_hooks.hpp), which the checkpoint and the result do not record as parameters.
  ProtocolParams prm_;
  ProtocolCheckpoint ck_;
  double wall_before_ = 0;
  bool hold_ahead_ = false;
  std::vector<double> final_d_;  // read during growth only, before any reordering
  StepSettings set_;
  StepSums sums_;
  RelaxationCriterion crit_;
  double omega_ = 0, steps_per_cycle_ = 0, shear_steps_ = 0, relax_expected_ = 0;
  int cycles_total_ = 0;
  ProtocolProgress pg_;
};

ProtocolRun::ProtocolRun(const ProtocolParams& params, const RunControl& control)
    : t_start_(std::chrono::steady_clock::now()), control_(control) {
  validate(params);
  prm_ = shortened_for_test(params, control.test.shorten);
  if (control.resume) {
    check_resumable(*control.resume, params);
    ck_ = *control.resume;
  } else {
    ck_.params = params;
    ck_.result.params = params;
    ck_.state = make_protocol_state(params);  // placement only: no step count
    ck_.result.l0 = ck_.state.box.lx;
    ck_.result.wall_disks = ck_.state.walls.disks_per_wall;
    ck_.cursor.relaxation.phi_prev = std::numeric_limits<double>::quiet_NaN();
  }
  const BuildInfo& b = build_info();
  ck_.engine_version = b.version;
  ck_.git_commit = b.git_commit;
  ck_.build_type = b.build_type;
  ck_.pair_loop = pair_loop_in_use();
  wall_before_ = ck_.wall_time_s;
  // A resumed run past the hold does not hold again (its earlier attempt held there).
  hold_ahead_ = control.test.hold_at > 0 && ck_.cursor.progress_fraction < control.test.hold_at;
  const State& s = ck_.state;
  final_d_.resize(s.n_bulk);
  for (std::size_t i = 0; i < s.n_bulk; ++i) final_d_[i] = kProtocolDiameters[(4 * i) / s.n_bulk];

  set_.dt = prm_.dt;
  set_.contact = protocol_contact(prm_);  // the laws, their coefficients and μ
  set_.max_overlap = prm_.max_overlap;
  set_.drive.pressure = prm_.pressure;
  set_.extrapolate_velocity = prm_.damping_velocity == 0;
  set_.observer = control.observer;  // a trajectory's frames (dump.hpp); not physics
  if (control.threads < 1 || control.threads > kMaxThreads)
    throw InvalidParameter("threads", "must be an integer in [1, " + std::to_string(kMaxThreads) +
                                          "], got " + std::to_string(control.threads));
  set_.threads = control.threads;
  crit_.window_steps = std::max<long long>(10, crit_.window_steps / std::max(1, control.test.shorten));

  omega_ = 2 * std::numbers::pi * prm_.frequency;
  steps_per_cycle_ = 2 * std::numbers::pi / (omega_ * prm_.dt);
  // A checkpoint records the parameters as given, not a test-only shortening (test_hooks.hpp):
  // one made under another DILATANCY_TEST_SHORTEN has counts that do not fit this run's.
  const ShearCursor& sc = ck_.cursor.shear;
  if (control.resume &&
      (std::llround(sc.samples_done * (steps_per_cycle_ / prm_.samples_per_cycle)) != sc.steps_done ||
       ck_.result.relaxation.steps % (10 * (crit_.window_steps / 10)) != 0))
    throw CheckpointError("its step counts do not fit this run's (made under another DILATANCY_TEST_SHORTEN?)");
  cycles_total_ = prm_.transient_cycles + prm_.measured_cycles;
  shear_steps_ = steps_per_cycle_ * cycles_total_;
  pg_.cycles_total = cycles_total_;
  pg_.phi_cycles = ck_.cursor.phi_cycles;
  relax_expected_ = std::min<double>(
      static_cast<double>(prm_.relax_max_steps),
      std::max<double>({20.0 * crit_.window_steps, static_cast<double>(prm_.relax_min_steps),
                        static_cast<double>(prm_.pressure_ramp_steps)}));
}

void ProtocolRun::safe_point() {
  if (hold_ahead_ && ck_.cursor.progress_fraction >= control_.test.hold_at) {
    hold_ahead_ = false;
    const bool checkpoints = control_.checkpoint_due && control_.checkpoint;
    if (checkpoints) write_checkpoint();
    hold_for_test(control_, ck_, checkpoints, [this] { write_checkpoint(); });
  }
  if (!control_.checkpoint_due || !control_.checkpoint || !control_.checkpoint_due()) return;
  write_checkpoint();
}

double ProtocolRun::progress_fraction(double done_steps) {
  ProtocolCursor& cur = ck_.cursor;
  // Once the shear has started the relaxation's length is known (the fraction may jump up).
  const double relax = cur.phase == ProtocolCursor::Phase::shear
                           ? static_cast<double>(ck_.result.relaxation.steps)
                           : std::max<double>(relax_expected_, ck_.result.relaxation.steps);
  const double total = 1.25 * prm_.growth_steps + relax + shear_steps_;
  cur.progress_fraction = std::max(cur.progress_fraction, std::min(1.0, done_steps / total));
  return cur.progress_fraction;
}

// 1. Growth between fixed walls, frictionless by default (friction would freeze a loose
//    structure in; growth_friction = 1 keeps μ), then a settling chunk.
void ProtocolRun::grow() {
  State& s = ck_.state;
  GrowthCursor& cur = ck_.cursor.growth;
  StepSettings grow = set_;
  if (!prm_.growth_friction) grow.contact.mu = 0;
  const EffectSet e = minimal_effects(grow.contact, grow.drive, true, false);
  const long long per = std::max<long long>(1, prm_.growth_steps / kGrowthIncrements);
  const int threads = step_threads(s, grow);  // the steps' team builds the lists too
  for (int k = cur.increments_done + 1; k <= kGrowthIncrements; ++k) {
    set_growth(s, final_d_, static_cast<double>(k) / kGrowthIncrements);
    build_pairs(s, threads > 1 ? &team_of(threads) : nullptr);  // radii changed: the list's reach must follow
    ContactObservation obs;  // observed so the overlap bound is checked during growth too
    advance(s, e, grow, per, sums_, &obs);
    cur.increments_done = k;
    safe_point();
  }
  // Let the grown packing (below jamming at φ_ini = 0.82) shed the overlaps growth left, so
  // the walls do not start by flying outward under a transient internal pressure.
  ContactObservation obs;
  advance(s, e, grow, prm_.growth_steps / 4, sums_, &obs);
  pg_.phase = "growth";
  pg_.phi = area_fraction(s);
  pg_.fraction = progress_fraction(1.25 * prm_.growth_steps);
  call_progress(control_.progress, pg_);
  // What the relaxation starts with, done here so that a checkpoint between the phases
  // holds it: from here on the disks' indices carry no meaning, and a frictional growth's
  // springs must not outlive a frictionless relaxation.
  s.pairs.sort_spatially = true;
  if (!prm_.relax_friction) clear_springs(s);
  ck_.cursor.phase = ProtocolCursor::Phase::relaxation;
  safe_point();
}

// 2. Relaxation under P until consecutive windows agree (RelaxationCriterion), and at least
//    relax_min_steps; with μ by default (relax_friction = 0: frictionless, so φ0 depends on
//    P̂ alone, the paper's notation φ0(P̂)). Frictionless steps keep no tangential springs, so
//    the shear then starts with none.
void ProtocolRun::relax() {
  State& s = ck_.state;
  ProtocolResult& res = ck_.result;
  RelaxationCursor& cur = ck_.cursor.relaxation;
  StepSettings relax = set_;
  if (!prm_.relax_friction) relax.contact.mu = 0;
  const EffectSet e = minimal_effects(relax.contact, relax.drive, true, true);
  pg_.phase = "relaxation";
  while (res.relaxation.steps < prm_.relax_max_steps) {
    sums_.clear();
    double phi_sum = 0;
    relaxation_window(relax, e, phi_sum);
    res.relaxation.steps += 10 * (crit_.window_steps / 10);
    const double phi_mean = phi_sum / 10;
    const double pt = sums_.pressure_top / sums_.steps, pb = sums_.pressure_bottom / sums_.steps;
    const double ke = translational_kinetic_energy(s) / s.n_bulk;
    res.relaxation.pressure_top = pt;
    res.relaxation.pressure_bottom = pb;
    res.relaxation.kinetic_energy = ke;
    const bool converged = std::fabs(phi_mean - cur.phi_prev) < crit_.phi_change &&
                           std::fabs(pt - prm_.pressure) < crit_.pressure_tolerance * prm_.pressure &&
                           std::fabs(pb - prm_.pressure) < crit_.pressure_tolerance * prm_.pressure;
    cur.phi_prev = phi_mean;
    pg_.phi = area_fraction(s);
    pg_.fraction = progress_fraction(1.25 * prm_.growth_steps + res.relaxation.steps);
    call_progress(control_.progress, pg_);
    if (converged && res.relaxation.steps >= prm_.relax_min_steps &&
        res.relaxation.steps >= prm_.pressure_ramp_steps) {
      res.relaxation.converged = true;
      break;
    }
    safe_point();
  }
  res.phi0 = res.relaxation.phi0 = area_fraction(s);
  if (!prm_.relax_friction) clear_springs(s);  // friction starts with the shear, from rest
  ck_.cursor.shear.time_origin = s.time;       // t = 0 of the shear
  ck_.cursor.phase = ProtocolCursor::Phase::shear;
  safe_point();
}

// One window of the relaxation: ten sub-windows, φ summed after each.
void ProtocolRun::relaxation_window(StepSettings& relax, const EffectSet& e, double& phi_sum) {
  State& s = ck_.state;
  const long long sub = crit_.window_steps / 10;
  for (int k = 0; k < 10; ++k) {
    const long long first = ck_.result.relaxation.steps + k * sub;
    if (first < prm_.pressure_ramp_steps) {
      // The ramp: P̂ (t) = P̂ min(1, t / K), held for kRampStride steps at its value at their
      // midpoint (a function of the step count alone, so a resumed run applies the same).
      for (long long done = 0; done < sub;) {
        const long long chunk = std::min(kRampStride, sub - done);
        const double mid = static_cast<double>(first + done) + 0.5 * static_cast<double>(chunk);
        relax.drive.pressure = applied_pressure(prm_, mid);
        ContactObservation obs;
        advance(s, e, relax, chunk, sums_, &obs);
        done += chunk;
      }
      relax.drive.pressure = prm_.pressure;
    } else {
      ContactObservation obs;
      advance(s, e, relax, sub, sums_, &obs);
    }
    phi_sum += area_fraction(s);
  }
}

// 3. Oscillatory shear: N_ini transient cycles, then N_meas measured ones. t = 0 here.
void ProtocolRun::shear() {
  State& s = ck_.state;
  ShearCursor& cur = ck_.cursor.shear;
  set_.drive.amplitude = prm_.gamma * s.box.lx / 2;  // γ0,eff = 2A/L0
  set_.drive.omega = omega_;
  set_.drive.time_origin = cur.time_origin;
  const EffectSet e = minimal_effects(set_.contact, set_.drive, true, true);
  ck_.result.shear_effects = e;
  const long long samples_total = static_cast<long long>(prm_.samples_per_cycle) * cycles_total_;
  if (cur.samples_done == 0 && prm_.transient_cycles == 0) cur.strobe = stroboscopic_frame(s);
  pg_.phase = "shear";
  for (long long k = cur.samples_done + 1; k <= samples_total; ++k) {
    shear_sample(k, e, s.time - set_.drive.time_origin);
    if (k < samples_total) safe_point();
  }
  if (hold_ahead_)  // a hold past the last safe point: said, so that a test waiting for it fails at once
    std::fprintf(stderr, "test hold: never reached (no safe point at or past fraction %g)\n", control_.test.hold_at);
}

// The steps up to sample k of the shear, and what it records: the series, the measured
// cycles' stress (for G′, G″), φ at each cycle's end.
void ProtocolRun::shear_sample(long long k, const EffectSet& e, double t_begin) {
  State& s = ck_.state;
  ProtocolResult& res = ck_.result;
  ShearCursor& cur = ck_.cursor.shear;
  const double steps_per_sample = steps_per_cycle_ / prm_.samples_per_cycle;
  const long long target = std::llround(k * steps_per_sample);
  sums_.clear();
  ContactObservation obs;
  advance(s, e, set_, target - cur.steps_done, sums_, &obs);
  const double t = s.time - set_.drive.time_origin;
  Series& sr = res.series;
  const double phi = area_fraction(s);
  const double stress = sums_.shear_stress / sums_.steps;
  sr.time.push_back(t);
  sr.strain.push_back(prm_.gamma * std::sin(omega_ * t));
  sr.phi.push_back(phi);
  sr.pressure_top.push_back(sums_.pressure_top / sums_.steps);
  sr.pressure_bottom.push_back(sums_.pressure_bottom / sums_.steps);
  sr.shear_stress.push_back(stress);
  sr.coordination.push_back(static_cast<double>(obs.bulk_contacts + obs.contacts) / s.n_bulk);
  sr.sliding_fraction.push_back(obs.contacts ? static_cast<double>(obs.sliding) / obs.contacts : 0.0);
  sr.kinetic_energy.push_back(kinetic_energy(s));
  const bool measuring = k > static_cast<long long>(prm_.samples_per_cycle) * prm_.transient_cycles;
  if (measuring) {
    cur.fit_t.push_back(0.5 * (t_begin + t));
    cur.fit_stress.push_back(stress);
  }
  if (k % prm_.samples_per_cycle == 0) {
    (measuring ? res.phi_cycles : res.transient_phi_cycles).push_back(phi);
    pg_.phi_cycles.push_back(phi);
    ck_.cursor.phi_cycles.push_back(phi);
    // At Ωt = 2nπ: the stroboscopic displacement since the last cycle's end (measured cycles),
    // and this cycle's end as the next one's reference (from the last transient cycle on).
    const long long cycle = k / prm_.samples_per_cycle;
    if (cycle >= prm_.transient_cycles) {
      StroboscopicFrame now = stroboscopic_frame(s);
      if (measuring) {
        const StroboscopicStep step = stroboscopic_step(cur.strobe, now);
        res.stroboscopic_msd_cycles.push_back(step.msd);
        res.irreversible_fraction_cycles.push_back(step.irreversible_fraction);
      }
      cur.strobe = std::move(now);
    }
  }
  pg_.cycle = static_cast<double>(k) / prm_.samples_per_cycle;
  pg_.phi = phi;
  pg_.fraction = progress_fraction(1.25 * prm_.growth_steps + res.relaxation.steps + target);
  call_progress(control_.progress, pg_);
  cur.samples_done = k;
  cur.steps_done = target;
}

// δφ = ⟨φ(Ωt = 2nπ)⟩ − φ0 (eq. (11)), with the standard error of that mean; G′ and G″ from the
// measured cycles' stress; the final state.
ProtocolResult ProtocolRun::finish() {
  State& s = ck_.state;
  ProtocolResult& res = ck_.result;
  const double nm = static_cast<double>(res.phi_cycles.size());
  double mean = 0;
  for (double v : res.phi_cycles) mean += v;
  mean /= nm;
  double var = 0;
  for (double v : res.phi_cycles) var += (v - mean) * (v - mean);
  res.delta_phi = mean - res.phi0;
  res.delta_phi_err = nm > 1 ? std::sqrt(var / (nm - 1) / nm) : std::numeric_limits<double>::quiet_NaN();
  const auto mean_of = [](const std::vector<double>& v) {
    double sum = 0;
    for (double x : v) sum += x;
    return v.empty() ? std::numeric_limits<double>::quiet_NaN() : sum / static_cast<double>(v.size());
  };
  res.stroboscopic_msd = mean_of(res.stroboscopic_msd_cycles);
  res.irreversible_fraction = mean_of(res.irreversible_fraction_cycles);

  const double steps_per_sample = steps_per_cycle_ / prm_.samples_per_cycle;
  const Moduli mod = fit_moduli(ck_.cursor.shear.fit_t, ck_.cursor.shear.fit_stress, omega_, prm_.gamma,
                                steps_per_sample * prm_.dt);
  res.storage_modulus = mod.storage;
  res.loss_modulus = mod.loss;

  res.steps = s.step;
  res.threads = step_threads(s, set_);
  res.final_settings = set_;
  res.final_settings.observer = nullptr;  // the observer does not outlive the run
  res.final_state = std::move(s);
  res.wall_time_s = elapsed();
  return std::move(res);
}

}  // namespace

ProtocolResult run_protocol(const ProtocolParams& params, const RunControl& control) {
  return ProtocolRun(params, control).run();
}

}  // namespace dilatancy
