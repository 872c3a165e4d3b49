#include "dilatancy/simulation.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "dilatancy/errors.hpp"
#include "dilatancy/step/pair_loop.hpp"
#include "dilatancy/stepper.hpp"

namespace dilatancy {

void Particles::resize(std::size_t n) {
  for (auto* v : {&x, &y, &vx, &vy, &spin, &ux, &uy, &radius, &inv_mass, &inv_inertia,
                  &x_at_build, &y_at_build})
    v->assign(n, 0.0);
  hot.assign(n, HotRow{});
  force.assign(n, ForceRow{});
  tag.resize(n);
  for (std::size_t i = 0; i < n; ++i) tag[i] = static_cast<std::uint32_t>(i);
}

namespace {
std::atomic<PairLoop> pair_loop_asked{PairLoop::fastest};

enum class VectorForm { none, avx2, avx512 };

VectorForm vector_form() {
  const PairLoop asked = pair_loop_asked.load(std::memory_order_relaxed);
  if (asked == PairLoop::portable) return VectorForm::none;
  if (asked == PairLoop::fastest && avx512_available()) return VectorForm::avx512;
  return avx2_available() ? VectorForm::avx2 : VectorForm::none;
}
}  // namespace

void set_pair_loop(PairLoop loop) { pair_loop_asked.store(loop); }

bool avx512_pair_loop_selected() { return vector_form() == VectorForm::avx512; }

VectorPairLoop vector_pair_loop(NormalLaw normal, TangentialLaw tangential, bool walls, bool split) {
  switch (vector_form()) {
    case VectorForm::avx512: return avx512_pair_loop(normal, tangential, walls, split);
    case VectorForm::avx2: return avx2_pair_loop(normal, tangential, walls, split);
    case VectorForm::none: break;
  }
  return nullptr;
}

int step_threads(const State& s, const StepSettings& settings) {
  const std::size_t fit = s.n_bulk / kMinDisksPerThread;
  const std::size_t wanted = settings.threads > 1 ? static_cast<std::size_t>(settings.threads) : 1;
  return static_cast<int>(std::max<std::size_t>(1, std::min(wanted, fit)));
}

const char* pair_loop_in_use() {
  switch (vector_form()) {
    case VectorForm::avx512: return "avx512";
    case VectorForm::avx2: return "avx2";
    case VectorForm::none: break;
  }
  return "portable";
}

namespace {
double wrap_periodic(double v, double length) { return v - length * std::floor(v / length); }
}  // namespace

void place_wall_disks(State& s) {
  auto& p = s.particles;
  const Walls& w = s.walls;
  const std::size_t nb = s.n_bulk, nw = static_cast<std::size_t>(w.disks_per_wall);
  for (std::size_t k = 0; k < nw; ++k) {
    const std::size_t b = nb + k, t = nb + nw + k;
    // Wrapped into [0, lx): the pair loop's minimum image needs |Δx| < 1.5 lx.
    p.x[b] = wrap_periodic(w.base_x[k] + w.x_shift_bottom, s.box.lx);
    p.y[b] = w.y_bottom;
    p.vx[b] = p.ux[b] = w.vx_bottom;
    p.vy[b] = p.uy[b] = w.v_bottom;
    p.x[t] = wrap_periodic(w.base_x[k] + w.x_shift_top, s.box.lx);
    p.y[t] = w.y_top;
    p.vx[t] = p.ux[t] = w.vx_top;
    p.vy[t] = p.uy[t] = w.v_top;
  }
}

namespace {

using RunFn = void (*)(State&, const StepSettings&, long long, StepSums&, ContactObservation*);

template <class Contact, bool Walls, class Pressure, class Oscillation>
RunFn pick_body(bool body_force) {
  return body_force ? &Stepper<Contact, Walls, Pressure, Oscillation, BodyForceConstant>::run
                    : &Stepper<Contact, Walls, Pressure, Oscillation, BodyForceNone>::run;
}

template <class Contact>
RunFn pick_walls(const EffectSet& e) {
  if (!e.walls) return pick_body<Contact, false, PressureNone, OscillationNone>(e.body_force);
  if (e.pressure) {
    return e.oscillation ? pick_body<Contact, true, PressureControl, OscillationSine>(e.body_force)
                         : pick_body<Contact, true, PressureControl, OscillationNone>(e.body_force);
  }
  return e.oscillation ? pick_body<Contact, true, PressureNone, OscillationSine>(e.body_force)
                       : pick_body<Contact, true, PressureNone, OscillationNone>(e.body_force);
}

// The laws through the one list (laws.hpp): every pair of a normal and a tangential law is a
// compiled Contact, and each of those a stepper per drive choice.
RunFn pick(const EffectSet& e) {
  return with_contact(e.normal, e.tangential, [&]<class C>() { return pick_walls<C>(e); });
}

}  // namespace

void advance(State& s, const EffectSet& effects, const StepSettings& settings, long long steps,
             StepSums& sums, ContactObservation* observe) {
  if (effects.walls != s.walls.present)
    throw InvalidParameter("walls", "the effect set and the state disagree about walls");
  if (!effects.walls && (effects.pressure || effects.oscillation))
    throw InvalidParameter("walls", "pressure control and oscillation need walls");
  if (steps <= 0) return;
  const RunFn run = pick(effects);
  if (!run) throw InvalidParameter("effects", "names a contact law that laws.hpp does not list");
  StepObserver* const watcher = settings.observer;
  if (watcher && watcher->every > 0) {
    // Split the chunk at the watcher's steps; only the chunk's own last step is observed,
    // so the pair loop runs each step as it would unsplit (StepObserver).
    const long long every = watcher->every;
    if (s.step == 0) watcher->on_step(s, effects, settings);
    for (long long left = steps; left > 0;) {
      const long long part = std::min(left, every - s.step % every);
      left -= part;
      run(s, settings, part, sums, left == 0 ? observe : nullptr);
      if (s.step % every == 0) watcher->on_step(s, effects, settings);
    }
  } else {
    run(s, settings, steps, sums, observe);
  }
  check_finite(s);
  check_kinetic_energy(s, settings.dt);
  if (observe && observe->max_overlap > settings.max_overlap)
    throw UnstableRun("overlap " + std::to_string(observe->max_overlap) +
                          " of the contact diameter exceeds the bound " +
                          std::to_string(settings.max_overlap),
                      s.step);
}

}  // namespace dilatancy
