#include "paper_claims.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace dilatancy::service {

namespace {

using Json = nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- The paper's numbers and this checker's thresholds --------------------------------------
// Each claim's "statement" and "test" strings quote these values: change both together.

// Claims 1, 6, 7 are about the μ = 1.0 curves (Sec. 3: "let us focus on the results for μ=1.0").
constexpr double kFrictionalMu = 1.0;
// Claim 1: "δφ is zero for γ0,eff < 10^-4, while it takes finite value for γ0,eff > 10^-4".
constexpr double kOnsetGamma = 1e-4;
// Claim 1: "zero" and "finite" on the scale of the curve, as in the paper's Fig. 4: below this
// fraction of the curve's largest |δφ| a value is zero whatever its significance (a packing's
// elastic response moves φ by ~1e-9 at γ0,eff = 1e-6, significant against a between-seed se of
// ~5e-10 but no density change), and a finite value must exceed it.
constexpr double kZeroFraction = 0.01;
// Claims 2, 3: a curve's largest γ0,eff is a "large strain amplitude" from this on (the paper's
// grid ends at 1).
constexpr double kLargeGamma = 0.1;
// Claims 4, 5a: "small friction coefficients" (Sec. 3: "for μ ≤ 0.01").
constexpr double kSmallMu = 0.01;
// Claims 5a, 5b: two δφ_max are "almost" equal when within this fraction of their mean (or
// within the noise), and differ "strongly" when beyond it and beyond the noise.
constexpr double kSameMaxTolerance = 0.30;
// Claim 5: the two pressures of Figs. 2 and 3.
constexpr double kHighPressure = 2.0e-3;
constexpr double kLowPressure = 2.0e-4;
// Claim 5c: "compaction disappears for μ > 0.1 at P̂ = 2.0×10^-3".
constexpr double kCompactionGoneMu = 0.1;
// Claim 5d: "while it survives even for μ = 0.4 at P̂ = 2.0×10^-4".
constexpr double kCompactionSurvivesMu = 0.4;
// Claim 6: the spread of δφ over P̂ at one γ0,eff is "only a little" up to this fraction of the
// largest |δφ| on the μ = 1 curves (or within the noise).
constexpr double kPressureSpreadTolerance = 0.25;
// Claim 7: the G′ plateau is the mean over this many smallest-γ points, and γ_S is where G′
// first falls below this fraction of it: the "bending point" of G′(γ0,eff) of the companion
// paper (Ishima & Hayakawa, PRE 101, 042902 (2020)), made operational.
constexpr int kPlateauPoints = 2;
constexpr double kSofteningFraction = 0.5;
// γ_Y, the yielding strain (issue 31): where the stroboscopic displacement of a curve first
// exceeds kYieldFactor times its reversible floor, the mean square at the curve's smallest
// γ0,eff (the floor of rattlers and creep, stroboscopic.hpp).
constexpr double kYieldFactor = 10;
// Claim 7: slopes d log γ / d log P̂ need pressures spanning at least this factor; "can be scaled
// by pressure" is a slope of at least kScalingSlope, "little depends" one of at most kFlatSlope
// in size (a factor 10 in P̂ moves γ_S by at least 10^0.5 ≈ 3 and γ_c by at most 10^0.25 ≈ 1.8).
constexpr double kMinPressureSpan = 10.0;
constexpr double kScalingSlope = 0.5;
constexpr double kFlatSlope = 0.25;

// Claim 9: "zero for γ0,eff < 10^-4 ... finite value for γ0,eff > 10^-4" read on the paper's grid (a
// point a decade): the onset of dilatancy γ_c at μ = 1 must lie within this factor of 1e-4
// (1e-5 <= γ_c <= 1e-3: δφ significantly negative from the first decade above 1e-4 on).
constexpr double kOnsetTolerance = 10.0;

// Said once in the output, because every claim's test relies on it.
constexpr const char* kMethod =
    "Results are grouped into points (P̂, μ, γ0,eff), values equal to 9 significant digits being "
    "one group; the same seed twice in a group is one sample (their mean). Every test uses the "
    "between-seed standard error se = sd/sqrt(k) over the k seeds of a point, never a run's own "
    "error (3-250x smaller than the seed-to-seed scatter). Significantly positive: mean - z*se > "
    "0; significantly negative: mean + z*se < 0; consistent with zero: |mean| <= z*se; a "
    "difference of two points has se = sqrt(se1^2 + se2^2). A point with fewer than min_seeds "
    "seeds decides nothing: its test is undecided. Tests combine in three-valued logic: 'every' "
    "fails if one decided test fails and holds only if all are decided and hold; 'some' holds if "
    "one decided test holds and fails only if all are decided and fail; an empty set of needed "
    "points is undecided. Undecided is reported as 'not enough data'.";

// ---- Points: results grouped over seeds -----------------------------------------------------

// Values equal to 9 significant digits are one group (as GET /api/results/aggregate): two sweeps
// computing the same log range of γ may differ in the last bits.
double group_key(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.8e", v);
  return std::strtod(buf, nullptr);
}

bool same(double a, double b) { return group_key(a) == group_key(b); }

struct Stats {
  int n = 0;
  double mean = kNaN;
  double sd = kNaN, se = kNaN;  // between the samples; NaN for n < 2
};

Stats stats_of(const std::vector<double>& samples) {
  Stats s;
  s.n = static_cast<int>(samples.size());
  if (s.n == 0) return s;
  double sum = 0;
  for (double x : samples) sum += x;
  s.mean = sum / s.n;
  if (s.n < 2) return s;
  double squares = 0;
  for (double x : samples) squares += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(squares / (s.n - 1));
  s.se = s.sd / std::sqrt(static_cast<double>(s.n));
  return s;
}

struct Point {
  double pressure = 0, mu = 0, gamma = 0;    // the group's key values
  std::vector<long long> job_ids;            // the jobs that gave a finite value, ascending
  Stats delta_phi, storage_modulus;          // over seeds
  Stats stroboscopic_msd;                    // over seeds
  double delta_phi_err = kNaN, phi0 = kNaN;  // means over seeds
  double irreversible_fraction = kNaN;       // mean over seeds
  bool usable = false;                       // δφ from at least min_seeds seeds: may decide a test
  bool storage_usable = false;               // G′ likewise
};

std::vector<Point> group_points(const std::vector<ClaimResult>& results, int min_seeds) {
  struct Samples {
    std::vector<double> delta_phi, delta_phi_err, phi0, storage_modulus, msd, irreversible;
  };
  struct Group {
    std::map<long long, Samples> by_seed;
    std::set<long long> job_ids;
  };
  std::map<std::tuple<double, double, double>, Group> groups;  // ordered by pressure, mu, gamma
  for (const ClaimResult& r : results) {
    // A result that cannot be placed, or that measured nothing, is ignored.
    if (!std::isfinite(r.pressure) || !std::isfinite(r.mu) || !std::isfinite(r.gamma)) continue;
    if (!std::isfinite(r.delta_phi) && !std::isfinite(r.delta_phi_err) && !std::isfinite(r.phi0) &&
        !std::isfinite(r.storage_modulus))
      continue;
    Group& g = groups[{group_key(r.pressure), group_key(r.mu), group_key(r.gamma)}];
    g.job_ids.insert(r.job_id);
    Samples& s = g.by_seed[r.seed];
    const auto add = [](std::vector<double>& to, double v) {
      if (std::isfinite(v)) to.push_back(v);
    };
    add(s.delta_phi, r.delta_phi);
    add(s.delta_phi_err, r.delta_phi_err);
    add(s.phi0, r.phi0);
    add(s.storage_modulus, r.storage_modulus);
    add(s.msd, r.stroboscopic_msd);
    add(s.irreversible, r.irreversible_fraction);
  }

  std::vector<Point> points;
  for (const auto& [key, g] : groups) {
    // One sample per seed: a deterministic engine gives a repeated seed the same value, which
    // would otherwise shrink the between-seed error towards zero.
    std::vector<double> delta_phi, delta_phi_err, phi0, storage_modulus, msd, irreversible;
    const auto add_mean = [](std::vector<double>& to, const std::vector<double>& of_seed) {
      if (!of_seed.empty()) to.push_back(stats_of(of_seed).mean);
    };
    for (const auto& [seed, s] : g.by_seed) {
      add_mean(delta_phi, s.delta_phi);
      add_mean(delta_phi_err, s.delta_phi_err);
      add_mean(phi0, s.phi0);
      add_mean(storage_modulus, s.storage_modulus);
      add_mean(msd, s.msd);
      add_mean(irreversible, s.irreversible);
    }
    Point p;
    std::tie(p.pressure, p.mu, p.gamma) = key;
    p.job_ids.assign(g.job_ids.begin(), g.job_ids.end());
    p.delta_phi = stats_of(delta_phi);
    p.storage_modulus = stats_of(storage_modulus);
    p.stroboscopic_msd = stats_of(msd);
    p.irreversible_fraction = stats_of(irreversible).mean;
    p.delta_phi_err = stats_of(delta_phi_err).mean;
    p.phi0 = stats_of(phi0).mean;
    p.usable = p.delta_phi.n >= min_seeds;
    p.storage_usable = p.storage_modulus.n >= min_seeds;
    points.push_back(std::move(p));
  }
  return points;
}

using CurveKey = std::pair<double, double>;  // (pressure, mu)
using Curve = std::vector<const Point*>;     // ascending γ0,eff

// The points and their curves; the curves point into `points`, so a Table is never copied.
struct Table {
  Table(const std::vector<ClaimResult>& results, const ClaimOptions& options)
      : points(group_points(results, options.min_seeds)), z(options.z), min_seeds(options.min_seeds) {
    for (const Point& p : points) {  // sorted by pressure, mu, gamma: each curve comes out sorted
      if (p.delta_phi.n > 0) delta_phi_curves[{p.pressure, p.mu}].push_back(&p);
      if (p.storage_modulus.n > 0) storage_curves[{p.pressure, p.mu}].push_back(&p);
      if (p.stroboscopic_msd.n > 0 && p.gamma > 0) strobe_curves[{p.pressure, p.mu}].push_back(&p);
    }
  }
  Table(const Table&) = delete;
  Table& operator=(const Table&) = delete;

  std::vector<Point> points;
  std::map<CurveKey, Curve> delta_phi_curves;  // the points with a finite δφ
  std::map<CurveKey, Curve> storage_curves;    // the points with a finite G′
  std::map<CurveKey, Curve> strobe_curves;     // the sheared points with a stroboscopic displacement
  double z;
  int min_seeds;
};

// ---- Wording ---------------------------------------------------------------------------------

std::string fmt(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "undefined" : (v > 0 ? "inf" : "-inf");
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string at_curve(double pressure, double mu) { return "P̂ = " + fmt(pressure) + ", μ = " + fmt(mu); }

std::string at_point(const Point& p) { return at_curve(p.pressure, p.mu) + ", γ0,eff = " + fmt(p.gamma); }

std::string seeds_text(int n) { return std::to_string(n) + (n == 1 ? " seed" : " seeds"); }

// ---- Three-valued tests -----------------------------------------------------------------------

enum class Truth { holds, fails, unknown };

const char* verdict_name(Truth t) {
  switch (t) {
    case Truth::holds:
      return "holds";
    case Truth::fails:
      return "fails";
    case Truth::unknown:
      break;
  }
  return "not enough data";
}

// Kleene's three-valued logic: an undecided test (too few seeds) can neither make "every" hold
// nor make "some" fail; a claim with no needed point at all is undecided, not vacuously true.
Truth every(const std::vector<Truth>& truths) {
  if (truths.empty()) return Truth::unknown;
  bool all_decided = true;
  for (Truth t : truths) {
    if (t == Truth::fails) return Truth::fails;
    if (t == Truth::unknown) all_decided = false;
  }
  return all_decided ? Truth::holds : Truth::unknown;
}

Truth some(const std::vector<Truth>& truths) {
  if (truths.empty()) return Truth::unknown;
  bool all_decided = true;
  for (Truth t : truths) {
    if (t == Truth::holds) return Truth::holds;
    if (t == Truth::unknown) all_decided = false;
  }
  return all_decided ? Truth::fails : Truth::unknown;
}

struct Role {
  const Point* point;
  std::string role;
};

struct Check {
  Truth truth = Truth::unknown;
  std::string text;  // the clause with the deciding numbers
  // How far from flipping, positive on the holding side (in z units for significance tests).
  // Only picks which clause a reason quotes; never decides anything.
  double slack = 0;
  std::vector<Role> evidence;
};

Check undecided(std::string text, std::vector<Role> evidence = {}) {
  return {Truth::unknown, std::move(text), 0, std::move(evidence)};
}

// A value with its between-seed standard error; known only from points with enough seeds.
struct Estimate {
  double value = kNaN, se = kNaN;
  bool known = false;
  std::string text;  // what it is, with its numbers
};

Estimate estimate_of(const Point& p, int min_seeds) {
  Estimate e{p.delta_phi.mean, p.delta_phi.se, p.usable, at_point(p)};
  if (p.usable)
    e.text += ": δφ = " + fmt(e.value) + " ± " + fmt(e.se) + " (" + seeds_text(p.delta_phi.n) + ")";
  else
    e.text += ": only " + seeds_text(p.delta_phi.n) + " (fewer than " + std::to_string(min_seeds) + ")";
  return e;
}

Estimate difference(const Estimate& a, const Estimate& b, const std::string& what) {
  Estimate d{a.value - b.value, std::hypot(a.se, b.se), a.known && b.known, what};
  d.text += d.known ? " = " + fmt(d.value) + " ± " + fmt(d.se) : " undecided (" + (a.known ? b.text : a.text) + ")";
  return d;
}

double z_score(const Estimate& e) {
  if (e.se > 0) return e.value / e.se;
  return e.value > 0 ? kInf : (e.value < 0 ? -kInf : 0.0);
}

enum class Expect { positive, negative, nonzero, zero, not_positive };

// The significance tests, all on the between-seed standard error.
Check significance(const Estimate& e, Expect expect, double z, std::vector<Role> evidence) {
  if (!e.known) return undecided(e.text, std::move(evidence));
  const double t = z_score(e);
  struct Outcome {
    bool ok;
    double slack;
    const char* yes;
    const char* no;
  };
  Outcome o{};
  switch (expect) {
    case Expect::positive:
      o = {e.value - z * e.se > 0, t - z, "significantly positive", "not significantly positive"};
      break;
    case Expect::negative:
      o = {e.value + z * e.se < 0, -t - z, "significantly negative", "not significantly negative"};
      break;
    case Expect::nonzero:
      o = {std::abs(e.value) > z * e.se, std::abs(t) - z, "significantly nonzero", "consistent with zero"};
      break;
    case Expect::zero:
      o = {std::abs(e.value) <= z * e.se, z - std::abs(t), "consistent with zero", "significantly nonzero"};
      break;
    case Expect::not_positive:
      o = {e.value - z * e.se <= 0, z - t, "not significantly positive", "significantly positive"};
      break;
  }
  return {o.ok ? Truth::holds : Truth::fails, e.text + " (" + fmt(t) + " se): " + (o.ok ? o.yes : o.no), o.slack,
          std::move(evidence)};
}

enum class Combine { every, some };

struct Verdict {
  Truth truth = Truth::unknown;
  std::string reason;
};

// The verdict of a set of checks, and the clause that explains it: the decisive failure, the
// closest call among the holding checks, or the first undecided one.
Verdict combine(Combine how, const std::vector<Check>& checks, const std::string& when_empty) {
  if (checks.empty()) return {Truth::unknown, when_empty};
  std::vector<Truth> truths;
  int held = 0, failed = 0, open = 0;
  for (const Check& c : checks) {
    truths.push_back(c.truth);
    (c.truth == Truth::holds ? held : c.truth == Truth::fails ? failed : open) += 1;
  }
  const Truth truth = how == Combine::every ? every(truths) : some(truths);
  const auto pick = [&](Truth want, bool smallest) {
    const Check* best = nullptr;
    for (const Check& c : checks)
      if (c.truth == want && (!best || (smallest ? c.slack < best->slack : c.slack > best->slack))) best = &c;
    return best;
  };
  const std::string of = " of " + std::to_string(checks.size());
  const bool several = checks.size() > 1;
  if (truth == Truth::unknown) {
    const std::string text = pick(Truth::unknown, true)->text;
    if (!several) return {truth, text};
    return {truth, text + " (" + std::to_string(open) + of + " undecided, none " +
                       (how == Combine::every ? "fails)" : "holds)")};
  }
  if (how == Combine::every) {
    if (truth == Truth::holds)
      return {truth, several ? "all " + std::to_string(held) + " hold, the closest: " + pick(truth, true)->text
                             : pick(truth, true)->text};
    return {truth, pick(truth, true)->text + (several ? " (" + std::to_string(failed) + of + " fail)" : "")};
  }
  if (truth == Truth::holds)
    return {truth, pick(truth, false)->text + (several ? " (" + std::to_string(held) + of + " hold)" : "")};
  return {truth, several ? "none" + of + " holds, the closest: " + pick(truth, false)->text : pick(truth, false)->text};
}

// A set of checks folded into one, so that a claim is always "every" over its checks.
Check nested(Combine how, const std::string& label, const std::vector<Check>& checks, const std::string& when_empty) {
  const Verdict v = combine(how, checks, when_empty);
  Check c{v.truth, label + ": " + v.reason, 0, {}};
  bool first = true;
  for (const Check& part : checks) {
    if (part.truth != Truth::unknown) {
      if (first) c.slack = part.slack;
      c.slack = how == Combine::every ? std::min(c.slack, part.slack) : std::max(c.slack, part.slack);
      first = false;
    }
    c.evidence.insert(c.evidence.end(), part.evidence.begin(), part.evidence.end());
  }
  return c;
}

// ---- Claims -----------------------------------------------------------------------------------

struct Claim {
  int id = 0;
  std::string statement, test;
  Verdict verdict;
  std::vector<Check> checks;
  Json extra = Json::object();  // claim-specific fields (claim 5's parts, claim 7's slopes)
};

Claim make_claim(int id, std::string statement, std::string test) {
  Claim c;
  c.id = id;
  c.statement = std::move(statement);
  c.test = std::move(test);
  return c;
}

std::vector<const Curve*> curves_at_mu(const Table& t, double mu) {
  std::vector<const Curve*> out;
  for (const auto& [key, curve] : t.delta_phi_curves)
    if (same(key.second, mu)) out.push_back(&curve);
  return out;
}

// What "zero" and "finite" are measured against on a curve (claim 1): kZeroFraction of its largest
// |δφ| over the points with enough seeds. The paper reads its plots: a change that small is no
// change on them, however significant against seeds that agree that well.
double curve_resolution(const Curve& curve, const Table& t) {
  double scale = 0;
  for (const Point* p : curve)
    if (const Estimate e = estimate_of(*p, t.min_seeds); e.known) scale = std::max(scale, std::abs(e.value));
  return kZeroFraction * scale;
}

// Compaction (claims 4, 5c, 5d, 8), as claim 1 reads "finite": δφ significantly positive AND
// above the curve's resolution. want_compaction: the check holds when there is compaction;
// else when there is none (not significantly positive, or below the resolution).
Check compaction(const Estimate& e, bool want_compaction, double resolution, double z, std::vector<Role> evidence) {
  Check c = significance(e, want_compaction ? Expect::positive : Expect::not_positive, z, std::move(evidence));
  const bool significant = want_compaction ? c.truth == Truth::holds : c.truth == Truth::fails;
  if (e.known && significant && e.value <= resolution) {
    c.truth = want_compaction ? Truth::fails : Truth::holds;
    c.text += ", but below the resolution (" + fmt(100 * kZeroFraction) + " % of the curve's largest |δφ| = " +
              fmt(resolution) + "): no compaction";
    c.slack = 0;
  }
  return c;
}

// Claim 1. Sec. 3: "From Fig. 4, δφ is zero for γ0,eff < 10^-4, while it takes finite value for
// γ0,eff > 10^-4."
Claim claim_onset(const Table& t) {
  Claim c = make_claim(
      1, "At μ = 1, δφ is zero for γ0,eff < 1e-4 while it takes finite value for γ0,eff > 1e-4 (Sec. 3, Fig. 4).",
      "For each P̂ with a μ = 1 curve: every point with γ0,eff < 1e-4 zero (|δφ| <= z*se, or below 1 % of the "
      "curve's largest |δφ|: the resolution of the paper's plot) and some point with γ0,eff > 1e-4 finite "
      "(|δφ| > z*se, two-sided: compaction or dilatancy, and above that 1 %); "
      "γ0,eff = 1e-4 itself is in neither set. Needed: at every such P̂ at least one point on each side. "
      "Between-seed se, z as given; points with fewer than min_seeds seeds are undecided.");
  for (const Curve* curve : curves_at_mu(t, kFrictionalMu)) {
    const double pressure = curve->front()->pressure;
    const double resolution = curve_resolution(*curve, t);
    const std::string small = " (" + fmt(100 * kZeroFraction) + " % of the curve's largest |δφ| = " + fmt(resolution) + ")";
    std::vector<Check> below, above;
    for (const Point* p : *curve) {
      const Estimate e = estimate_of(*p, t.min_seeds);
      if (p->gamma < kOnsetGamma) {
        Check c = significance(e, Expect::zero, t.z, {{p, "γ0,eff < 1e-4 at μ = 1: must be zero"}});
        if (c.truth == Truth::fails && std::abs(e.value) <= resolution) {
          c.truth = Truth::holds;
          c.text += ", but below the resolution" + small;
          c.slack = 0;
        }
        below.push_back(std::move(c));
      } else if (p->gamma > kOnsetGamma) {
        Check c = significance(e, Expect::nonzero, t.z, {{p, "γ0,eff > 1e-4 at μ = 1: some must be finite"}});
        if (c.truth == Truth::holds && std::abs(e.value) <= resolution) {
          c.truth = Truth::fails;
          c.text += ", but below the resolution" + small;
          c.slack = 0;
        }
        above.push_back(std::move(c));
      }
    }
    const std::string where = at_curve(pressure, kFrictionalMu);
    c.checks.push_back(
        nested(Combine::every, where + ", γ0,eff < 1e-4", below, where + ": no point with γ0,eff < 1e-4"));
    c.checks.push_back(
        nested(Combine::some, where + ", γ0,eff > 1e-4", above, where + ": no point with γ0,eff > 1e-4"));
  }
  c.verdict = combine(Combine::every, c.checks, "no μ = 1 results");
  return c;
}

// Claim 2. Sec. 3: "We found that dilatancy is always observable for large strain amplitude (see
// Fig. 2)"; Sec. 4: "dilatancy always takes place at large strain amplitude".
Claim claim_dilatancy_at_large_strain(const Table& t) {
  Claim c = make_claim(
      2, "Dilatancy (δφ < 0) is always observable at large strain amplitude, for every μ and P̂ (Secs. 3-4, Fig. 2).",
      "For every (P̂, μ) curve: at its largest γ0,eff, which must be >= 0.1 (else undecided), δφ significantly "
      "negative (δφ + z*se < 0, one-sided, between-seed se). Needed: each curve's largest-γ0,eff point with "
      "at least min_seeds seeds.");
  for (const auto& [key, curve] : t.delta_phi_curves) {
    const Point& top = *curve.back();
    if (top.gamma < kLargeGamma)
      c.checks.push_back(undecided(
          at_point(top) + ": the curve's largest γ0,eff is below " + fmt(kLargeGamma) + ", no large strain amplitude",
          {{&top, "largest γ0,eff of its curve, below 0.1"}}));
    else
      c.checks.push_back(significance(estimate_of(top, t.min_seeds), Expect::negative, t.z,
                                      {{&top, "largest γ0,eff of its (P̂, μ) curve: must be significantly negative"}}));
  }
  c.verdict = combine(Combine::every, c.checks, "no results");
  return c;
}

// Claim 3. Sec. 3: "We also found that dilatancy is enhanced as the friction coefficient
// increases."
Claim claim_dilatancy_grows_with_mu(const Table& t) {
  Claim c = make_claim(
      3, "Dilatancy is enhanced as the friction coefficient μ increases (Sec. 3, Fig. 2).",
      "For every P̂ with curves at two or more μ: at the largest γ0,eff of that P̂ (>= 0.1, else undecided), over "
      "the μ values having a point there (at least two, else undecided): δφ(largest μ) - δφ(smallest μ) "
      "significantly negative (difference + z*se < 0, se = sqrt(se1^2 + se2^2), between-seed), and no step "
      "between consecutive μ significantly positive (the wrong way). Needed: those points with at least "
      "min_seeds seeds.");
  std::map<double, std::vector<const Curve*>> by_pressure;  // curves in ascending μ
  for (const auto& [key, curve] : t.delta_phi_curves) by_pressure[key.first].push_back(&curve);
  for (const auto& [pressure, curves] : by_pressure) {
    if (curves.size() < 2) continue;  // one μ: nothing to compare
    double largest = -kInf;
    for (const Curve* curve : curves) largest = std::max(largest, curve->back()->gamma);
    std::vector<const Point*> at_largest;  // ascending μ
    for (const Curve* curve : curves)
      if (same(curve->back()->gamma, largest)) at_largest.push_back(curve->back());
    const std::string where = "P̂ = " + fmt(pressure) + ", γ0,eff = " + fmt(largest);
    if (largest < kLargeGamma) {
      c.checks.push_back(undecided(where + ": the largest γ0,eff at this P̂ is below " + fmt(kLargeGamma)));
      continue;
    }
    if (at_largest.size() < 2) {
      c.checks.push_back(undecided(where + ": only one μ reaches the largest γ0,eff of this P̂"));
      continue;
    }
    const Point& low = *at_largest.front();
    const Point& high = *at_largest.back();
    const Estimate span = difference(estimate_of(high, t.min_seeds), estimate_of(low, t.min_seeds),
                                     where + ": δφ(μ = " + fmt(high.mu) + ") - δφ(μ = " + fmt(low.mu) + ")");
    c.checks.push_back(
        significance(span, Expect::negative, t.z,
                     {{&high, "largest μ at the largest γ0,eff: must lie significantly below the smallest μ"},
                      {&low, "smallest μ at the largest γ0,eff"}}));
    for (std::size_t i = 0; i + 1 < at_largest.size(); ++i) {
      const Point& a = *at_largest[i];
      const Point& b = *at_largest[i + 1];
      const Estimate step = difference(estimate_of(b, t.min_seeds), estimate_of(a, t.min_seeds),
                                       where + ": step δφ(μ = " + fmt(b.mu) + ") - δφ(μ = " + fmt(a.mu) + ")");
      c.checks.push_back(
          significance(step, Expect::not_positive, t.z,
                       {{&a, "consecutive μ at the largest γ0,eff: no step significantly the wrong way"},
                        {&b, "consecutive μ at the largest γ0,eff: no step significantly the wrong way"}}));
    }
  }
  c.verdict = combine(Combine::every, c.checks, "no pressure has curves at two or more μ");
  return c;
}

// Claim 4. Sec. 3: "It is noteworthy that compaction appears at an intermediate strain amplitude
// for small friction coefficients."; Sec. 4: "compaction can be observed only for small μ at an
// intermediate strain amplitude".
Claim claim_compaction_at_small_mu(const Table& t) {
  Claim c = make_claim(
      4,
      "Compaction (δφ > 0) appears at an intermediate strain amplitude for small friction coefficients, μ <= 0.01 "
      "(Secs. 3-4, Fig. 2).",
      "For every (P̂, μ) curve with μ <= 0.01: some point with γ0,eff strictly between the curve's smallest and "
      "largest γ0,eff with δφ significantly positive (δφ - z*se > 0, one-sided, between-seed se) and above 1 % of "
      "the curve's largest |δφ| (claim 1's resolution). Needed: at least one such intermediate point per curve; "
      "points with fewer than min_seeds seeds are undecided.");
  for (const auto& [key, curve] : t.delta_phi_curves) {
    if (key.second > kSmallMu) continue;
    const double resolution = curve_resolution(curve, t);
    std::vector<Check> interior;
    for (const Point* p : curve)
      if (p->gamma > curve.front()->gamma && p->gamma < curve.back()->gamma)
        interior.push_back(
            compaction(estimate_of(*p, t.min_seeds), true, resolution, t.z,
                       {{p, "intermediate γ0,eff at μ <= 0.01: some must be significantly positive"}}));
    const std::string where = at_curve(key.first, key.second);
    c.checks.push_back(nested(Combine::some, where + ", intermediate γ0,eff", interior,
                              where + ": fewer than three γ0,eff, no intermediate one"));
  }
  c.verdict = combine(Combine::every, c.checks, "no curve with μ <= 0.01");
  return c;
}

// δφ_max of a curve: its point with the largest mean δφ. Defined (for the claims) only on a
// complete curve: a point with too few seeds might hold the maximum.
struct CurveMax {
  const Point* argmax = nullptr;  // among the points with enough seeds
  bool complete = false;          // every point of the curve has enough seeds
  int under_seeded = 0;
};

CurveMax curve_max(const Curve& curve) {
  CurveMax m;
  for (const Point* p : curve) {
    if (!p->usable) {
      ++m.under_seeded;
      continue;
    }
    if (!m.argmax || p->delta_phi.mean > m.argmax->delta_phi.mean) m.argmax = p;
  }
  m.complete = m.under_seeded == 0 && m.argmax;
  return m;
}

Estimate max_estimate(const Table& t, double pressure, double mu) {
  const std::string what = "δφ_max(" + at_curve(pressure, mu) + ")";
  const auto found = t.delta_phi_curves.find({pressure, mu});
  if (found == t.delta_phi_curves.end()) return {kNaN, kNaN, false, what + " undefined: no such curve"};
  const CurveMax m = curve_max(found->second);
  if (!m.complete)
    return {kNaN, kNaN, false,
            what + " undefined: " + std::to_string(m.under_seeded) + " of its " + std::to_string(found->second.size()) +
                " points have fewer than " + std::to_string(t.min_seeds) + " seeds"};
  const Point& p = *m.argmax;
  return {p.delta_phi.mean, p.delta_phi.se, true,
          what + " = " + fmt(p.delta_phi.mean) + " ± " + fmt(p.delta_phi.se) + " at γ0,eff = " + fmt(p.gamma) + " (" +
              seeds_text(p.delta_phi.n) + ")"};
}

std::vector<Role> max_role(const Table& t, double pressure, double mu) {
  const auto found = t.delta_phi_curves.find({pressure, mu});
  if (found == t.delta_phi_curves.end()) return {};
  const CurveMax m = curve_max(found->second);
  if (!m.argmax) return {};
  return {{m.argmax, "δφ_max of " + at_curve(pressure, mu) + (m.complete ? "" : " (incomplete curve)")}};
}

// Two δφ_max "almost" equal: their difference within z*se or within kSameMaxTolerance of their
// mean. "Strongly" different: beyond both.
Check compare_maxima(const Estimate& a, const Estimate& b, bool want_same, double z, const std::string& label,
                     std::vector<Role> evidence) {
  const Estimate d = difference(a, b, label);
  if (!d.known) return undecided(d.text, std::move(evidence));
  const double noise = z * d.se;
  const double tolerance = kSameMaxTolerance * std::abs(0.5 * (a.value + b.value));
  const double gap = std::abs(d.value);
  const bool within_noise = gap <= noise;
  const bool within_tolerance = gap <= tolerance;
  const bool is_same = within_noise || within_tolerance;
  const double noise_slack = d.se > 0 ? z - gap / d.se : (within_noise ? kInf : -kInf);
  const double tolerance_slack = tolerance > 0 ? z * (1 - gap / tolerance) : (within_tolerance ? kInf : -kInf);
  const std::string numbers = " (z*se = " + fmt(noise) + ", 30 % of their mean = " + fmt(tolerance) + ")";
  std::string verdict;
  if (within_noise)
    verdict = "within the noise";
  else if (within_tolerance)
    verdict = "within 30 % of their mean";
  else
    verdict = "beyond both the noise and 30 % of their mean";
  const double slack = want_same ? std::max(noise_slack, tolerance_slack) : -std::max(noise_slack, tolerance_slack);
  return {is_same == want_same ? Truth::holds : Truth::fails, d.text + numbers + ": " + verdict, slack,
          std::move(evidence)};
}

std::vector<Role> join(std::vector<Role> a, const std::vector<Role>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Claim 5. Sec. 3: "We confirm that δφ_max is almost independent of P̂ for μ ≤ 0.01 but it
// strongly depends on the pressure for μ ≥ 0.01. Moreover, compaction disappears for μ > 0.1 at
// P̂ = 2.0×10^-3 while it survives even for μ = 0.4 at P̂ = 2.0×10^-4."
Claim claim_compaction_maximum(const Table& t) {
  Claim c = make_claim(
      5,
      "δφ_max is almost independent of P̂ for μ <= 0.01 but strongly depends on the pressure for μ > 0.01; "
      "compaction disappears for μ > 0.1 at P̂ = 2e-3 while it survives even for μ = 0.4 at P̂ = 2e-4 (Sec. 3, Fig. 3).",
      "δφ_max(P̂, μ) = the largest mean δφ over the γ0,eff of the curve, with that point's between-seed se; "
      "defined only when every point of the curve has min_seeds seeds. Being the largest of noisy means it is "
      "biased upward (by up to about one se), which favours (d) and works against (c). "
      "(a) for every μ <= 0.01 with curves at two or more P̂, every pair of P̂: |δφ_max1 - δφ_max2| <= z*se "
      "(se = sqrt(se1^2 + se2^2)) or <= 30 % of |their mean|; "
      "(b) some μ > 0.01 (the paper's 'μ ≥ 0.01' minus the μ = 0.01 of (a)) where δφ_max at P̂ = 2e-3 and at "
      "2e-4 differ by more than both z*se and 30 % of |their mean|; "
      "(c) at P̂ = 2e-3 every μ > 0.1: no compaction, δφ_max not significantly positive (δφ_max - z*se <= 0) or "
      "below 1 % of the curve's largest |δφ| (claim 1's resolution); "
      "(d) at P̂ = 2e-4, μ = 0.4: compaction, δφ_max significantly positive (δφ_max - z*se > 0) and above that 1 %. "
      "Holds if all four hold, fails if one fails, else not enough data.");

  // (a) Pairs of pressures for each small μ.
  std::map<double, std::vector<double>> pressures_by_mu;  // ascending pressure
  for (const auto& [key, curve] : t.delta_phi_curves) pressures_by_mu[key.second].push_back(key.first);
  std::vector<Check> part_a, part_b, part_c, part_d;
  for (const auto& [mu, pressures] : pressures_by_mu) {
    if (mu > kSmallMu) continue;
    for (std::size_t i = 0; i < pressures.size(); ++i)
      for (std::size_t j = i + 1; j < pressures.size(); ++j)
        part_a.push_back(compare_maxima(
            max_estimate(t, pressures[i], mu), max_estimate(t, pressures[j], mu), true, t.z,
            "μ = " + fmt(mu) + ": δφ_max(P̂ = " + fmt(pressures[i]) + ") - δφ_max(P̂ = " + fmt(pressures[j]) + ")",
            join(max_role(t, pressures[i], mu), max_role(t, pressures[j], mu))));
  }
  // (b) The two pressures of Fig. 3, for each μ > 0.01 present at both.
  for (const auto& [mu, pressures] : pressures_by_mu) {
    if (mu <= kSmallMu) continue;
    const auto has = [&](double p) {
      return std::any_of(pressures.begin(), pressures.end(), [&](double q) { return same(p, q); });
    };
    if (!has(kHighPressure) || !has(kLowPressure)) continue;
    part_b.push_back(compare_maxima(
        max_estimate(t, kHighPressure, mu), max_estimate(t, kLowPressure, mu), false, t.z,
        "μ = " + fmt(mu) + ": δφ_max(P̂ = " + fmt(kHighPressure) + ") - δφ_max(P̂ = " + fmt(kLowPressure) + ")",
        join(max_role(t, kHighPressure, mu), max_role(t, kLowPressure, mu))));
  }
  // (c) Every μ > 0.1 at the high pressure; (d) μ = 0.4 at the low pressure.
  for (const auto& [key, curve] : t.delta_phi_curves) {
    const auto [pressure, mu] = key;
    const double resolution = curve_resolution(curve, t);
    if (same(pressure, kHighPressure) && mu > kCompactionGoneMu)
      part_c.push_back(
          compaction(max_estimate(t, pressure, mu), false, resolution, t.z, max_role(t, pressure, mu)));
    if (same(pressure, kLowPressure) && same(mu, kCompactionSurvivesMu))
      part_d.push_back(compaction(max_estimate(t, pressure, mu), true, resolution, t.z, max_role(t, pressure, mu)));
  }

  struct Part {
    const char* name;
    const char* statement;
    Combine how;
    const std::vector<Check>& checks;
    const char* when_empty;
  };
  const Part parts[] = {
      {"a", "δφ_max almost independent of P̂ for μ <= 0.01", Combine::every, part_a,
       "no μ <= 0.01 has curves at two pressures"},
      {"b", "δφ_max strongly depends on P̂ for μ > 0.01", Combine::some, part_b,
       "no μ > 0.01 has curves at both P̂ = 2e-3 and 2e-4"},
      {"c", "compaction disappears for μ > 0.1 at P̂ = 2e-3", Combine::every, part_c,
       "no curve with μ > 0.1 at P̂ = 2e-3"},
      {"d", "compaction survives at μ = 0.4 at P̂ = 2e-4", Combine::every, part_d, "no curve at μ = 0.4, P̂ = 2e-4"},
  };
  Json parts_json = Json::array();
  std::string reason;
  for (const Part& part : parts) {
    Check folded = nested(part.how, std::string("(") + part.name + ") " + part.statement, part.checks, part.when_empty);
    const Verdict v = combine(part.how, part.checks, part.when_empty);
    Json checks = Json::array();
    for (const Check& check : part.checks)
      checks.push_back({{"verdict", verdict_name(check.truth)}, {"text", check.text}});
    parts_json.push_back({{"part", part.name},
                          {"statement", part.statement},
                          {"verdict", verdict_name(v.truth)},
                          {"reason", v.reason},
                          {"checks", checks}});
    reason +=
        std::string(reason.empty() ? "" : "; ") + "(" + part.name + ") " + verdict_name(v.truth) + ": " + v.reason;
    c.checks.push_back(std::move(folded));
  }
  c.verdict = combine(Combine::every, c.checks, "");
  c.verdict.reason = reason;
  c.extra["parts"] = parts_json;
  return c;
}

// Claim 6. Sec. 3: "It is remarkable that δφ seems to depend on the pressure only a little."
// (about Fig. 4, μ = 1.0); Sec. 4: "dilatancy ... little depends on the confinement pressure".
Claim claim_little_pressure_dependence(const Table& t) {
  Claim c = make_claim(
      6, "At μ = 1, δφ(γ0,eff) depends on the pressure only a little (Sec. 3, Fig. 4).",
      "At μ = 1, for every γ0,eff with points at two or more P̂: the spread max - min of δφ over P̂ is at most "
      "25 % of the scale max |δφ| over all μ = 1 points with min_seeds seeds, or within z*se of the two extreme "
      "points (se = sqrt(se1^2 + se2^2), between-seed). Needed: μ = 1 curves at two or more P̂ sharing a "
      "γ0,eff; a γ0,eff where one of the points has fewer than min_seeds seeds is undecided.");
  const std::vector<const Curve*> curves = curves_at_mu(t, kFrictionalMu);
  double scale = kNaN;
  std::map<double, std::vector<const Point*>> by_gamma;
  for (const Curve* curve : curves)
    for (const Point* p : *curve) {
      by_gamma[p->gamma].push_back(p);
      if (p->usable)
        scale = std::isnan(scale) ? std::abs(p->delta_phi.mean) : std::max(scale, std::abs(p->delta_phi.mean));
    }
  const double tolerance = kPressureSpreadTolerance * scale;
  for (const auto& [gamma, points] : by_gamma) {
    if (points.size() < 2) continue;
    const std::string where = "μ = 1, γ0,eff = " + fmt(gamma);
    std::vector<Role> evidence;
    for (const Point* p : points) evidence.push_back({p, "μ = 1 at one γ0,eff over P̂: spread must be small"});
    const auto thin = std::find_if(points.begin(), points.end(), [](const Point* p) { return !p->usable; });
    if (thin != points.end()) {
      c.checks.push_back(undecided(where + ": " + estimate_of(**thin, t.min_seeds).text, std::move(evidence)));
      continue;
    }
    const auto [lowest, highest] =
        std::minmax_element(points.begin(), points.end(),
                            [](const Point* a, const Point* b) { return a->delta_phi.mean < b->delta_phi.mean; });
    const double spread = (*highest)->delta_phi.mean - (*lowest)->delta_phi.mean;
    const double noise = t.z * std::hypot((*highest)->delta_phi.se, (*lowest)->delta_phi.se);
    const bool ok = spread <= tolerance || spread <= noise;
    const double noise_slack = noise > 0 ? t.z * (1 - spread / noise) : (spread <= noise ? kInf : -kInf);
    const double tolerance_slack =
        tolerance > 0 ? t.z * (1 - spread / tolerance) : (spread <= tolerance ? kInf : -kInf);
    c.checks.push_back({ok ? Truth::holds : Truth::fails,
                        where + ": spread over " + std::to_string(points.size()) + " P̂ = " + fmt(spread) +
                            " (P̂ = " + fmt((*lowest)->pressure) + " to " + fmt((*highest)->pressure) +
                            ") vs 25 % of max |δφ| = " + fmt(tolerance) + " and z*se = " + fmt(noise) +
                            (ok ? ": small" : ": not small"),
                        std::max(noise_slack, tolerance_slack), std::move(evidence)});
  }
  const std::string when_empty =
      curves.size() < 2 ? "fewer than two pressures at μ = 1" : "no γ0,eff at μ = 1 is shared by two pressures";
  c.verdict = combine(Combine::every, c.checks, when_empty);
  return c;
}

// γ_c and γ_S of one (P̂, μ) curve.
struct CriticalStrain {
  double pressure = 0, mu = 0;
  double gamma_c = kNaN, gamma_c_lo = kNaN;
  std::string gamma_c_note;
  const Point* gamma_c_point = nullptr;
  const Point* gamma_c_below = nullptr;  // the grid point below γ_c, where δφ is not significantly negative
  double gamma_s = kNaN, plateau = kNaN;
  std::string gamma_s_note;
  const Point* gamma_s_below = nullptr;  // the grid points bracketing γ_S
  const Point* gamma_s_above = nullptr;
  double gamma_y = kNaN, floor = kNaN;
  std::string gamma_y_note;
  const Point* gamma_y_below = nullptr;  // the grid points bracketing γ_Y
  const Point* gamma_y_above = nullptr;
};

// γ_c: the smallest grid γ0,eff from which on δφ is significantly negative at it and at every
// larger γ0,eff (the onset of dilatancy); bracket [previous grid γ0,eff, γ_c].
void find_critical_strain(const Curve& curve, const Table& t, CriticalStrain& out) {
  std::size_t first = curve.size();
  for (std::size_t i = curve.size(); i-- > 0;) {
    const Point& p = *curve[i];
    if (!p.usable) {
      out.gamma_c_note = "undecided: " + estimate_of(p, t.min_seeds).text;
      return;
    }
    if (p.delta_phi.mean + t.z * p.delta_phi.se >= 0) break;
    first = i;
  }
  if (first == curve.size()) {
    out.gamma_c_note = curve.empty() ? "no δφ" : "δφ is not significantly negative at the largest γ0,eff";
    return;
  }
  out.gamma_c_point = curve[first];
  out.gamma_c = curve[first]->gamma;
  if (first > 0) {
    out.gamma_c_below = curve[first - 1];
    out.gamma_c_lo = curve[first - 1]->gamma;
  } else {
    out.gamma_c_note = "at the smallest γ0,eff of the grid: the onset may lie below it";
  }
}

// γ_S: where G′ first falls below kSofteningFraction of its plateau G′_0 (the mean over the
// kPlateauPoints smallest γ0,eff), interpolated linearly in log γ - log G′ between the bracketing
// grid points (in log γ - G′ when G′ there is not positive).
void find_softening_strain(const Curve& curve, CriticalStrain& out) {
  if (curve.size() < kPlateauPoints + 1) {
    out.gamma_s_note = "fewer than " + std::to_string(kPlateauPoints + 1) + " points with G′";
    return;
  }
  const auto thin = [&](const Point& p) {
    out.gamma_s_note = "undecided: " + at_point(p) + " has G′ from only " + seeds_text(p.storage_modulus.n);
  };
  double sum = 0;
  for (int i = 0; i < kPlateauPoints; ++i) {
    if (!curve[i]->storage_usable) return thin(*curve[i]);
    sum += curve[i]->storage_modulus.mean;
  }
  out.plateau = sum / kPlateauPoints;
  if (!(out.plateau > 0)) {
    out.gamma_s_note = "the G′ plateau is not positive";
    return;
  }
  const double target = kSofteningFraction * out.plateau;
  for (std::size_t i = 0; i < curve.size(); ++i) {
    const Point& p = *curve[i];
    if (!p.storage_usable) return thin(p);
    if (p.storage_modulus.mean >= target) continue;
    if (i == 0) {
      out.gamma_s_note = "G′ at the smallest γ0,eff is already below half the plateau";
      return;
    }
    const Point& prev = *curve[i - 1];
    if (!(prev.gamma > 0)) {
      out.gamma_s_note = "a bracketing γ0,eff is not positive";
      return;
    }
    const double g0 = prev.storage_modulus.mean, g1 = p.storage_modulus.mean;
    const double u = g1 > 0 ? std::log(target / g0) / std::log(g1 / g0) : (target - g0) / (g1 - g0);
    out.gamma_s = std::exp(std::log(prev.gamma) + u * std::log(p.gamma / prev.gamma));
    out.gamma_s_below = &prev;
    out.gamma_s_above = &p;
    return;
  }
  out.gamma_s_note = "G′ never falls below half its plateau on the grid";
}

// γ_Y: where the stroboscopic displacement first exceeds kYieldFactor × its floor (the mean
// square at the curve's smallest γ0,eff), interpolated linearly in log γ - log ⟨Δr²⟩ between the
// bracketing grid points; undefined where a point on the way has fewer than min_seeds seeds.
void find_yielding_strain(const Curve& curve, const Table& t, CriticalStrain& out) {
  if (curve.size() < 2) {
    out.gamma_y_note = "fewer than 2 sheared points with a stroboscopic displacement";
    return;
  }
  for (const Point* p : curve)
    if (p->stroboscopic_msd.n < t.min_seeds) {
      out.gamma_y_note = "undecided: " + at_point(*p) + " has a stroboscopic displacement from only " +
                         seeds_text(p->stroboscopic_msd.n);
      return;
    }
  out.floor = curve.front()->stroboscopic_msd.mean;
  if (!(out.floor > 0)) {
    out.gamma_y_note = "the reversible floor is not positive";
    return;
  }
  const double target = kYieldFactor * out.floor;
  for (std::size_t i = 1; i < curve.size(); ++i) {
    const Point& p = *curve[i];
    if (p.stroboscopic_msd.mean <= target) continue;
    const Point& prev = *curve[i - 1];
    const double m0 = prev.stroboscopic_msd.mean, m1 = p.stroboscopic_msd.mean;
    const double u = std::log(target / m0) / std::log(m1 / m0);
    out.gamma_y = std::exp(std::log(prev.gamma) + u * std::log(p.gamma / prev.gamma));
    out.gamma_y_below = &prev;
    out.gamma_y_above = &p;
    return;
  }
  out.gamma_y_note = "the stroboscopic displacement never exceeds " + fmt(kYieldFactor) + " × its floor on the grid";
}

std::vector<CriticalStrain> critical_strains(const Table& t) {
  std::set<CurveKey> keys;
  for (const auto& [key, curve] : t.delta_phi_curves) keys.insert(key);
  for (const auto& [key, curve] : t.storage_curves) keys.insert(key);
  for (const auto& [key, curve] : t.strobe_curves) keys.insert(key);
  std::vector<CriticalStrain> out;
  for (const CurveKey& key : keys) {
    CriticalStrain s;
    std::tie(s.pressure, s.mu) = key;
    const auto dphi = t.delta_phi_curves.find(key);
    if (dphi != t.delta_phi_curves.end())
      find_critical_strain(dphi->second, t, s);
    else
      s.gamma_c_note = "no δφ";
    const auto storage = t.storage_curves.find(key);
    if (storage != t.storage_curves.end())
      find_softening_strain(storage->second, s);
    else
      s.gamma_s_note = "no G′";
    const auto strobe = t.strobe_curves.find(key);
    if (strobe != t.strobe_curves.end())
      find_yielding_strain(strobe->second, t, s);
    else
      s.gamma_y_note = "no stroboscopic displacement (results of an engine before issue 31)";
    out.push_back(std::move(s));
  }
  return out;
}

// Least-squares slope of log y against log x.
double log_slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += std::log(x[i]), my += std::log(y[i]);
  mx /= static_cast<double>(x.size());
  my /= static_cast<double>(x.size());
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (std::log(x[i]) - mx) * (std::log(y[i]) - my);
    sxx += (std::log(x[i]) - mx) * (std::log(x[i]) - mx);
  }
  return sxy / sxx;
}

// Claim 7. Sec. 3: "In the previous paper, we reported that the softening point characterized by
// the critical strain amplitude γ_S corresponding to the bending point of shear modulus can be
// scaled by pressure, while the critical strain for dilatancy little depends on the pressure."
Claim claim_critical_strains(const std::vector<CriticalStrain>& strains) {
  Claim c = make_claim(
      7,
      "At μ = 1 the softening strain γ_S (bending point of G′) scales with the pressure, while the critical "
      "strain for dilatancy γ_c little depends on it (Sec. 3, after PRE 101, 042902 (2020)).",
      "Per P̂ at μ = 1: γ_c = the smallest grid γ0,eff from which on δφ is significantly negative (δφ + z*se < 0, "
      "between-seed se) at it and at every larger γ0,eff (undefined if a point on the way has fewer than "
      "min_seeds seeds); γ_S = where G′ first falls below half the plateau G′_0 = mean G′ of the two smallest "
      "γ0,eff, interpolated linearly in log γ - log G′ (undefined if never, or if a G′ point on the way has "
      "fewer than min_seeds seeds). Needed: both defined at two or more P̂ spanning a factor >= 10 (pressures "
      "where either is undefined are left out). Slopes s = d log γ / d log P̂ by least squares over those P̂: "
      "holds if s_S >= 0.5 ('can be scaled by pressure') and |s_c| <= 0.25 ('little depends'), fails otherwise.");
  std::vector<double> pressures, gamma_c, gamma_s;
  std::vector<std::string> left_out;
  std::vector<Role> evidence;
  for (const CriticalStrain& s : strains) {
    if (!same(s.mu, kFrictionalMu)) continue;
    if (std::isfinite(s.gamma_c) && std::isfinite(s.gamma_s) && s.pressure > 0 && s.gamma_c > 0 && s.gamma_s > 0) {
      pressures.push_back(s.pressure);
      gamma_c.push_back(s.gamma_c);
      gamma_s.push_back(s.gamma_s);
      const std::string at = " at P̂ = " + fmt(s.pressure);
      evidence.push_back({s.gamma_c_point, "γ_c" + at + ": δφ significantly negative from here on"});
      evidence.push_back({s.gamma_c_below, "γ_c" + at + ": grid point below (δφ not significantly negative)"});
      evidence.push_back({s.gamma_s_below, "γ_S" + at + ": grid point below (G′ above half the plateau)"});
      evidence.push_back({s.gamma_s_above, "γ_S" + at + ": grid point above (G′ below half the plateau)"});
    } else {
      std::string why;
      if (!std::isfinite(s.gamma_c)) why += "γ_c undefined (" + s.gamma_c_note + ")";
      if (!std::isfinite(s.gamma_s))
        why += (why.empty() ? "" : ", ") + std::string("γ_S undefined (") + s.gamma_s_note + ")";
      if (why.empty()) why = "not positive";
      left_out.push_back("P̂ = " + fmt(s.pressure) + ": " + why);
    }
  }
  std::string left_out_text;
  for (const std::string& s : left_out) left_out_text += "; " + s;
  const double span = pressures.empty() ? 0
                                        : *std::max_element(pressures.begin(), pressures.end()) /
                                              *std::min_element(pressures.begin(), pressures.end());
  // 9-digit group keys: a factor of 10 may come out a hair below 10.
  if (pressures.size() < 2 || span < kMinPressureSpan * (1 - 1e-8)) {
    c.checks.push_back(undecided("γ_c and γ_S are both defined at " + std::to_string(pressures.size()) +
                                     " pressure(s) at μ = 1, spanning a factor " + fmt(span) +
                                     "; the slopes need two or more spanning a factor 10" + left_out_text,
                                 evidence));
  } else {
    const double slope_s = log_slope(pressures, gamma_s);
    const double slope_c = log_slope(pressures, gamma_c);
    std::string listing;
    for (std::size_t i = 0; i < pressures.size(); ++i)
      listing += std::string(i ? ", " : "") + "P̂ = " + fmt(pressures[i]) + ": γ_S = " + fmt(gamma_s[i]) +
                 ", γ_c = " + fmt(gamma_c[i]);
    c.checks.push_back({slope_s >= kScalingSlope ? Truth::holds : Truth::fails,
                        "s_S = d log γ_S / d log P̂ = " + fmt(slope_s) + (slope_s >= kScalingSlope ? " >= " : " < ") +
                            fmt(kScalingSlope) + " (" + listing + ")",
                        slope_s - kScalingSlope, evidence});
    c.checks.push_back({std::abs(slope_c) <= kFlatSlope ? Truth::holds : Truth::fails,
                        "s_c = d log γ_c / d log P̂ = " + fmt(slope_c) +
                            (std::abs(slope_c) <= kFlatSlope ? ", |s_c| <= " : ", |s_c| > ") + fmt(kFlatSlope) + " (" +
                            listing + ")",
                        kFlatSlope - std::abs(slope_c),
                        {}});
    c.extra["slopes"] = {{"gamma_s", slope_s}, {"gamma_c", slope_c}, {"pressures", pressures}};
  }
  c.verdict = combine(Combine::every, c.checks, "");
  return c;
}

// Claim 8. Sec. 4: "compaction can be observed only for small μ at an intermediate strain
// amplitude"; Sec. 3: at P̂ = 2.0×10^-3 compaction "disappears for μ > 0.1", and at μ = 1 δφ depends
// on P̂ "only a little" (Fig. 4). Together: at μ = 1 no compaction at any P̂.
Claim claim_no_compaction_at_high_friction(const Table& t) {
  Claim c = make_claim(
      8,
      "At μ = 1 there is no compaction at any P̂: δφ is nowhere significantly positive (Sec. 4: compaction "
      "only for small μ; Sec. 3: none for μ > 0.1 at P̂ = 2e-3, and at μ = 1 P̂ matters only a little).",
      "For each P̂ with a μ = 1 curve: no point compaction — not significantly positive (δφ - z*se <= 0, "
      "one-sided, between-seed se) or below 1 % of the curve's largest |δφ| (claim 1's resolution) — so in "
      "particular not its δφ_max. Needed: each point with at least min_seeds seeds.");
  for (const Curve* curve : curves_at_mu(t, kFrictionalMu)) {
    const double pressure = curve->front()->pressure;
    const std::string where = at_curve(pressure, kFrictionalMu);
    const double resolution = curve_resolution(*curve, t);
    std::vector<Check> points;
    for (const Point* p : *curve)
      points.push_back(compaction(estimate_of(*p, t.min_seeds), false, resolution, t.z,
                                  {{p, "μ = 1: must not be compaction"}}));
    c.checks.push_back(nested(Combine::every, where, points, where + ": no points"));
  }
  c.verdict = combine(Combine::every, c.checks, "no μ = 1 results");
  return c;
}

// Claim 9. Sec. 3 (Fig. 4): at μ = 1 δφ "takes finite value for γ0,eff > 10^-4"; with claim 8 (no
// compaction at μ = 1) those finite values are dilatancy, so its onset γ_c lies near 1e-4 at every
// P̂ (claim 7 tests only that γ_c does not scale with P̂; this tests where it is).
Claim claim_dilatancy_onset_near_the_papers(const Table& t, const std::vector<CriticalStrain>& strains) {
  Claim c = make_claim(
      9,
      "At μ = 1 dilatancy sets in near γ0,eff = 1e-4 at every P̂: δφ is significantly negative from the first "
      "decade above 1e-4 on (Sec. 3, Fig. 4, read with claim 8).",
      "Per P̂ at μ = 1: γ_c as in claim 7 (the smallest grid γ0,eff from which on δφ is significantly negative at "
      "it and at every larger γ0,eff, up to the curve's largest) must be defined and within a decade of the "
      "paper's 1e-4, 1e-5 <= γ_c <= 1e-3 (its grid's spacing); its distance from 1e-4 in decades is reported. "
      "Undecided where a point on the way has fewer than min_seeds seeds, where the curve has no onset and does "
      "not reach 1e-3, or where γ_c > 1e-3 but the grid point below it is under 1e-3.");
  const double upper = kOnsetGamma * kOnsetTolerance, lower = kOnsetGamma / kOnsetTolerance;
  const double margin = 1 + 1e-8;  // 9-digit group keys: a decade may come out a hair off
  Json onsets = Json::array();
  for (const CriticalStrain& s : strains) {
    if (!same(s.mu, kFrictionalMu) || s.gamma_c_note == "no δφ") continue;  // a G′-only curve
    const std::string where = at_curve(s.pressure, kFrictionalMu);
    if (!std::isfinite(s.gamma_c)) {
      // Not negative at the largest γ0,eff: no onset on this grid — against the paper only if the
      // grid reaches past 1e-3, where it says δφ is finite.
      const Point* largest = nullptr;
      if (const auto found = t.delta_phi_curves.find({s.pressure, s.mu}); found != t.delta_phi_curves.end())
        largest = found->second.back();
      const bool decided = s.gamma_c_note.rfind("undecided", 0) != 0 && largest && largest->gamma >= upper / margin;
      c.checks.push_back({decided ? Truth::fails : Truth::unknown,
                          where + ": γ_c undefined (" + s.gamma_c_note + ")" +
                              (decided ? "" : ", and the grid does not reach 1e-3 decided"),
                          -kInf, {}});
      onsets.push_back({{"pressure", s.pressure}, {"gamma_c", nullptr}, {"decades_from_paper", nullptr}});
      continue;
    }
    const double decades = std::log10(s.gamma_c / kOnsetGamma);
    const bool near = s.gamma_c <= upper * margin && s.gamma_c >= lower / margin;
    // γ_c is a grid point: the onset lies in (the point below, γ_c]. Past 1e-3 with the point below
    // it short of 1e-3, or none below it at all, the grid cannot tell.
    const bool bracket_straddles =
        s.gamma_c > upper * margin && (!std::isfinite(s.gamma_c_lo) || s.gamma_c_lo < upper / margin);
    std::vector<Role> evidence{{s.gamma_c_point, "γ_c at " + where + ": δφ significantly negative from here on"}};
    if (s.gamma_c_below) evidence.push_back({s.gamma_c_below, "γ_c at " + where + ": grid point below"});
    c.checks.push_back({near ? Truth::holds : (bracket_straddles ? Truth::unknown : Truth::fails),
                        where + ": γ_c = " + fmt(s.gamma_c) + ", " + fmt(decades) + " decades from the paper's 1e-4" +
                            (near ? " (within a decade)"
                                  : bracket_straddles ? " (its bracket reaches below 1e-3: the grid cannot tell)"
                                                      : " (beyond a decade)"),
                        std::min(std::log10(upper / s.gamma_c), std::log10(s.gamma_c / lower)), std::move(evidence)});
    onsets.push_back({{"pressure", s.pressure}, {"gamma_c", s.gamma_c}, {"decades_from_paper", decades}});
  }
  c.extra["onsets"] = onsets;
  c.verdict = combine(Combine::every, c.checks, "no μ = 1 results");
  return c;
}

// Claim 10. Sec. 3: "Note that the trajectories of particles are reversible for the strain
// amplitude a little larger than γ_S as in Refs. [Bohy17, Otsuki21]. Our results suggest that
// the critical condition of dilatancy is not related to the softening point but the yielding
// point." The yielding point measured (issue 31): γ_Y from the stroboscopic displacement.
Claim claim_onset_follows_yielding(const std::vector<CriticalStrain>& strains) {
  Claim c = make_claim(
      10,
      "At μ = 1 the onset of dilatancy follows the yielding point, not the softening point: the critical strain "
      "γ_c lies closer to the yielding strain γ_Y than to the softening strain γ_S at every P̂ (Sec. 3, after "
      "Fig. 4).",
      "Per P̂ at μ = 1 where γ_c, γ_S (both as in claim 7) and γ_Y are defined: γ_Y = where the stroboscopic "
      "displacement (the bulk disks' mean square non-affine displacement between consecutive Ωt = 2nπ, mean over "
      "seeds) first exceeds 10 × its floor, the value at the curve's smallest γ0,eff, interpolated linearly in "
      "log γ - log ⟨Δr²⟩ (undefined where a point has fewer than min_seeds seeds or it never does). Holds if "
      "|log(γ_c/γ_Y)| < |log(γ_c/γ_S)| at every such P̂, fails if not at one; not enough data without one. "
      "Whether γ_Y > γ_S (\"reversible a little above γ_S\") is reported beside, not tested.");
  Json listed = Json::array();
  std::vector<std::string> left_out;
  for (const CriticalStrain& s : strains) {
    if (!same(s.mu, kFrictionalMu)) continue;
    const std::string where = at_curve(s.pressure, kFrictionalMu);
    if (!std::isfinite(s.gamma_c) || !std::isfinite(s.gamma_s) || !std::isfinite(s.gamma_y)) {
      std::string why;
      if (!std::isfinite(s.gamma_c)) why += "γ_c undefined (" + s.gamma_c_note + ")";
      if (!std::isfinite(s.gamma_s)) why += (why.empty() ? "" : ", ") + ("γ_S undefined (" + s.gamma_s_note + ")");
      if (!std::isfinite(s.gamma_y)) why += (why.empty() ? "" : ", ") + ("γ_Y undefined (" + s.gamma_y_note + ")");
      left_out.push_back(where + ": " + why);
      continue;
    }
    const double to_y = std::abs(std::log10(s.gamma_c / s.gamma_y)), to_s = std::abs(std::log10(s.gamma_c / s.gamma_s));
    std::vector<Role> evidence{{s.gamma_c_point, "γ_c at " + where},
                               {s.gamma_y_below, "γ_Y at " + where + ": grid point below (on the floor)"},
                               {s.gamma_y_above, "γ_Y at " + where + ": grid point above (past 10 × the floor)"},
                               {s.gamma_s_below, "γ_S at " + where + ": grid point below"},
                               {s.gamma_s_above, "γ_S at " + where + ": grid point above"}};
    c.checks.push_back({to_y < to_s ? Truth::holds : Truth::fails,
                        where + ": γ_c = " + fmt(s.gamma_c) + ", γ_Y = " + fmt(s.gamma_y) + " (" + fmt(to_y) +
                            " decades away), γ_S = " + fmt(s.gamma_s) + " (" + fmt(to_s) + " decades away)" +
                            (s.gamma_y > s.gamma_s ? "; γ_Y > γ_S" : "; γ_Y <= γ_S"),
                        to_s - to_y, std::move(evidence)});
    listed.push_back({{"pressure", s.pressure}, {"gamma_c", s.gamma_c}, {"gamma_s", s.gamma_s}, {"gamma_y", s.gamma_y}});
  }
  std::string left_out_text;
  for (const std::string& s : left_out) left_out_text += (left_out_text.empty() ? "" : "; ") + s;
  if (c.checks.empty())
    c.checks.push_back(undecided("no P̂ at μ = 1 with γ_c, γ_S and γ_Y all defined" +
                                 (left_out_text.empty() ? std::string() : ": " + left_out_text)));
  c.extra["strains"] = listed;
  c.verdict = combine(Combine::every, c.checks, "no μ = 1 results");
  return c;
}

// ---- JSON -------------------------------------------------------------------------------------

Json num(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json point_json(const Point& p) {
  return {{"pressure", p.pressure},
          {"mu", p.mu},
          {"gamma", p.gamma},
          {"seeds", p.delta_phi.n},
          {"delta_phi", num(p.delta_phi.mean)},
          {"delta_phi_se", num(p.delta_phi.se)},
          {"delta_phi_sd", num(p.delta_phi.sd)},
          {"delta_phi_err", num(p.delta_phi_err)},
          {"storage_modulus", num(p.storage_modulus.mean)},
          {"storage_modulus_se", num(p.storage_modulus.se)},
          {"storage_modulus_seeds", p.storage_modulus.n},
          {"phi0", num(p.phi0)},
          {"stroboscopic_msd", num(p.stroboscopic_msd.mean)},
          {"stroboscopic_msd_se", num(p.stroboscopic_msd.se)},
          {"stroboscopic_msd_seeds", p.stroboscopic_msd.n},
          {"irreversible_fraction", num(p.irreversible_fraction)},
          {"job_ids", p.job_ids}};
}

Json evidence_json(const Role& r) {
  const Point& p = *r.point;
  return {{"pressure", p.pressure},
          {"mu", p.mu},
          {"gamma", p.gamma},
          {"delta_phi", num(p.delta_phi.mean)},
          {"delta_phi_se", num(p.delta_phi.se)},
          {"seeds", p.delta_phi.n},
          {"storage_modulus", num(p.storage_modulus.mean)},
          {"storage_modulus_se", num(p.storage_modulus.se)},
          {"job_ids", p.job_ids},
          {"role", r.role}};
}

Json claim_json(const Claim& c) {
  Json checks = Json::array();
  std::vector<Role> evidence;
  for (const Check& check : c.checks) {
    checks.push_back({{"verdict", verdict_name(check.truth)}, {"text", check.text}});
    evidence.insert(evidence.end(), check.evidence.begin(), check.evidence.end());
  }
  // Each (point, role) once, in the order the checks met them.
  std::set<std::pair<const Point*, std::string>> seen;
  Json evidence_out = Json::array();
  for (const Role& r : evidence)
    if (r.point && seen.insert({r.point, r.role}).second) evidence_out.push_back(evidence_json(r));
  Json out = {{"id", c.id},
              {"statement", c.statement},
              {"verdict", verdict_name(c.verdict.truth)},
              {"test", c.test},
              {"reason", c.verdict.reason},
              {"checks", checks},
              {"evidence", evidence_out}};
  for (const auto& [key, value] : c.extra.items()) out[key] = value;
  return out;
}

Json bracket(double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return nullptr;
  return Json::array({lo, hi});
}

Json note(const std::string& s) { return s.empty() ? Json(nullptr) : Json(s); }

}  // namespace

ClaimResult claim_result(long long job_id, double pressure, double gamma, double mu, long long seed,
                         const ResultValues& values) {
  const auto value = [&](std::size_t field) { return values[field].value_or(std::nan("")); };
  ClaimResult c;
  c.job_id = job_id;
  c.pressure = pressure;
  c.gamma = gamma;
  c.mu = mu;
  c.seed = seed;
  c.delta_phi = value(DILATANCY_RESULT_FIELD("delta_phi"));
  c.delta_phi_err = value(DILATANCY_RESULT_FIELD("delta_phi_err"));
  c.phi0 = value(DILATANCY_RESULT_FIELD("phi0"));
  c.storage_modulus = value(DILATANCY_RESULT_FIELD("storage_modulus"));
  c.stroboscopic_msd = value(DILATANCY_RESULT_FIELD("stroboscopic_msd"));
  c.irreversible_fraction = value(DILATANCY_RESULT_FIELD("irreversible_fraction"));
  return c;
}

Json analyse_claims(const std::vector<ClaimResult>& results, const ClaimOptions& options) {
  if (!std::isfinite(options.z) || options.z <= 0)
    throw std::invalid_argument("claims: z must be a finite positive number");
  if (options.min_seeds < 2)
    throw std::invalid_argument("claims: min_seeds must be at least 2 (a between-seed standard error needs two seeds)");

  const Table table(results, options);

  Json points = Json::array();
  for (const Point& p : table.points) points.push_back(point_json(p));

  Json maxima = Json::array();
  for (const auto& [key, curve] : table.delta_phi_curves) {
    const CurveMax m = curve_max(curve);
    const Point* p = m.argmax;
    maxima.push_back({{"pressure", key.first},
                      {"mu", key.second},
                      {"gamma", p ? Json(p->gamma) : Json(nullptr)},
                      {"delta_phi", p ? num(p->delta_phi.mean) : Json(nullptr)},
                      {"delta_phi_se", p ? num(p->delta_phi.se) : Json(nullptr)},
                      {"seeds", p ? p->delta_phi.n : 0},
                      {"complete", m.complete},
                      {"job_ids", p ? Json(p->job_ids) : Json::array()}});
  }

  const std::vector<CriticalStrain> strains = critical_strains(table);
  Json strains_json = Json::array();
  for (const CriticalStrain& s : strains)
    strains_json.push_back(
        {{"pressure", s.pressure},
         {"mu", s.mu},
         {"gamma_c", num(s.gamma_c)},
         {"gamma_c_bracket", bracket(s.gamma_c_lo, s.gamma_c)},
         {"gamma_c_note", note(s.gamma_c_note)},
         {"gamma_s", num(s.gamma_s)},
         {"gamma_s_bracket", s.gamma_s_below ? bracket(s.gamma_s_below->gamma, s.gamma_s_above->gamma) : Json(nullptr)},
         {"gamma_s_note", note(s.gamma_s_note)},
         {"storage_modulus_plateau", num(s.plateau)},
         {"gamma_y", num(s.gamma_y)},
         {"gamma_y_bracket", s.gamma_y_below ? bracket(s.gamma_y_below->gamma, s.gamma_y_above->gamma) : Json(nullptr)},
         {"gamma_y_note", note(s.gamma_y_note)},
         {"stroboscopic_floor", num(s.floor)}});

  Json claims = Json::array();
  for (const Claim& c :
       {claim_onset(table), claim_dilatancy_at_large_strain(table), claim_dilatancy_grows_with_mu(table),
        claim_compaction_at_small_mu(table), claim_compaction_maximum(table), claim_little_pressure_dependence(table),
        claim_critical_strains(strains), claim_no_compaction_at_high_friction(table),
        claim_dilatancy_onset_near_the_papers(table, strains), claim_onset_follows_yielding(strains)})
    claims.push_back(claim_json(c));

  return {{"z", options.z},          {"min_seeds", options.min_seeds},   {"method", kMethod}, {"points", points},
          {"delta_phi_max", maxima}, {"critical_strains", strains_json}, {"claims", claims}};
}

}  // namespace dilatancy::service
