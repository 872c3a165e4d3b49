#include "dilatancy/params.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <numbers>
#include <sstream>
#include <vector>

#include "dilatancy/errors.hpp"
#include "dilatancy/laws/laws.hpp"
#include "dilatancy/protocol_geometry.hpp"
#include "dilatancy/stability.hpp"

namespace dilatancy {

namespace {

#define DILATANCY_FIELD(name)                                                 \
  [](const ProtocolParams& p) { return static_cast<double>(p.name); },        \
      [](ProtocolParams& p, double v) { p.name = static_cast<decltype(p.name)>(v); }

constexpr auto kNormalLawNames = law_names(NormalLaws{});

const std::array<ParamSpec, 28> kSpecs{{
    {"n", "number of bulk disks, a multiple of 4", 4, 1000000, false, true, DILATANCY_FIELD(n)},
    {"pressure", "confining pressure P/kn (paper: 2e-5 to 2e-3)", 1e-7, 0.1, false, false,
     DILATANCY_FIELD(pressure)},
    {"gamma", "strain amplitude gamma_0,eff = 2A/L0 (paper: 1e-6 to 1; 0: no shear)", 0, 1,
     false, false, DILATANCY_FIELD(gamma)},
    {"frequency", "oscillation frequency Omega/(2 pi) in units of sqrt(kn/m0) (paper: 1e-4)",
     1e-7, 0.1, false, false, DILATANCY_FIELD(frequency)},
    {"mu", "Coulomb friction coefficient (paper: 0 to 1)", 0, 10, false, false,
     DILATANCY_FIELD(mu)},
    {"dt", "time step in units of sqrt(m0/kn), below the stability limit", 0, 1, true, false,
     DILATANCY_FIELD(dt)},
    {"transient_cycles", "shear cycles before measuring (N_ini)", 0, 100000, false, true,
     DILATANCY_FIELD(transient_cycles)},
    {"measured_cycles", "measured shear cycles", 1, 100000, false, true,
     DILATANCY_FIELD(measured_cycles)},
    {"phi_ini", "area fraction reached by growth before the pressure acts", 0.3, 0.9, false,
     false, DILATANCY_FIELD(phi_ini)},
    {"seed", "random seed of the placement", 0, 9007199254740992.0, false, true,
     DILATANCY_FIELD(seed)},
    {"skin", "Verlet-list skin in units of d0", 0.01, 1, false, false, DILATANCY_FIELD(skin)},
    {"samples_per_cycle", "samples of the series per shear cycle", 1, 100000, false, true,
     DILATANCY_FIELD(samples_per_cycle)},
    {"growth_steps", "steps over which the disks grow to their final diameters", 100, 1e9,
     false, true, DILATANCY_FIELD(growth_steps)},
    {"relax_max_steps", "most steps the relaxation under pressure may take", 1000, 1e10, false,
     true, DILATANCY_FIELD(relax_max_steps)},
    {"max_overlap", "health bound: an overlap delta/d_ij beyond it stops the run as unstable", 1e-3,
     0.5, false, false, DILATANCY_FIELD(max_overlap)},
    // The paper (section 2) is silent on whether friction acts while the packing is prepared;
    // these choose the reading (docs/reproducing.md "Reproducing the paper"). 1 = with the contact's mu.
    {"growth_friction", "1: friction mu acts during the growth to phi_ini; 0: frictionless growth", 0, 1,
     false, true, DILATANCY_FIELD(growth_friction)},
    {"relax_friction", "1: friction mu acts during the relaxation under pressure; 0: frictionless", 0, 1,
     false, true, DILATANCY_FIELD(relax_friction)},
    {"relax_min_steps", "fewest steps the relaxation under pressure takes before it may stop", 0, 1e10,
     false, true, DILATANCY_FIELD(relax_min_steps)},
    {"phi_ini_region",
     "what phi_ini counts: 0 = eq. (10), bulk and N_w wall disks over L0 Ly; 1 = bulk disks over L0 Ly; "
     "2 = bulk disks over the strip they reach, L0 (Ly - d0)",
     0, 2, false, true, DILATANCY_FIELD(phi_ini_region)},
    {"damping_velocity",
     "the velocity the dashpots see: 0 = v + (dt/2) a, at the time of the positions; 1 = the stored v "
     "(plain symplectic Euler)",
     0, 1, false, true, DILATANCY_FIELD(damping_velocity)},
    {"slip_rule",
     "a sliding contact's spring: 0 = reset to the Coulomb limit (Luding 2008); 1 = kept, the force capped "
     "(eq. (9) literally)",
     0, 1, false, true, DILATANCY_FIELD(slip_rule)},
    {"pressure_ramp_steps",
     "how P is applied: 0 = in full at once; K = rising linearly from 0 to P over the relaxation's first K steps",
     0, 1e10, false, true, DILATANCY_FIELD(pressure_ramp_steps)},
    {"wall_damping", "xi_d of eq. (2), the walls' damping in units of sqrt(m0 kn) (paper: xi_d = xi_n = 1)", 0, 1e6,
     false, false, DILATANCY_FIELD(wall_damping)},
    // The contact law (issue 30): the paper's linear spring, or Hertz–Mindlin with its coefficients.
    {"normal_law",
     "the contact law, by name or value: linear_dashpot (0) = eq. (8)-(9), the paper's; hertz_material (1) = "
     "Hertz with Mindlin friction (LAMMPS pair granular hertz/material + mindlin)",
     0, kNormalLawNames.size() - 1, false, true, DILATANCY_FIELD(normal_law), kNormalLawNames},
    {"youngs_modulus", "E of hertz_material, in kn/d0 (read only with normal_law hertz_material)", 1e-3, 1e9, true,
     false, DILATANCY_FIELD(youngs_modulus)},
    {"poisson_ratio", "Poisson's ratio nu of hertz_material (read only with normal_law hertz_material)", -1, 0.5,
     true, false, DILATANCY_FIELD(poisson_ratio)},
    {"hertz_damping",
     "eta_n0 of hertz_material's viscoelastic damping -eta_n0 m* a v_n, in 1/(d0 sqrt(m0/kn)) (read only with "
     "normal_law hertz_material)",
     0, 1e6, false, false, DILATANCY_FIELD(hertz_damping)},
    {"hertz_x_gamma", "x_gamma of mindlin: the tangential damping x_gamma eta_n0 m* a (read only with hertz_material)",
     0, 1e3, false, false, DILATANCY_FIELD(hertz_x_gamma)},
}};

#undef DILATANCY_FIELD

std::string num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

void check_value(const ParamSpec& spec, double v) {
  if (!std::isfinite(v)) throw InvalidParameter(spec.key, "must be a finite number, in " + format_range(spec));
  if (spec.integer && v != std::floor(v))
    throw InvalidParameter(spec.key, "must be an integer in " + format_range(spec) + ", got " + num(v));
  const bool low = spec.min_exclusive ? v <= spec.min : v < spec.min;
  if (low || v > spec.max)
    throw InvalidParameter(spec.key, "must be in " + format_range(spec) + ", got " + num(v));
}

}  // namespace

std::span<const ParamSpec> protocol_param_specs() { return kSpecs; }

const ParamSpec* find_param(std::string_view key) {
  for (const auto& s : kSpecs)
    if (key == s.key) return &s;
  return nullptr;
}

std::string format_range(const ParamSpec& spec) {
  return std::string(spec.min_exclusive ? "(" : "[") + num(spec.min) + ", " + num(spec.max) + "]";
}

void set_param(ProtocolParams& p, std::string_view key, double value) {
  const ParamSpec* spec = find_param(key);
  if (!spec) {
    std::vector<std::string_view> keys;
    for (const auto& s : kSpecs) keys.push_back(s.key);
    throw InvalidParameter(std::string(key), "unknown parameter; " + known_names(keys));
  }
  check_value(*spec, value);
  spec->set(p, value);
}

double choice_value(const ParamSpec& spec, std::string_view name) {
  for (std::size_t k = 0; k < spec.choices.size(); ++k)
    if (name == spec.choices[k]) return static_cast<double>(k);
  if (spec.choices.empty())
    throw InvalidParameter(spec.key, "must be a number in " + format_range(spec) + ", got \"" + std::string(name) + "\"");
  std::vector<std::string_view> names(spec.choices.begin(), spec.choices.end());
  throw InvalidParameter(spec.key, "unknown value \"" + std::string(name) + "\"; " + known_names(names));
}

double param_value_from_text(const ParamSpec& spec, std::string_view text) {
  for (const char* choice : spec.choices)
    if (text == choice) return choice_value(spec, text);
  const std::string s(text);
  char* end = nullptr;
  const double v = s.empty() ? 0.0 : std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
    return choice_value(spec, text);  // refused, naming the choices or the range
  return v;
}

ContactParams protocol_contact(const ProtocolParams& p) {
  ContactParams c;
  c.mu = p.mu;
  if (p.normal_law == static_cast<int>(NormalLaw::hertz_material)) {
    c.normal_law = NormalLaw::hertz_material;
    c.tangential_law = TangentialLaw::mindlin;
    c.hertz = {p.youngs_modulus, p.poisson_ratio, p.hertz_damping, p.hertz_x_gamma};
  } else {
    c.tangential_law = p.slip_rule ? TangentialLaw::coulomb_capped : TangentialLaw::cundall_strack;
  }
  return c;
}

namespace {

// The bound of a packing, not of a pair (stability.hpp: above it a packing heats itself
// without blowing up). Each takes hundreds of eigenvalue solves: the linear spring's two are
// computed once (a sweep validates 1e5 jobs); Hertz's depends on P̂ and the coefficients, and
// the last few are kept (a sweep's jobs share them but for γ).
double protocol_dt_limit(const ProtocolParams& p) {
  const bool friction = p.mu > 0;
  const ContactParams c = protocol_contact(p);
  if (c.normal_law == NormalLaw::linear_dashpot) {
    static const double frictionless_limit = packing_dt_limit(ContactParams{}, 0.7, false);
    static const double frictional_limit = packing_dt_limit(ContactParams{}, 0.7, true);
    return friction ? frictional_limit : frictionless_limit;
  }
  using Key = std::array<double, 7>;
  const Key key{p.pressure,      friction ? 1.0 : 0.0, p.youngs_modulus,         p.poisson_ratio,
                p.hertz_damping, p.hertz_x_gamma,      p.growth_friction ? 1.0 : 0.0};
  static std::mutex mutex;
  static std::vector<std::pair<Key, double>> recent;
  {
    const std::lock_guard lock(mutex);
    for (const auto& [k, limit] : recent)
      if (k == key) return limit;
  }
  const double pressed =
      packing_dt_limit(c, 0.7, friction, kPackingContacts, packing_reference_overlap(c, 0.7, p.pressure));
  const double growth_overlap = with_law(NormalLaws{}, c.normal_law, [&]<class Law>() {
    return Law::overlap_at_force(c, 0.7 / 4, kGrowthForce);
  });
  const double grown = packing_dt_limit(c, 0.7, friction && p.growth_friction, kPackingContacts, growth_overlap);
  const double limit = std::min(pressed, grown);
  const std::lock_guard lock(mutex);
  if (recent.size() >= 16) recent.erase(recent.begin());
  recent.emplace_back(key, limit);
  return limit;
}

}  // namespace

void validate(const ProtocolParams& p) {
  for (const auto& s : kSpecs) check_value(s, s.get(p));
  if (p.n % 4 != 0)
    throw InvalidParameter("n", "must be a multiple of 4 (N/4 disks of each size), got " + num(p.n));
  if (p.normal_law == static_cast<int>(NormalLaw::hertz_material) && p.slip_rule != 0)
    throw InvalidParameter("slip_rule", "must be 0 with normal_law hertz_material: Mindlin's spring resets to the "
                                        "Coulomb limit on sliding (tangential_mindlin.hpp), got " + num(p.slip_rule));
  const double limit = protocol_dt_limit(p);
  const bool hertz = p.normal_law == static_cast<int>(NormalLaw::hertz_material);
  if (p.dt >= limit)
    throw InvalidParameter("dt", "must be below " + num(limit) + ", the stability limit of a packing" +
                                     (p.mu > 0 ? " with friction" : " without friction") +
                                     " (a 0.7 disk held by 4 contacts, with a 10% margin" +
                                     (hertz ? ", Hertz's stiffness at the overlap of a force " +
                                                  num(kPackingForceFactor) + " P d0 at pressure " + num(p.pressure) +
                                                  " and of the growth's " + num(kGrowthForce) + " kn d0"
                                            : std::string()) +
                                     "), got " + num(p.dt));
  if (p.relax_min_steps > p.relax_max_steps)
    throw InvalidParameter("relax_min_steps", "must not exceed relax_max_steps (" + num(p.relax_max_steps) +
                                                  "), got " + num(p.relax_min_steps));
  if (p.pressure_ramp_steps > p.relax_max_steps)
    throw InvalidParameter("pressure_ramp_steps", "must not exceed relax_max_steps (" + num(p.relax_max_steps) +
                                                      "), got " + num(p.pressure_ramp_steps));
  // Cycles set the duration even without shear (gamma = 0), so these hold for every run.
  // The small allowance keeps 1/(0.1 × 0.05) = 199.99999… at 200.
  const double steps_per_cycle = 1.0 / (p.frequency * p.dt) * (1 + 1e-12);
  if (steps_per_cycle < 20)
    throw InvalidParameter("frequency", "a cycle must span at least 20 steps; 1/(frequency*dt) = " +
                                            num(steps_per_cycle));
  if (p.samples_per_cycle > steps_per_cycle)
    throw InvalidParameter("samples_per_cycle", "must not exceed the steps per cycle (" +
                                                    num(std::floor(steps_per_cycle)) + "), got " +
                                                    num(p.samples_per_cycle));
  // The walls oscillate at x_G = ±A sin Ωt with A = γ L0 / 2: at their fastest they must move
  // less than half the skin per step, or the health check stops the run (an energy blow-up by
  // check_kinetic_energy's bound) — refused here, before any work.
  const double amplitude = p.gamma * protocol_wall_disks(p.n, p.phi_ini) / 2;
  const double wall_step = amplitude * 2 * std::numbers::pi * p.frequency * p.dt;
  if (wall_step >= 0.5 * p.skin)
    throw InvalidParameter("gamma", "with frequency " + num(p.frequency) + " and dt " + num(p.dt) +
                                        " the walls would move " + num(wall_step) +
                                        " per step at their fastest (A Omega dt, A = gamma L0/2), not below "
                                        "half the skin (" + num(0.5 * p.skin) + "); lower gamma, frequency or dt");
  const double total_steps = steps_per_cycle * (p.transient_cycles + p.measured_cycles);
  if (total_steps > 1e13)
    throw InvalidParameter("measured_cycles", "the shear would take " + num(total_steps) +
                                                  " steps, more than 1e13");
}

}  // namespace dilatancy
