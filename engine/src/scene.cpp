#include "dilatancy/scene.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <string>

#include "dilatancy/errors.hpp"
#include "dilatancy/neighbor_list.hpp"
#include "dilatancy/params.hpp"
#include "dilatancy/stability.hpp"

namespace dilatancy {

namespace {

// Beyond these a scene is a typo, not a physics question, and its cell grid or wall rows would
// need gigabytes: refused with the bound named.
constexpr double kMaxLength = 1e6;     // |coordinate|, box lengths, wall separation
constexpr double kMaxWallDisks = 1e6;  // per wall

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

void require(bool ok, const std::string& field, const std::string& what, double got) {
  if (!ok) throw InvalidParameter(field, what + ", got " + num(got));
}

void require_finite(double v, const std::string& field) {
  if (!std::isfinite(v)) throw InvalidParameter(field, "must be a finite number");
}

void require_range(double v, double lo, double hi, const std::string& field) {
  require_finite(v, field);
  require(v >= lo && v <= hi, field, "must be in [" + num(lo) + ", " + num(hi) + "]", v);
}

}  // namespace

SceneSetup prepare_scene(const Scene& sc) {
  const std::size_t n = sc.particles.size();
  require(n >= 1 && n <= 1000000, "particles", "must list 1 to 1000000 disks", static_cast<double>(n));
  require_range(sc.skin, 0.01, 1, "skin");
  require_range(sc.contact.mu, 0, 10, "contact.mu");
  require_range(sc.contact.kt, 0, 10, "contact.kt");
  require_range(sc.contact.xi_n, 0, 100, "contact.xi_n");
  require_range(sc.contact.xi_t, 0, 100, "contact.xi_t");
  if (sc.contact.mu > 0)
    require(sc.contact.kt > 0, "contact.kt", "must be positive when contact.mu > 0", sc.contact.kt);
  // Hertz's coefficients by the protocol's table (params.cpp), named as the scene's fields.
  for (auto [v, key] : {std::pair{sc.contact.hertz.youngs_modulus, "youngs_modulus"},
                        {sc.contact.hertz.poisson_ratio, "poisson_ratio"},
                        {sc.contact.hertz.damping, "hertz_damping"},
                        {sc.contact.hertz.x_gamma, "hertz_x_gamma"}}) {
    ProtocolParams scratch;
    try {
      set_param(scratch, key, v);
    } catch (const InvalidParameter& e) {
      const std::string what = e.what();
      throw InvalidParameter(std::string("contact.") + key, what.substr(what.find(": ") + 2));
    }
  }
  require_range(sc.gravity_x, -1, 1, "gravity[0]");
  require_range(sc.gravity_y, -1, 1, "gravity[1]");
  require_range(static_cast<double>(sc.steps), 0, 1e10, "steps");
  require_range(static_cast<double>(sc.sample_every), 0, 1e10, "sample_every");

  double d_min = 1e300, d_max = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const DiskSpec& d = sc.particles[i];
    const std::string f = "particles[" + std::to_string(i) + "].";
    require_range(d.diameter, 0.05, 20, f + "diameter");
    require_range(d.x, -kMaxLength, kMaxLength, f + "x");
    require_range(d.y, -kMaxLength, kMaxLength, f + "y");
    for (auto [v, name] : {std::pair{d.vx, "vx"}, {d.vy, "vy"}, {d.spin, "spin"}}) require_finite(v, f + name);
    d_min = std::min(d_min, d.diameter);
    d_max = std::max(d_max, d.diameter);
  }
  const double wall_d = sc.walls ? sc.walls->diameter : 0.0;
  // The minimum image is unique only when the box is more than two reaches wide. Wall disks
  // wider than that (one huge disk as a flat floor) see a bulk disk through its nearest image.
  const double reach = d_max + sc.skin;
  require_finite(sc.lx, "box.lx");
  require(sc.lx > 2 * reach && sc.lx <= kMaxLength, "box.lx",
          "must be in (" + num(2 * reach) + ", " + num(kMaxLength) +
              "]: more than twice the largest diameter plus the skin", sc.lx);

  // A law that stiffens with the overlap (Hertz) is held to its limit at the largest overlap
  // the health check lets a run reach (StepSettings::max_overlap of the pair's diameter).
  const bool stiffens = sc.contact.normal_law != NormalLaw::linear_dashpot;
  const double overlap = StepSettings{}.max_overlap * d_min;
  const double limit = scene_dt_limit(sc.contact, d_min, sc.contact.mu > 0, overlap);
  require_finite(sc.dt, "dt");
  require(sc.dt > 0 && sc.dt < limit, "dt",
          "must be in (0, " + num(limit) + "), 0.7 x the stability limit of the stiffest contact (the " +
              num(d_min) + "-" + num(d_min) + " pair" +
              (stiffens ? ", at an overlap of " + num(StepSettings{}.max_overlap) + " of its diameter" : "") + ")",
          sc.dt);

  SceneSetup out;
  State& s = out.state;
  s.n_bulk = n;
  s.pairs.skin = sc.skin;
  s.box.lx = sc.lx;
  int nw = 0;
  if (sc.walls) {
    const WallsSpec& w = *sc.walls;
    require_range(w.diameter, 0.05, 1e5, "walls.diameter");
    const double count = sc.lx / w.diameter;
    require(std::fabs(count - std::round(count)) < 1e-9 * count && count >= 1, "walls.diameter",
            "must divide box.lx (the wall disks touch in a row of lx/diameter)", w.diameter);
    require(count <= kMaxWallDisks, "walls.diameter",
            "must be at least box.lx / " + num(kMaxWallDisks) + " = " + num(sc.lx / kMaxWallDisks) +
                " (at most " + num(kMaxWallDisks) + " disks per wall)",
            w.diameter);
    require_range(w.y_bottom, -kMaxLength, kMaxLength, "walls.y_bottom");
    require_range(w.y_top, -kMaxLength, kMaxLength, "walls.y_top");
    require(w.y_top - w.y_bottom > w.diameter, "walls.y_top",
            "must lie more than one wall diameter above walls.y_bottom", w.y_top);
    require_range(w.damping, 0, 1e6, "walls.damping");
    if (w.pressure) require_range(*w.pressure, 0, 1, "walls.pressure");
    nw = static_cast<int>(std::lround(count));
    s.walls.present = true;
    s.walls.disks_per_wall = nw;
    s.walls.diameter = w.diameter;
    s.walls.mass = nw * w.diameter * w.diameter;  // N_w m0 for wall disks of d0
    s.walls.damping = w.damping;
    s.walls.y_bottom = w.y_bottom;
    s.walls.y_top = w.y_top;
    s.walls.base_x.resize(nw);
    for (int k = 0; k < nw; ++k) s.walls.base_x[k] = (k + 0.5) * w.diameter;
    s.box.ly = w.y_top - w.y_bottom;
    s.box.periodic_y = false;
    for (std::size_t i = 0; i < n; ++i) {
      const double y = sc.particles[i].y;
      require(y > w.y_bottom && y < w.y_top, "particles[" + std::to_string(i) + "].y",
              "must lie between walls.y_bottom and walls.y_top", y);
    }
  } else {
    require_finite(sc.ly, "box.ly");
    require(sc.ly > 2 * reach && sc.ly <= kMaxLength, "box.ly",
            "must be in (" + num(2 * reach) + ", " + num(kMaxLength) +
                "]: more than twice the largest diameter plus the skin", sc.ly);
    s.box.ly = sc.ly;
    s.box.periodic_y = true;
    if (sc.gamma != 0 || sc.frequency != 0)
      throw InvalidParameter("shear", "oscillatory shear needs walls");
  }
  require_range(sc.gamma, 0, 1, "shear.gamma");
  require_range(sc.frequency, 0, 0.1, "shear.frequency");
  if (sc.gamma > 0)
    require(sc.frequency > 0, "shear.frequency", "must be positive when shear.gamma > 0", sc.frequency);

  auto& p = s.particles;
  p.resize(n + 2 * static_cast<std::size_t>(nw));
  for (std::size_t i = 0; i < n; ++i) {
    const DiskSpec& d = sc.particles[i];
    const double m = d.diameter * d.diameter;  // mass ∝ d², m0 = 1
    p.x[i] = d.x;
    p.y[i] = d.y;
    p.vx[i] = p.ux[i] = d.vx;
    p.vy[i] = p.uy[i] = d.vy;
    p.spin[i] = d.spin;  // kept without friction too: nothing then changes it
    p.radius[i] = d.diameter / 2;
    p.inv_mass[i] = 1.0 / m;
    p.inv_inertia[i] = 8.0 / (m * d.diameter * d.diameter);  // I = m d²/8
  }
  for (std::size_t k = n; k < p.size(); ++k) p.radius[k] = wall_d / 2;

  StepSettings& set = out.settings;
  set.contact = sc.contact;
  set.dt = sc.dt;
  set.drive.gravity_x = sc.gravity_x;
  set.drive.gravity_y = sc.gravity_y;
  set.drive.amplitude = sc.gamma * sc.lx / 2;
  set.drive.omega = 2 * std::numbers::pi * sc.frequency;
  const bool pressure = sc.walls && sc.walls->pressure.has_value();
  if (pressure) set.drive.pressure = *sc.walls->pressure;
  out.effects = minimal_effects(set.contact, set.drive, sc.walls.has_value(), pressure);
  if (s.walls.present) {
    // Start the drive's phase at zero: x_G = 0 with the wall velocity ±AΩ.
    s.walls.vx_top = set.drive.amplitude * set.drive.omega;
    s.walls.vx_bottom = -s.walls.vx_top;
    place_wall_disks(s);
  }
  build_pairs(s);
  return out;
}

SceneResult run_scene(const Scene& sc, StepObserver* observer) {
  const auto t0 = std::chrono::steady_clock::now();
  SceneResult res;
  res.final = prepare_scene(sc);
  SceneSetup& st = res.final;
  st.settings.observer = observer;
  const long long every = sc.sample_every > 0 ? sc.sample_every : std::max<long long>(sc.steps, 1);
  long long done = 0;
  auto sample = [&](const StepSums& sums, const ContactObservation& obs) {
    SceneSample smp;
    smp.step = st.state.step;
    smp.time = st.state.time;
    smp.phi = area_fraction(st.state);
    smp.kinetic_energy = kinetic_energy(st.state);
    smp.elastic_energy = obs.elastic_energy;
    smp.momentum_x = bulk_momentum_x(st.state);
    smp.momentum_y = bulk_momentum_y(st.state);
    smp.contacts = obs.contacts;
    smp.sliding = obs.sliding;
    if (sums.steps > 0) {
      smp.pressure_top = sums.pressure_top / sums.steps;
      smp.pressure_bottom = sums.pressure_bottom / sums.steps;
      smp.shear_stress = sums.shear_stress / sums.steps;
    }
    res.samples.push_back(smp);
  };
  while (done < sc.steps) {
    const long long chunk = std::min(every, sc.steps - done);
    StepSums sums;
    ContactObservation obs;
    advance(st.state, st.effects, st.settings, chunk, sums, &obs);
    done += chunk;
    sample(sums, obs);
  }
  st.settings.observer = nullptr;  // the observer does not outlive the run
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace dilatancy
