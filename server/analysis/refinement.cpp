#include "refinement.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <set>
#include <tuple>

namespace dilatancy::service {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Without a delta_phi_error, a sign counts only above this fraction of the curve's largest
// |δφ| (the claims checker's resolution of the paper's plots, claim 1).
constexpr double kFloorFraction = 0.01;

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// Appended piecewise: "+" + fmt(v) trips a false -Wrestrict in GCC 12.
std::string signed_fmt(double v) {
  std::string out = v > 0 ? "+" : "";
  out += fmt(v);
  return out;
}

struct Point {
  double gamma = 0;
  int n = 0;  // seeds with a δφ
  double mean = 0, sd = 0, se = kInf;
  std::set<long long> seeds;  // every seed the sweep has here, in any state
  bool usable() const { return n >= 2; }
  std::string text() const { return "γ = " + fmt(gamma) + " (" + signed_fmt(mean) + " ± " + fmt(se) + ")"; }
};

struct Curve {
  double pressure = 0, mu = 0;
  std::vector<Point> points;  // γ0,eff > 0, ascending
  bool has_controls = false;
  std::set<long long> control_seeds;
  double floor = 0;  // |δφ| below it has no sign
  std::string where() const { return "P̂ = " + fmt(pressure) + ", μ = " + fmt(mu); }
};

std::vector<Curve> curves_of(const std::vector<RefinementJob>& jobs, const Goal& goal) {
  struct Accum {
    std::vector<double> values;
    std::set<long long> seeds;
  };
  std::map<std::pair<double, double>, std::map<double, Accum>> by_curve;
  std::map<std::pair<double, double>, std::set<long long>> controls;
  for (const RefinementJob& j : jobs) {
    const auto key = std::make_pair(j.pressure, j.mu);
    if (j.gamma == 0) {
      controls[key].insert(j.seed);
      by_curve[key];
      continue;
    }
    Accum& a = by_curve[key][j.gamma];
    a.seeds.insert(j.seed);
    if (j.finished && j.delta_phi && std::isfinite(*j.delta_phi)) a.values.push_back(*j.delta_phi);
  }
  std::vector<Curve> out;
  for (auto& [key, points] : by_curve) {
    Curve c;
    std::tie(c.pressure, c.mu) = key;
    if (const auto it = controls.find(key); it != controls.end()) {
      c.has_controls = true;
      c.control_seeds = it->second;
    }
    double largest = 0;
    for (auto& [gamma, a] : points) {
      Point p;
      p.gamma = gamma;
      p.seeds = a.seeds;
      p.n = static_cast<int>(a.values.size());
      if (p.n > 0) {
        double sum = 0;
        for (double v : a.values) sum += v;
        p.mean = sum / p.n;
      }
      if (p.n >= 2) {
        double ss = 0;
        for (double v : a.values) ss += (v - p.mean) * (v - p.mean);
        p.sd = std::sqrt(ss / (p.n - 1));
        p.se = p.sd / std::sqrt(static_cast<double>(p.n));
        largest = std::max(largest, std::abs(p.mean));
      }
      c.points.push_back(std::move(p));
    }
    c.floor = goal.delta_phi_error ? *goal.delta_phi_error : kFloorFraction * largest;
    out.push_back(std::move(c));
  }
  return out;
}

int sign_of(const Point& p, const Curve& c, double z) {
  if (!p.usable() || std::abs(p.mean) <= c.floor || std::abs(p.mean) <= z * p.se) return 0;
  return p.mean > 0 ? 1 : -1;
}

// γ_c as the claims checker finds it (analysis/paper_claims.cpp, find_critical_strain): the index of the
// first point of the final run of significantly negative points; npos with a note otherwise.
struct Onset {
  std::size_t first = std::string::npos;
  std::string note;
};

Onset onset_of(const Curve& c, double z) {
  Onset o;
  std::size_t first = c.points.size();
  for (std::size_t i = c.points.size(); i-- > 0;) {
    const Point& p = c.points[i];
    if (!p.usable()) {
      o.note = "undecided: γ = " + fmt(p.gamma) + " has δφ from " + std::to_string(p.n) + " seed" + (p.n == 1 ? "" : "s");
      return o;
    }
    if (p.mean + z * p.se >= 0) break;
    first = i;
  }
  if (c.points.empty()) {
    o.note = "no sheared point";
  } else if (first == c.points.size()) {
    o.note = "δφ is not significantly negative at the largest γ0,eff";
  } else if (first == 0) {
    o.note = "δφ is significantly negative from the smallest γ0,eff of the grid on: the onset may lie below it";
    o.first = 0;
  } else {
    o.first = first;
  }
  return o;
}

// The usable point of largest mean, when significantly positive (and above the floor).
std::optional<std::size_t> peak_of(const Curve& c, double z, std::string* note) {
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < c.points.size(); ++i)
    if (c.points[i].usable() && (!best || c.points[i].mean > c.points[*best].mean)) best = i;
  if (!best) {
    *note = "no point with δφ from 2 seeds";
    return std::nullopt;
  }
  const Point& p = c.points[*best];
  if (!(p.mean - z * p.se > 0) || p.mean <= c.floor) {
    *note = "no compaction: the largest δφ, " + p.text() + ", is not significantly positive";
    return std::nullopt;
  }
  return best;
}

CurveFeatures features_of(const Curve& c, const Goal& goal) {
  const double res = goal.gamma_resolution.value_or(0);
  CurveFeatures f;
  f.pressure = c.pressure;
  f.mu = c.mu;
  for (const Point& p : c.points) f.points += p.usable() ? 1 : 0;
  const Onset onset = onset_of(c, goal.z);
  f.gamma_c_note = onset.note;
  if (onset.first != std::string::npos && onset.first > 0) {
    const double lo = c.points[onset.first - 1].gamma, hi = c.points[onset.first].gamma;
    f.gamma_c_bracket = {lo, hi};
    f.gamma_c_resolved = res > 0 && hi / lo <= res;
    f.gamma_c_note = "δφ significantly negative from " + c.points[onset.first].text() + " on; not below, at " +
                     c.points[onset.first - 1].text();
  }
  const auto peak = peak_of(c, goal.z, &f.peak_note);
  if (peak) {
    const Point& p = c.points[*peak];
    f.peak_gamma = p.gamma;
    f.delta_phi_max = p.mean;
    f.delta_phi_max_se = p.se;
    const double lo = *peak > 0 ? c.points[*peak - 1].gamma : p.gamma;
    const double hi = *peak + 1 < c.points.size() ? c.points[*peak + 1].gamma : p.gamma;
    f.peak_bracket = {lo, hi};
    f.peak_resolved = res > 0 && p.gamma / lo <= res && hi / p.gamma <= res;
    f.peak_note = "δφ_max = " + signed_fmt(p.mean) + " ± " + fmt(p.se) + " at γ = " + fmt(p.gamma) +
                  (*peak == 0 || *peak + 1 == c.points.size() ? ", at the edge of the grid" : "");
  }
  return f;
}

// The smallest seeds >= 1 not in `taken`.
std::vector<long long> fresh_seeds(const std::set<long long>& taken, int count) {
  std::vector<long long> out;
  for (long long s = 1; static_cast<int>(out.size()) < count; ++s)
    if (!taken.count(s)) out.push_back(s);
  return out;
}

class Planner {
 public:
  explicit Planner(const RefinementInput& in) : in_(in), curves_(curves_of(in.jobs, in.goal)) {}

  Plan plan() {
    Plan plan;
    if (in_.round > in_.goal.max_rounds) {
      plan.outcome = RefinementOutcome::cap;
      plan.reason = "stopped after max_rounds = " + std::to_string(in_.goal.max_rounds) + " rounds of refinement";
      return plan;
    }
    if (in_.goal.gamma_resolution) {
      for (const Curve& c : curves_) onsets(c);
      for (const Curve& c : curves_) sign_changes(c);
      for (const Curve& c : curves_) peaks(c);
    }
    for (const Curve& c : curves_) seeds(c);
    if (candidates_.empty()) {
      plan.outcome = capped_.empty() ? RefinementOutcome::goal : RefinementOutcome::cap;
      plan.reason = capped_.empty() ? goal_met_text() : cap_text();
      return plan;
    }
    // The budget: in order of priority while the estimate fits.
    const double remaining = in_.goal.budget_cpu_s ? *in_.goal.budget_cpu_s - in_.spent_cpu_s : kInf;
    std::size_t deferred = 0;
    for (Decision& d : candidates_) {
      const double cost = d.jobs() * in_.cost_per_job_s;
      if (deferred > 0 || plan.estimated_cpu_s + cost > remaining) {
        ++deferred;
        continue;
      }
      plan.estimated_cpu_s += cost;
      plan.decisions.push_back(std::move(d));
    }
    if (plan.decisions.empty()) {
      plan.outcome = RefinementOutcome::budget;
      plan.reason = "budget: " + fmt(in_.spent_cpu_s) + " of " + fmt(*in_.goal.budget_cpu_s) +
                    " CPU s spent; the next decision (" + std::to_string(candidates_.front().jobs()) + " jobs, ~" +
                    fmt(candidates_.front().jobs() * in_.cost_per_job_s) + " CPU s) does not fit: " +
                    candidates_.front().reason;
      plan.estimated_cpu_s = 0;
      return plan;
    }
    int jobs = 0;
    for (const Decision& d : plan.decisions) jobs += d.jobs();
    plan.outcome = RefinementOutcome::batch;
    plan.reason = "round " + std::to_string(in_.round) + ": " + std::to_string(plan.decisions.size()) + " decision" +
                  (plan.decisions.size() == 1 ? "" : "s") + ", " + std::to_string(jobs) + " jobs (~" +
                  fmt(plan.estimated_cpu_s) + " CPU s)" +
                  (deferred ? "; " + std::to_string(deferred) + " deferred: they do not fit the budget" : "");
    return plan;
  }

 private:
  double res() const { return *in_.goal.gamma_resolution; }

  std::vector<long long> controls_for(const Curve& c, const std::vector<long long>& seeds) {
    std::vector<long long> out;
    if (!c.has_controls) return out;
    for (long long s : seeds)
      if (!c.control_seeds.count(s) && planned_controls_.insert({c.pressure, c.mu, s}).second) out.push_back(s);
    return out;
  }

  // The midpoint of the gap (a, b) of curve c, when wider than the resolution and not yet planned.
  void insert(const Curve& c, const Point& a, const Point& b, const std::string& why) {
    const double ratio = b.gamma / a.gamma;
    if (ratio <= res()) return;
    const double mid = log_midpoint(a.gamma, b.gamma);
    if (!(mid > a.gamma && mid < b.gamma) || !inserted_.insert({c.pressure, c.mu, mid}).second) return;
    Decision d;
    d.kind = DecisionKind::gamma;
    d.pressure = c.pressure;
    d.mu = c.mu;
    d.gamma = mid;
    d.seeds = in_.grid_seeds;
    d.control_seeds = controls_for(c, d.seeds);
    d.reason = "γ = " + fmt(mid) + " inserted at " + c.where() + ": " + why + " between " + a.text() + " and " +
               b.text() + ", a factor " + fmt(ratio) + " > " + fmt(res());
    candidates_.push_back(std::move(d));
  }

  void onsets(const Curve& c) {
    const Onset o = onset_of(c, in_.goal.z);
    if (o.first == std::string::npos || o.first == 0) return;
    const Point &a = c.points[o.first - 1], &b = c.points[o.first];
    const int sa = sign_of(a, c, in_.goal.z);
    insert(c, a, b,
           sa > 0 ? "δφ changes sign beyond " + fmt(in_.goal.z) + "σ (the onset of dilatancy, γ_c)"
                  : "the onset of dilatancy γ_c (δφ significantly negative from here on, not below)");
  }

  void sign_changes(const Curve& c) {
    for (std::size_t i = 0; i + 1 < c.points.size(); ++i) {
      const int sa = sign_of(c.points[i], c, in_.goal.z), sb = sign_of(c.points[i + 1], c, in_.goal.z);
      if (sa * sb < 0) insert(c, c.points[i], c.points[i + 1], "δφ changes sign beyond " + fmt(in_.goal.z) + "σ");
    }
  }

  void peaks(const Curve& c) {
    std::string note;
    const auto peak = peak_of(c, in_.goal.z, &note);
    if (!peak) return;
    const std::string why = "beside the largest δφ, at " + c.points[*peak].text() + ",";
    if (*peak > 0) insert(c, c.points[*peak - 1], c.points[*peak], why);
    if (*peak + 1 < c.points.size()) insert(c, c.points[*peak], c.points[*peak + 1], why);
  }

  void seeds(const Curve& c) {
    const int cap = in_.goal.max_seeds;
    for (const Point& p : c.points) {
      const int present = static_cast<int>(p.seeds.size());
      std::string why;
      int add = 0;
      if (!p.usable()) {
        // Its jobs failed (or gave no δφ): without two seeds nothing is decided here.
        add = std::max(1, 2 - p.n);
        why = "δφ from only " + std::to_string(p.n) + " of " + std::to_string(present) + " seeds";
      } else if (in_.goal.delta_phi_error && p.se > *in_.goal.delta_phi_error) {
        const double target = *in_.goal.delta_phi_error;
        const int needed = static_cast<int>(std::ceil((p.sd / target) * (p.sd / target)));
        add = std::min(present, std::max(1, needed - p.n));  // at most doubling: sd from few seeds is rough
        why = "between-seed error " + fmt(p.se) + " > " + fmt(target) + " with " + std::to_string(p.n) +
              " seeds (sd " + fmt(p.sd) + ": about " + std::to_string(needed) + " seeds needed)";
      } else {
        continue;
      }
      add = std::min(add, cap - present);
      if (add <= 0) {
        capped_.push_back(c.where() + ", " + p.text() + " with " + std::to_string(present) + " seeds");
        worst_capped_se_ = std::max(worst_capped_se_, p.se);
        continue;
      }
      Decision d;
      d.kind = DecisionKind::seeds;
      d.pressure = c.pressure;
      d.mu = c.mu;
      d.gamma = p.gamma;
      d.seeds = fresh_seeds(p.seeds, add);
      d.control_seeds = controls_for(c, d.seeds);
      d.reason = std::to_string(add) + " seed" + (add == 1 ? "" : "s") + " added at " + c.where() + ", γ = " +
                 fmt(p.gamma) + ": " + why;
      candidates_.push_back(std::move(d));
    }
  }

  std::string goal_met_text() const {
    std::string text = "goal met";
    std::vector<std::string> parts;
    if (in_.goal.delta_phi_error) parts.push_back("every point's between-seed error ≤ " + fmt(*in_.goal.delta_phi_error));
    if (in_.goal.gamma_resolution) {
      int onset = 0, peak = 0;
      for (const Curve& c : curves_) {
        const CurveFeatures f = features_of(c, in_.goal);
        onset += f.gamma_c_bracket ? 1 : 0;
        peak += f.peak_gamma ? 1 : 0;
      }
      const std::string of = " of " + std::to_string(curves_.size()) + " curves";
      parts.push_back("γ_c bracketed within a factor " + fmt(res()) + " on " + std::to_string(onset) + of +
                      ", δφ_max located on " + std::to_string(peak) + of +
                      " (a curve without is one with no onset of dilatancy, or no compaction, on its grid)");
    }
    for (std::size_t i = 0; i < parts.size(); ++i) text += (i == 0 ? ": " : "; ") + parts[i];
    return text;
  }

  std::string cap_text() const {
    return "the goal cannot be met within max_seeds = " + std::to_string(in_.goal.max_seeds) + ": " +
           std::to_string(capped_.size()) + " point" + (capped_.size() == 1 ? "" : "s") +
           " keep more error than asked (largest " + fmt(worst_capped_se_) + "), e.g. " + capped_.front();
  }

  const RefinementInput& in_;
  std::vector<Curve> curves_;
  std::vector<Decision> candidates_;
  std::set<std::tuple<double, double, double>> inserted_;
  std::set<std::tuple<double, double, long long>> planned_controls_;
  std::vector<std::string> capped_;
  double worst_capped_se_ = 0;
};

}  // namespace

const char* to_string(RefinementOutcome o) {
  switch (o) {
    case RefinementOutcome::batch: return "batch";
    case RefinementOutcome::goal: return "goal";
    case RefinementOutcome::budget: return "budget";
    case RefinementOutcome::cap: return "cap";
    case RefinementOutcome::cancelled: return "cancelled";
  }
  return "batch";
}

double log_midpoint(double a, double b) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", std::sqrt(a * b));
  return std::strtod(buf, nullptr);
}

Plan plan_refinement(const RefinementInput& in) { return Planner(in).plan(); }

std::vector<CurveFeatures> locate_features(const std::vector<RefinementJob>& jobs, const Goal& goal) {
  std::vector<CurveFeatures> out;
  for (const Curve& c : curves_of(jobs, goal)) out.push_back(features_of(c, goal));
  return out;
}

}  // namespace dilatancy::service
