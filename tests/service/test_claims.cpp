// The paper's claims checker (server/analysis/paper_claims.hpp) on synthetic result tables: a model of δφ and
// G′ with the paper's picture built in, each feature on a knob, so that each claim can be made to
// hold or fail with a known verdict; the seeds' scatter is set exactly, so standard errors are
// known numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "paper_claims.hpp"

namespace {

using dilatancy::service::analyse_claims;
using dilatancy::service::ClaimOptions;
using dilatancy::service::ClaimResult;
using Json = nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- The synthetic truth ---------------------------------------------------------------------

// δφ(P̂, μ, γ0,eff) and G′(P̂, γ0,eff) as the paper describes them. Defaults: every claim holds.
struct Model {
  double noise = 2e-4;      // seed-to-seed sd of δφ: the between-seed se is noise/sqrt(seeds)
  double run_error = 4e-6;  // each run's own error, 50x smaller (as in the engine): never used
  double below_onset = 0;   // δφ at μ = 1 for γ0,eff < 1e-4 (claim 1)
  // Dilatancy: -(dilatancy + dilatancy_per_mu·μ)·(P̂/2e-3)^dilatancy_pressure_exponent at
  // γ0,eff = 1, rising linearly in log γ0,eff from 0 at the onset
  // dilatancy_onset·(P̂/2e-3)^onset_pressure_exponent.
  double dilatancy = 0.01;
  double dilatancy_per_mu = 0.04;
  double dilatancy_pressure_exponent = 0;
  double dilatancy_onset = 3e-3;
  double frictional_onset = 1e-4;  // the onset at μ = 1 (Fig. 4: finite above 1e-4; claim 9)
  double onset_pressure_exponent = 0;
  // Compaction: a bump in log γ0,eff peaking at γ0,eff = 1e-3 (zero below 1e-4), of height
  // `compaction` for μ <= 0.01 (times compaction_low_pressure_factor below P̂ = 2e-3), decaying
  // above μ = 0.01 as exp(-(μ - 0.01)/scale), scale = compaction_mu_scale_high at P̂ = 2e-3 and
  // compaction_mu_scale_low below.
  double compaction = 0.006;
  double compaction_low_pressure_factor = 1;
  double compaction_mu_scale_high = 0.02;
  double compaction_mu_scale_low = 0.5;
  // G′ = 1/(1 + (γ0,eff/γ_S)^2), γ_S = softening·(P̂/2e-3)^softening_pressure_exponent.
  double softening = 1e-3;
  double softening_pressure_exponent = 1;
  double storage_noise = 0.01;                          // relative seed-to-seed sd of G′ (and of ⟨Δr²⟩)
  // The stroboscopic displacement (claim 10): a floor of rattlers and creep, rising past the
  // yielding point as msd_floor·(1 + (γ0,eff/γ_y)^4), γ_y = yielding·(P̂/2e-3)^yielding_pressure_exponent.
  double msd_floor = 1e-6;
  double yielding = 2e-4;
  double yielding_pressure_exponent = 0;
  std::function<double(double, double, double)> extra;  // added to δφ(P̂, μ, γ0,eff)

  double delta_phi(double pressure, double mu, double gamma) const {
    const double relative_pressure = pressure / 2e-3;
    double value = 0;
    if (gamma < 1e-4) {
      value = mu == 1.0 ? below_onset : 0.0;
    } else {
      const double decay = pressure >= 2e-3 ? compaction_mu_scale_high : compaction_mu_scale_low;
      double height = mu <= 0.01 ? compaction : compaction * std::exp(-(mu - 0.01) / decay);
      if (mu <= 0.01 && pressure < 2e-3) height *= compaction_low_pressure_factor;
      const double decades_from_peak = std::log10(gamma) + 3;
      const double bump = std::exp2(-decades_from_peak * decades_from_peak);
      const double onset =
          (mu == 1.0 ? frictional_onset : dilatancy_onset) * std::pow(relative_pressure, onset_pressure_exponent);
      const double rise = std::clamp(std::log(gamma / onset) / std::log(1 / onset), 0.0, 1.0);
      const double depth =
          (dilatancy + dilatancy_per_mu * mu) * std::pow(relative_pressure, dilatancy_pressure_exponent);
      value = height * bump - depth * rise;
    }
    return value + (extra ? extra(pressure, mu, gamma) : 0.0);
  }

  double stroboscopic_msd(double pressure, double gamma) const {
    const double gamma_y = yielding * std::pow(pressure / 2e-3, yielding_pressure_exponent);
    return msd_floor * (1 + std::pow(gamma / gamma_y, 4));
  }

  double storage_modulus(double pressure, double gamma) const {
    const double gamma_s = softening * std::pow(pressure / 2e-3, softening_pressure_exponent);
    return 1 / (1 + (gamma / gamma_s) * (gamma / gamma_s));
  }
};

// Seed s of k: an offset with mean 0 and sample sd exactly 1 over the k seeds.
double seed_offset(int s, int k) {
  if (k < 2) return 0;
  return (s - 0.5 * (k - 1)) / std::sqrt(k * (k + 1) / 12.0);
}

// The paper's grid: Figs. 2-3 at two pressures and six μ, Fig. 4 adds P̂ = 2e-5 at μ = 1.
struct Grid {
  std::vector<double> gammas = {1e-6, 1e-5, 3e-5, 3e-4, 1e-3, 1e-2, 0.1, 1};
  std::map<double, std::vector<double>> mus_at = {
      {2e-5, {1}}, {2e-4, {0, 0.001, 0.01, 0.1, 0.4, 1}}, {2e-3, {0, 0.001, 0.01, 0.1, 0.4, 1}}};
  int seeds = 3;
  std::function<bool(double, double, double)> skip;  // (P̂, μ, γ0,eff): leave that point out
};

std::vector<ClaimResult> make_table(const Model& m, const Grid& grid = {}) {
  std::vector<ClaimResult> rows;
  long long job = 1;
  for (const auto& [pressure, mus] : grid.mus_at)
    for (double mu : mus)
      for (double gamma : grid.gammas) {
        if (grid.skip && grid.skip(pressure, mu, gamma)) continue;
        for (int s = 0; s < grid.seeds; ++s) {
          const double u = seed_offset(s, grid.seeds);
          rows.push_back({job++, pressure, gamma, mu, s, m.delta_phi(pressure, mu, gamma) + m.noise * u, m.run_error,
                          0.84, m.storage_modulus(pressure, gamma) * (1 + m.storage_noise * u),
                          m.stroboscopic_msd(pressure, gamma) * (1 + m.storage_noise * u), 0.0});
        }
      }
  return rows;
}

// ---- Reading the analysis ----------------------------------------------------------------------

const Json& claim(const Json& analysis, int id) {
  for (const Json& c : analysis.at("claims"))
    if (c.at("id") == id) return c;
  throw std::runtime_error("no claim " + std::to_string(id));
}

std::string verdict(const Json& analysis, int id) { return claim(analysis, id).at("verdict").get<std::string>(); }

std::vector<std::string> verdicts(const Json& analysis) {
  std::vector<std::string> out;
  for (const Json& c : analysis.at("claims")) out.push_back(c.at("verdict").get<std::string>());
  return out;
}

const Json* find_point(const Json& analysis, double pressure, double mu, double gamma) {
  for (const Json& p : analysis.at("points"))
    if (p.at("pressure") == pressure && p.at("mu") == mu && p.at("gamma") == gamma) return &p;
  return nullptr;
}

const Json& part(const Json& analysis, const std::string& name) {
  for (const Json& p : claim(analysis, 5).at("parts"))
    if (p.at("part") == name) return p;
  throw std::runtime_error("no part " + name);
}

std::string dump_reasons(const Json& analysis) {
  std::string out;
  for (const Json& c : analysis.at("claims"))
    out += std::to_string(c.at("id").get<int>()) + " " + c.at("verdict").get<std::string>() + ": " +
           c.at("reason").get<std::string>() + "\n";
  return out;
}

const std::string H = "holds", F = "fails", N = "not enough data";
using Verdicts = std::vector<std::string>;

// ---- The paper's picture holds -------------------------------------------------------------------

TEST(Claims, ThePapersPictureHoldsEveryClaim) {
  const Json a = analyse_claims(make_table(Model{}));
  EXPECT_EQ(verdicts(a), Verdicts(10, H)) << dump_reasons(a);
  EXPECT_EQ(a.at("z"), 2.0);
  EXPECT_EQ(a.at("min_seeds"), 3);
  for (const char* key : {"statement", "test", "reason", "evidence", "checks"})
    for (const Json& c : a.at("claims")) EXPECT_TRUE(c.contains(key)) << key;
  ASSERT_EQ(a.at("claims").size(), 10u);
  for (int id = 1; id <= 10; ++id) EXPECT_EQ(a.at("claims")[id - 1].at("id"), id);
  for (const Json& p : claim(a, 5).at("parts")) EXPECT_EQ(p.at("verdict"), H) << p.dump();
}

TEST(Claims, PointsAreSortedAndCarryTheirJobs) {
  const Json a = analyse_claims(make_table(Model{}));
  const Json& points = a.at("points");
  ASSERT_EQ(points.size(), (1u + 6u + 6u) * 8u);
  for (std::size_t i = 1; i < points.size(); ++i) {
    const auto key = [](const Json& p) {
      return std::make_tuple(p.at("pressure").get<double>(), p.at("mu").get<double>(), p.at("gamma").get<double>());
    };
    EXPECT_LT(key(points[i - 1]), key(points[i]));
  }
  for (const Json& p : points) {
    EXPECT_EQ(p.at("seeds"), 3);
    EXPECT_EQ(p.at("job_ids").size(), 3u);
  }
  // One δφ_max and one critical-strain entry per (P̂, μ) curve.
  EXPECT_EQ(a.at("delta_phi_max").size(), 13u);
  EXPECT_EQ(a.at("critical_strains").size(), 13u);
}

// ---- Statistics -------------------------------------------------------------------------------

TEST(Claims, BetweenSeedStandardErrorByHand) {
  // δφ = 0.001, 0.002, 0.006: mean 0.003, sd = sqrt((0.002² + 0.001² + 0.003²)/2) = sqrt(7e-6),
  // se = sd/sqrt(3). The runs' own errors (1e-7) play no part.
  std::vector<ClaimResult> rows;
  const double values[] = {0.001, 0.002, 0.006};
  for (int s = 0; s < 3; ++s) rows.push_back({10 + s, 2e-3, 0.01, 1.0, s, values[s], 1e-7, 0.84, 2.0 + s});
  const Json a = analyse_claims(rows);
  ASSERT_EQ(a.at("points").size(), 1u);
  const Json& p = a.at("points")[0];
  EXPECT_EQ(p.at("seeds"), 3);
  EXPECT_NEAR(p.at("delta_phi").get<double>(), 0.003, 1e-15);
  EXPECT_NEAR(p.at("delta_phi_sd").get<double>(), std::sqrt(7e-6), 1e-15);
  EXPECT_NEAR(p.at("delta_phi_se").get<double>(), std::sqrt(7e-6) / std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(p.at("delta_phi_se").get<double>(), 1.527525e-3, 1e-9);
  EXPECT_NEAR(p.at("delta_phi_err").get<double>(), 1e-7, 1e-20);
  EXPECT_NEAR(p.at("storage_modulus").get<double>(), 3.0, 1e-15);
  EXPECT_NEAR(p.at("storage_modulus_se").get<double>(), 1.0 / std::sqrt(3.0), 1e-15);  // sd of 2, 3, 4 is 1
  EXPECT_EQ(p.at("job_ids"), Json({10, 11, 12}));
}

TEST(Claims, OneSeedHasNoStandardError) {
  const Json a = analyse_claims({{1, 2e-3, 0.01, 1.0, 7, 0.002, 1e-5, 0.84, 1.0}});
  const Json& p = a.at("points")[0];
  EXPECT_EQ(p.at("seeds"), 1);
  EXPECT_EQ(p.at("delta_phi"), 0.002);
  EXPECT_TRUE(p.at("delta_phi_se").is_null());
  EXPECT_TRUE(p.at("delta_phi_sd").is_null());
}

TEST(Claims, RunErrorsDoNotDecide) {
  // Compaction of 0.002 against a seed-to-seed scatter of 0.002 (se 0.0012): not significant,
  // although each run's own error (1e-6) would make it look 2000 errors strong.
  Model m;
  m.compaction = 0.002;
  m.noise = 0.002;
  m.run_error = 1e-6;
  const Json a = analyse_claims(make_table(m));
  EXPECT_EQ(verdict(a, 4), F) << claim(a, 4).at("reason");
  const Json* p = find_point(a, 2e-3, 0.0, 1e-3);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->at("delta_phi_se").get<double>(), 0.002 / std::sqrt(3.0), 1e-12);
}

TEST(Claims, TheSameSeedTwiceIsOneSample) {
  // Seed 1 appears twice (a rerun): its two values are one sample, 0.003.
  const std::vector<ClaimResult> rows = {{1, 2e-3, 0.01, 1.0, 0, 0.001, kNaN, kNaN, kNaN},
                                         {2, 2e-3, 0.01, 1.0, 1, 0.002, kNaN, kNaN, kNaN},
                                         {3, 2e-3, 0.01, 1.0, 1, 0.004, kNaN, kNaN, kNaN}};
  const Json p = analyse_claims(rows).at("points")[0];
  EXPECT_EQ(p.at("seeds"), 2);
  EXPECT_NEAR(p.at("delta_phi").get<double>(), 0.002, 1e-15);  // mean of 0.001 and 0.003
  EXPECT_EQ(p.at("job_ids"), Json({1, 2, 3}));
}

// ---- Grouping and missing values ---------------------------------------------------------------

TEST(Claims, ValuesEqualToNineDigitsAreOneGroup) {
  const std::vector<ClaimResult> rows = {
      {1, 2e-3, 1e-4, 1.0, 0, 0.001, kNaN, kNaN, kNaN},
      {2, 0.0020000000000000005, 0.00010000000000000003, 1.0, 1, 0.002, kNaN, kNaN, kNaN},
      {3, 2e-3, 1e-4, 1.0000000000000002, 2, 0.003, kNaN, kNaN, kNaN},
      {4, 2e-3, 1.0000001e-4, 1.0, 0, 0.004, kNaN, kNaN, kNaN},  // differs in the 8th digit
  };
  const Json a = analyse_claims(rows);
  ASSERT_EQ(a.at("points").size(), 2u) << a.at("points").dump();
  const Json& grouped = a.at("points")[0];
  EXPECT_EQ(grouped.at("gamma"), 1e-4);
  EXPECT_EQ(grouped.at("pressure"), 2e-3);
  EXPECT_EQ(grouped.at("mu"), 1.0);
  EXPECT_EQ(grouped.at("seeds"), 3);
  EXPECT_EQ(grouped.at("job_ids"), Json({1, 2, 3}));
  EXPECT_EQ(a.at("points")[1].at("seeds"), 1);
}

TEST(Claims, NaNResultsAreIgnored) {
  std::vector<ClaimResult> rows = make_table(Model{});
  const std::size_t before = analyse_claims(rows).at("points").size();
  // A failed δφ that still measured G′, a result that cannot be placed, one that measured nothing.
  rows.push_back({9001, 2e-3, 1e-2, 1.0, 99, kNaN, kNaN, kNaN, 0.5});
  rows.push_back({9002, kNaN, 1e-2, 1.0, 98, 0.5, 1e-5, 0.84, 0.5});
  rows.push_back({9003, 2e-3, 1e-2, 1.0, 97, kNaN, kNaN, kNaN, kNaN});
  rows.push_back({9004, 2e-3, kNaN, 1.0, 96, 0.5, 1e-5, 0.84, 0.5});
  const Json a = analyse_claims(rows);
  EXPECT_EQ(a.at("points").size(), before);
  EXPECT_EQ(verdicts(a), Verdicts(10, H)) << dump_reasons(a);
  const Json* p = find_point(a, 2e-3, 1.0, 1e-2);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->at("seeds"), 3);                  // δφ from the three good seeds only
  EXPECT_EQ(p->at("storage_modulus_seeds"), 4);  // G′ also from job 9001
  EXPECT_EQ(p->at("job_ids").size(), 4u);        // 9001 measured something; 9003 nothing
  for (const Json& q : a.at("points"))
    for (const Json& id : q.at("job_ids")) EXPECT_TRUE(id != 9002 && id != 9003 && id != 9004);
}

TEST(Claims, NaNIsNullInTheOutput) {
  const Json a = analyse_claims(
      {{1, 2e-3, 0.01, 1.0, 0, 0.001, kNaN, kNaN, kNaN}, {2, 2e-3, 0.01, 1.0, 1, 0.002, kNaN, kNaN, kNaN}});
  const Json& p = a.at("points")[0];
  EXPECT_TRUE(p.at("phi0").is_null());
  EXPECT_TRUE(p.at("storage_modulus").is_null());
  EXPECT_TRUE(p.at("delta_phi_err").is_null());
  EXPECT_TRUE(a.at("critical_strains")[0].at("gamma_s").is_null());
  EXPECT_NO_THROW((void)a.dump());  // no NaN left to make the dump invalid
}

// ---- Not enough data --------------------------------------------------------------------------

TEST(Claims, OneSeedPerPointDecidesNothing) {
  Grid grid;
  grid.seeds = 1;
  const Json a = analyse_claims(make_table(Model{}, grid));
  EXPECT_EQ(verdicts(a), Verdicts(10, N)) << dump_reasons(a);
  for (const Json& c : a.at("claims")) EXPECT_FALSE(c.at("reason").get<std::string>().empty());
}

TEST(Claims, MinSeedsIsTheThreshold) {
  Grid grid;
  grid.seeds = 2;
  const std::vector<ClaimResult> rows = make_table(Model{}, grid);
  EXPECT_EQ(verdicts(analyse_claims(rows)), Verdicts(10, N));
  const Json a = analyse_claims(rows, ClaimOptions{2.0, 2});
  EXPECT_EQ(verdicts(a), Verdicts(10, H)) << dump_reasons(a);
  EXPECT_EQ(a.at("min_seeds"), 2);
}

TEST(Claims, NoResultsIsNotEnoughData) {
  const Json a = analyse_claims({});
  EXPECT_TRUE(a.at("points").empty());
  EXPECT_TRUE(a.at("delta_phi_max").empty());
  EXPECT_TRUE(a.at("critical_strains").empty());
  EXPECT_EQ(verdicts(a), Verdicts(10, N)) << dump_reasons(a);
}

TEST(Claims, MissingSmallStrainsLeaveClaim1Undecided) {
  Grid grid;
  grid.skip = [](double, double mu, double gamma) { return mu == 1.0 && gamma < 1e-4; };
  const Json a = analyse_claims(make_table(Model{}, grid));
  EXPECT_EQ(verdict(a, 1), N);
  EXPECT_NE(claim(a, 1).at("reason").get<std::string>().find("no point with γ0,eff < 1e-4"), std::string::npos)
      << claim(a, 1).at("reason");
}

TEST(Claims, MissingLowPressureLeavesClaim5Undecided) {
  Grid grid;
  grid.skip = [](double pressure, double, double) { return pressure == 2e-4; };
  const Json a = analyse_claims(make_table(Model{}, grid));
  EXPECT_EQ(verdict(a, 5), N) << claim(a, 5).at("reason");
  EXPECT_EQ(part(a, "a").at("verdict"), N);
  EXPECT_EQ(part(a, "b").at("verdict"), N);
  EXPECT_EQ(part(a, "c").at("verdict"), H);
  EXPECT_EQ(part(a, "d").at("verdict"), N);
  EXPECT_EQ(verdict(a, 7), H);  // 2e-5 and 2e-3 still span a factor 100
}

TEST(Claims, OnePressureLeavesClaims6And7Undecided) {
  Grid grid;
  grid.skip = [](double pressure, double mu, double) { return mu == 1.0 && pressure != 2e-3; };
  const Json a = analyse_claims(make_table(Model{}, grid));
  EXPECT_EQ(verdict(a, 6), N) << claim(a, 6).at("reason");
  EXPECT_EQ(verdict(a, 7), N) << claim(a, 7).at("reason");
}

TEST(Claims, PressuresSpanningAFactorTenAreEnoughForClaim7) {
  Grid grid;
  grid.skip = [](double pressure, double, double) { return pressure == 2e-5; };
  const Json a = analyse_claims(make_table(Model{}, grid));
  EXPECT_EQ(verdict(a, 7), H) << claim(a, 7).at("reason");
  EXPECT_EQ(claim(a, 7).at("slopes").at("pressures").size(), 2u);
}

TEST(Claims, AnUnderSeededPointUndecidesEveryButNotSome) {
  // Drop one seed of the (2e-3, μ = 0, γ0,eff = 1) and (2e-3, μ = 0, γ0,eff = 3e-4) points: claim 2
  // needs the first (a curve's largest γ0,eff), claim 4 needs only some intermediate point, and
  // γ0,eff = 1e-3 is still significantly positive.
  std::vector<ClaimResult> rows;
  for (const ClaimResult& r : make_table(Model{}))
    if (!(r.pressure == 2e-3 && r.mu == 0.0 && (r.gamma == 1.0 || r.gamma == 3e-4) && r.seed == 0)) rows.push_back(r);
  const Json a = analyse_claims(rows);
  EXPECT_EQ(verdict(a, 2), N) << claim(a, 2).at("reason");
  EXPECT_NE(claim(a, 2).at("reason").get<std::string>().find("only 2 seeds"), std::string::npos);
  EXPECT_EQ(verdict(a, 4), H) << claim(a, 4).at("reason");
  EXPECT_EQ(verdict(a, 3), N);               // the μ = 0 point at the largest γ0,eff is needed
  EXPECT_EQ(part(a, "a").at("verdict"), N);  // δφ_max of an incomplete curve is undefined
  bool listed = false;                       // the under-seeded point is named in the evidence
  for (const Json& e : claim(a, 2).at("evidence"))
    listed = listed || (e.at("mu") == 0.0 && e.at("pressure") == 2e-3 && e.at("seeds") == 2);
  EXPECT_TRUE(listed);
}

// ---- Each claim fails ------------------------------------------------------------------------

TEST(Claims, Claim1FailsWhenSmallStrainsMoveTheDensity) {
  Model m;
  m.below_onset = 0.003;  // at μ = 1, γ0,eff < 1e-4: 26 se away from zero
  const Json a = analyse_claims(make_table(m));
  // 5c fails too: δφ_max at μ = 0.4 ... 1, P̂ = 2e-3 is now this compaction.
  // 8 fails too: that compaction is at μ = 1.
  EXPECT_EQ(verdicts(a), (Verdicts{F, H, H, H, F, H, H, F, H, H})) << dump_reasons(a);
  EXPECT_EQ(part(a, "c").at("verdict"), F);
  EXPECT_NE(claim(a, 1).at("reason").get<std::string>().find("significantly nonzero"), std::string::npos);
}

// A packing's elastic response moves φ by ~1e-9 at tiny strains; with seeds that agree to
// 1e-10 that is significant, but it is no density change on the scale of the curve (Fig. 4):
// below 1 % of the curve's largest |δφ| a value is zero.
TEST(Claims, Claim1CallsATinySignificantChangeZero) {
  Model m;
  m.noise = 1e-10;
  m.below_onset = 1e-8;  // 100 se, but 2e-7 of the μ = 1 curves' largest |δφ| (0.05)
  const Json a = analyse_claims(make_table(m));
  EXPECT_EQ(verdict(a, 1), H) << claim(a, 1).dump();
  EXPECT_NE(claim(a, 1).dump().find("below the resolution"), std::string::npos) << claim(a, 1).dump();
  m.below_onset = 1e-3;  // 2 % of it: a change, and significant
  EXPECT_EQ(verdict(analyse_claims(make_table(m)), 1), F);
}

TEST(Claims, Claim1FailsWithoutAnyFiniteDensityChange) {
  Model m;
  m.dilatancy = m.dilatancy_per_mu = 0;
  m.compaction = 0;
  const Json a = analyse_claims(make_table(m));
  EXPECT_EQ(verdict(a, 1), F) << claim(a, 1).at("reason");
  EXPECT_NE(claim(a, 1).at("reason").get<std::string>().find("consistent with zero"), std::string::npos);
}

TEST(Claims, Claim2FailsWithoutDilatancy) {
  Model m;
  m.dilatancy = m.dilatancy_per_mu = 0;
  const Json a = analyse_claims(make_table(m));
  EXPECT_EQ(verdict(a, 2), F) << claim(a, 2).at("reason");
}

TEST(Claims, Claim2FailsAtOneCurve) {
  Model m;  // μ = 0.1 at P̂ = 2e-4 ends in compaction instead
  m.extra = [](double pressure, double mu, double gamma) {
    return pressure == 2e-4 && mu == 0.1 && gamma == 1.0 ? 0.02 : 0.0;
  };
  const Json a = analyse_claims(make_table(m));
  EXPECT_EQ(verdict(a, 2), F);
  EXPECT_NE(claim(a, 2).at("reason").get<std::string>().find("P̂ = 0.0002, μ = 0.1, γ0,eff = 1"), std::string::npos)
      << claim(a, 2).at("reason");
}

TEST(Claims, Claim2NeedsALargeStrain) {
  Grid grid;
  grid.gammas = {1e-6, 1e-5, 3e-5, 3e-4, 1e-3, 1e-2};
  const Json a = analyse_claims(make_table(Model{}, grid));
  EXPECT_EQ(verdict(a, 2), N) << claim(a, 2).at("reason");
  EXPECT_EQ(verdict(a, 3), N) << claim(a, 3).at("reason");
}

TEST(Claims, Claim3FailsWhenFrictionReducesDilatancy) {
  Model m;
  m.dilatancy = 0.05;
  m.dilatancy_per_mu = -0.04;  // δφ(γ0,eff = 1) from -0.05 at μ = 0 to -0.01 at μ = 1
  const Json a = analyse_claims(make_table(m));
  EXPECT_EQ(verdict(a, 3), F) << claim(a, 3).at("reason");
  EXPECT_EQ(verdict(a, 2), H);
}

TEST(Claims, Claim3FailsOnAStepTheWrongWay) {
  Model m;  // μ = 0.4 dilates less than μ = 0.1 at γ0,eff = 1, though μ = 1 still dilates most
  m.extra = [](double, double mu, double gamma) { return mu == 0.4 && gamma == 1.0 ? 0.02 : 0.0; };
  const Json a = analyse_claims(make_table(m));
  EXPECT_EQ(verdict(a, 3), F) << claim(a, 3).at("reason");
  EXPECT_NE(claim(a, 3).at("reason").get<std::string>().find("step δφ(μ = 0.4) - δφ(μ = 0.1)"), std::string::npos)
      << claim(a, 3).at("reason");
  EXPECT_EQ(verdict(a, 2), H);
}

TEST(Claims, Claim4FailsWithoutCompaction) {
  Model m;
  m.compaction = 0;
  const Json a = analyse_claims(make_table(m));
  // 5a still holds (δφ_max = 0 at both pressures), 5b fails (nothing to differ), 5d fails.
  EXPECT_EQ(verdicts(a), (Verdicts{H, H, H, F, F, H, H, H, H, H})) << dump_reasons(a);
  EXPECT_EQ(part(a, "a").at("verdict"), H);
  EXPECT_EQ(part(a, "b").at("verdict"), F);
  EXPECT_EQ(part(a, "d").at("verdict"), F);
}

TEST(Claims, Claim5aFailsWhenSmallMuCompactionDependsOnPressure) {
  Model m;
  m.compaction_low_pressure_factor = 2;  // δφ_max 0.012 at P̂ = 2e-4 against 0.006 at 2e-3
  const Json a = analyse_claims(make_table(m));
  EXPECT_EQ(verdict(a, 5), F) << claim(a, 5).at("reason");
  EXPECT_EQ(part(a, "a").at("verdict"), F);
  EXPECT_EQ(part(a, "b").at("verdict"), H);
  EXPECT_EQ(part(a, "c").at("verdict"), H);
  EXPECT_EQ(part(a, "d").at("verdict"), H);
}

TEST(Claims, Claim5aToleratesThirtyPercent) {
  Model m;
  m.compaction_low_pressure_factor = 1.25;  // 0.0075 vs 0.006: 22 % of their mean, but 9 se apart
  EXPECT_EQ(part(analyse_claims(make_table(m)), "a").at("verdict"), H);
}

TEST(Claims, Claim5bAnd5cFailWhenPressureDoesNotMatter) {
  Model m;
  m.compaction_mu_scale_high = m.compaction_mu_scale_low;  // compaction survives at 2e-3 too
  const Json a = analyse_claims(make_table(m));
  EXPECT_EQ(verdict(a, 5), F) << claim(a, 5).at("reason");
  EXPECT_EQ(part(a, "a").at("verdict"), H);
  EXPECT_EQ(part(a, "b").at("verdict"), F);
  EXPECT_EQ(part(a, "c").at("verdict"), F);
  EXPECT_EQ(part(a, "d").at("verdict"), H);
}

TEST(Claims, Claim5dFailsWhenCompactionDiesAtLowPressure) {
  Model m;
  m.compaction_mu_scale_low = 0.02;
  const Json a = analyse_claims(make_table(m));
  EXPECT_EQ(verdict(a, 5), F);
  EXPECT_EQ(part(a, "d").at("verdict"), F) << part(a, "d").at("reason");
  EXPECT_EQ(part(a, "c").at("verdict"), H);
}

TEST(Claims, Claim5ReportsTheMaximumAndItsSeeds) {
  const Json a = analyse_claims(make_table(Model{}));
  bool found = false;
  for (const Json& m : a.at("delta_phi_max"))
    if (m.at("pressure") == 2e-4 && m.at("mu") == 0.4) {
      found = true;
      EXPECT_EQ(m.at("gamma"), 1e-3);
      EXPECT_NEAR(m.at("delta_phi").get<double>(), 0.006 * std::exp(-0.39 / 0.5), 1e-12);
      EXPECT_NEAR(m.at("delta_phi_se").get<double>(), 2e-4 / std::sqrt(3.0), 1e-12);
      EXPECT_EQ(m.at("seeds"), 3);
      EXPECT_EQ(m.at("complete"), true);
    }
  EXPECT_TRUE(found);
  EXPECT_NE(claim(a, 5).at("test").get<std::string>().find("biased upward"), std::string::npos);
}

TEST(Claims, Claim6FailsWhenDilatancyScalesWithPressure) {
  Model m;
  m.dilatancy_pressure_exponent = 0.5;  // δφ(μ = 1, γ0,eff = 1): -0.05 at 2e-3, -0.016 at 2e-4
  const Json a = analyse_claims(make_table(m));
  EXPECT_EQ(verdict(a, 6), F) << claim(a, 6).at("reason");
}

TEST(Claims, Claim6ToleratesSmallPressureEffects) {
  Model m;
  m.dilatancy_pressure_exponent = 0.05;  // 11 % less dilatancy per decade of P̂
  const Json a = analyse_claims(make_table(m));
  EXPECT_EQ(verdict(a, 6), H) << claim(a, 6).at("reason");
}

TEST(Claims, Claim7FindsTheCriticalStrains) {
  const Json a = analyse_claims(make_table(Model{}));
  for (const Json& s : a.at("critical_strains")) {
    if (s.at("mu") != 1.0) continue;
    // δφ at μ = 1 is significantly negative from γ0,eff = 3e-4 on (the onset at 1e-4), at every
    // pressure.
    EXPECT_EQ(s.at("gamma_c"), 3e-4) << s.dump();
    EXPECT_EQ(s.at("gamma_c_bracket"), Json({3e-5, 3e-4})) << s.dump();
    // The plateau: the mean G′ of γ0,eff = 1e-6 and 1e-5; at 2e-5 (γ_S = 1e-5) the second is
    // already soft, 1/2.
    const double plateau = s.at("pressure") == 2e-5 ? (1 / 1.01 + 0.5) / 2 : 1.0;
    EXPECT_NEAR(s.at("storage_modulus_plateau").get<double>(), plateau, 0.01) << s.dump();
  }
  for (const Json& s : a.at("critical_strains"))
    if (s.at("mu") == 1.0 && s.at("pressure") == 2e-3) {
      // G′ = 1/2 exactly at γ_S = 1e-3; the plateau is a hair below 1, so the crossing is just above.
      EXPECT_NEAR(s.at("gamma_s").get<double>(), 1e-3, 1e-5);
      EXPECT_EQ(s.at("gamma_s_bracket"), Json({1e-3, 1e-2}));
    }
  const Json& slopes = claim(a, 7).at("slopes");
  EXPECT_GT(slopes.at("gamma_s").get<double>(), 0.8);
  EXPECT_NEAR(slopes.at("gamma_c").get<double>(), 0.0, 1e-12);
}

TEST(Claims, Claim7InterpolatesGPrimeInLogLog) {
  // G′ = 1, 1, 0.8, 0.1 at γ0,eff = 1e-6, 1e-5, 1e-4, 1e-3: plateau 1, half of it crossed between
  // 1e-4 and 1e-3 at log γ = log 1e-4 + log(0.5/0.8)/log(0.1/0.8) decades.
  std::vector<ClaimResult> rows;
  const double gammas[] = {1e-6, 1e-5, 1e-4, 1e-3};
  const double moduli[] = {1, 1, 0.8, 0.1};
  long long job = 1;
  for (int i = 0; i < 4; ++i)
    for (int s = 0; s < 3; ++s) rows.push_back({job++, 2e-3, gammas[i], 1.0, s, kNaN, kNaN, kNaN, moduli[i]});
  const Json a = analyse_claims(rows);
  ASSERT_EQ(a.at("critical_strains").size(), 1u);
  const Json& s = a.at("critical_strains")[0];
  const double expected = 1e-4 * std::pow(10.0, std::log(0.5 / 0.8) / std::log(0.1 / 0.8));
  EXPECT_NEAR(s.at("gamma_s").get<double>(), expected, 1e-12 * expected);
  EXPECT_NEAR(expected, 1.683e-4, 1e-7);
  EXPECT_EQ(s.at("gamma_s_bracket"), Json({1e-4, 1e-3}));
  EXPECT_TRUE(s.at("gamma_c").is_null());
}

TEST(Claims, Claim7FailsWhenSofteningIgnoresPressure) {
  Model m;
  m.softening_pressure_exponent = 0;
  const Json a = analyse_claims(make_table(m));
  EXPECT_EQ(verdict(a, 7), F) << claim(a, 7).at("reason");
  EXPECT_NEAR(claim(a, 7).at("slopes").at("gamma_s").get<double>(), 0.0, 1e-9);
}

TEST(Claims, Claim7FailsWhenTheDilatancyOnsetScalesWithPressure) {
  Model m;
  m.frictional_onset = 3e-3;
  m.onset_pressure_exponent = 1;  // γ_c = 1e-2, 1e-3, 3e-4 at P̂ = 2e-3, 2e-4, 2e-5
  const Json a = analyse_claims(make_table(m));
  EXPECT_EQ(verdict(a, 7), F) << claim(a, 7).at("reason");
  EXPECT_GT(claim(a, 7).at("slopes").at("gamma_c").get<double>(), 0.25);
}

TEST(Claims, Claim8FailsWhenHighFrictionCompactsAtOnePressure) {
  Model m;
  // At μ = 1, P̂ = 2e-4, γ0,eff = 1e-2: δφ lifted by 0.03 above the dilatancy there (about 0.02).
  m.extra = [](double pressure, double mu, double gamma) {
    return mu == 1.0 && pressure == 2e-4 && gamma == 1e-2 ? 0.03 : 0.0;
  };
  const Json a = analyse_claims(make_table(m));
  EXPECT_EQ(verdict(a, 8), F) << claim(a, 8).at("reason");
  EXPECT_NE(claim(a, 8).at("reason").get<std::string>().find("P̂ = 0.0002"), std::string::npos)
      << claim(a, 8).at("reason");
  // Not at the other pressures' curves.
  for (const Json& check : claim(a, 8).at("checks")) {
    if (check.at("text").get<std::string>().find("P̂ = 0.0002") == std::string::npos) {
      EXPECT_EQ(check.at("verdict"), H) << check.dump();
    }
  }
}

TEST(Claims, Claim8HoldsForCompactionWithinTheNoise) {
  const Model base;
  Model m;
  // δφ at μ = 1, γ0,eff = 1e-2 set to +1e-4 at every pressure: 0.87 se, not significant.
  m.extra = [base](double pressure, double mu, double gamma) {
    return mu == 1.0 && gamma == 1e-2 ? 1e-4 - base.delta_phi(pressure, mu, gamma) : 0.0;
  };
  const Json a = analyse_claims(make_table(m));
  EXPECT_EQ(verdict(a, 8), H) << claim(a, 8).at("reason");
  // +3e-4: 2.6 se, significant, but below 1 % of the curve's largest |δφ| (0.05 at γ0,eff = 1):
  // no compaction on the paper's scale (claim 1's resolution).
  m.extra = [base](double pressure, double mu, double gamma) {
    return mu == 1.0 && gamma == 1e-2 ? 3e-4 - base.delta_phi(pressure, mu, gamma) : 0.0;
  };
  const Json tiny = analyse_claims(make_table(m));
  EXPECT_EQ(verdict(tiny, 8), H) << claim(tiny, 8).at("reason");
  EXPECT_NE(claim(tiny, 8).at("reason").get<std::string>().find("below the resolution"), std::string::npos)
      << claim(tiny, 8).at("reason");
  m.extra = [base](double pressure, double mu, double gamma) {
    return mu == 1.0 && gamma == 1e-2 ? 1e-3 - base.delta_phi(pressure, mu, gamma) : 0.0;
  };
  EXPECT_EQ(verdict(analyse_claims(make_table(m)), 8), F) << "8.7 se and above the resolution";
}

TEST(Claims, Claim5cAnd5dReadCompactionAtTheResolution) {
  const Model base;
  Model m;
  // μ = 0.4 at P̂ = 2e-4: δφ_max pinned to +4e-4 at γ0,eff = 1e-3 (3.5 se: significant) with every
  // other point negative and −0.06 at γ0,eff = 1, so that 1 % of the curve's largest |δφ| is 6e-4.
  m.extra = [base](double pressure, double mu, double gamma) {
    if (!(mu == 0.4 && pressure == 2e-4)) return 0.0;
    const double want = gamma == 1e-3 ? 4e-4 : gamma == 1 ? -0.06 : std::min(base.delta_phi(pressure, mu, gamma), -1e-3);
    return want - base.delta_phi(pressure, mu, gamma);
  };
  const Json a = analyse_claims(make_table(m));
  EXPECT_EQ(part(a, "d").at("verdict"), F) << part(a, "d").dump();
  EXPECT_NE(part(a, "d").at("reason").get<std::string>().find("below the resolution"), std::string::npos)
      << part(a, "d").dump();
}

TEST(Claims, Claim9ReportsTheOnsetAtEveryPressure) {
  const Json a = analyse_claims(make_table(Model{}));
  const Json& onsets = claim(a, 9).at("onsets");
  ASSERT_EQ(onsets.size(), 3u) << onsets.dump();
  for (const Json& o : onsets) {
    EXPECT_EQ(o.at("gamma_c"), 3e-4) << o.dump();
    EXPECT_NEAR(o.at("decades_from_paper").get<double>(), std::log10(3.0), 1e-12) << o.dump();
  }
}

TEST(Claims, Claim9FailsWhenDilatancySetsInDecadesLate) {
  Model m;
  m.frictional_onset = 3e-2;  // δφ significantly negative from 0.1 on: γ_c = 0.1, 3 decades late
  const Json a = analyse_claims(make_table(m));
  EXPECT_EQ(verdict(a, 9), F) << claim(a, 9).at("reason");
  for (const Json& o : claim(a, 9).at("onsets")) EXPECT_NEAR(o.at("decades_from_paper").get<double>(), 3.0, 1e-9);
  EXPECT_EQ(verdict(a, 7), H) << "late at every pressure alike: claim 7's slope cannot see it";
}

TEST(Claims, Claim9FailsWhenDilatancyNeverSetsInAndIsUndecidedOnThinPoints) {
  Model m;
  m.dilatancy = 0;
  m.dilatancy_per_mu = 0;
  EXPECT_EQ(verdict(analyse_claims(make_table(m)), 9), F);
  Grid g;
  g.seeds = 2;
  EXPECT_EQ(verdict(analyse_claims(make_table(Model{}), ClaimOptions{2.0, 3}), 9), H);
  EXPECT_EQ(verdict(analyse_claims(make_table(Model{}, g), ClaimOptions{2.0, 3}), 9), N);
}

TEST(Claims, Claim9IsTwoSidedAndUndecidedWhereTheGridCannotTell) {
  Model early;
  early.below_onset = -0.01;  // dilatant from the smallest γ0,eff on: γ_c = 1e-6, two decades early
  EXPECT_EQ(verdict(analyse_claims(make_table(early)), 9), F);
  // γ_c = 3e-3 with the grid point below it at 3e-4: the onset lies in (3e-4, 3e-3], which holds 1e-3.
  Model late;
  late.frictional_onset = 3e-4;
  Grid coarse;
  coarse.gammas = {1e-6, 1e-5, 3e-5, 3e-4, 3e-3, 0.1, 1};
  const Json a = analyse_claims(make_table(late, coarse));
  EXPECT_EQ(verdict(a, 9), N) << claim(a, 9).at("reason");
  EXPECT_NE(claim(a, 9).at("reason").get<std::string>().find("the grid cannot tell"), std::string::npos)
      << claim(a, 9).at("reason");
  // γ_c at the grid's smallest γ0,eff, 1e-2: the onset may lie anywhere below it.
  Grid coarse_high;
  coarse_high.gammas = {1e-2, 0.1, 1};
  EXPECT_EQ(verdict(analyse_claims(make_table(Model{}, coarse_high)), 9), N);
  // No onset on a grid that stops short of 1e-3 (δφ is zero below 1e-4): nothing to hold
  // against the paper.
  Grid short_grid;
  short_grid.gammas = {1e-6, 1e-5, 3e-5};
  EXPECT_EQ(verdict(analyse_claims(make_table(Model{}, short_grid)), 9), N);
}

// ---- Options -----------------------------------------------------------------------------------

TEST(Claims, ALargerZDemandsMore) {
  // At z = 100 the compaction of 0.006 (52 se) is no longer significant: claim 4 fails.
  const Json a = analyse_claims(make_table(Model{}), ClaimOptions{100.0, 3});
  EXPECT_EQ(a.at("z"), 100.0);
  EXPECT_EQ(verdict(a, 4), F) << claim(a, 4).at("reason");
}

TEST(Claims, BadOptionsAreRejected) {
  EXPECT_THROW(analyse_claims({}, ClaimOptions{0.0, 3}), std::invalid_argument);
  EXPECT_THROW(analyse_claims({}, ClaimOptions{kNaN, 3}), std::invalid_argument);
  EXPECT_THROW(analyse_claims({}, ClaimOptions{2.0, 1}), std::invalid_argument);
}

// ---- Claim 10: the onset follows the yielding point --------------------------------------------

// γ_Y by hand: the floor is ⟨Δr²⟩ at the curve's smallest γ0,eff; γ_Y is where ⟨Δr²⟩ crosses 10×
// it, linear in log γ - log ⟨Δr²⟩ between the grid points around the crossing. The seeds' offsets
// have mean 0, so the means are the model's values.
TEST(Claims, YieldingStrainByHand) {
  const Model m;
  const Json a = analyse_claims(make_table(m));
  const Grid g;
  for (const Json& s : a.at("critical_strains")) {
    if (s.at("mu") != 1.0) continue;
    const double pressure = s.at("pressure");
    const double floor = m.stroboscopic_msd(pressure, g.gammas.front());
    EXPECT_NEAR(s.at("stroboscopic_floor").get<double>(), floor, 1e-12 * floor);
    std::size_t i = 1;
    while (m.stroboscopic_msd(pressure, g.gammas[i]) <= 10 * floor) ++i;
    const double g0 = g.gammas[i - 1], g1 = g.gammas[i];
    const double m0 = m.stroboscopic_msd(pressure, g0), m1 = m.stroboscopic_msd(pressure, g1);
    const double expected = std::exp(std::log(g0) + std::log(10 * floor / m0) / std::log(m1 / m0) * std::log(g1 / g0));
    EXPECT_NEAR(s.at("gamma_y").get<double>(), expected, 1e-9 * expected) << s.dump();
    EXPECT_EQ(s.at("gamma_y_bracket"), Json({g0, g1}));
  }
  const Json& listed = claim(a, 10).at("strains");
  ASSERT_EQ(listed.size(), 3u) << claim(a, 10).dump();  // the three pressures at μ = 1
}

TEST(Claims, Claim10FailsWhenTheOnsetFollowsTheSofteningPoint) {
  Model m;
  m.yielding = 3e-2;  // yielding two decades past the onset at 3e-4, γ_S at 1e-3 … 1e-5
  const Json a = analyse_claims(make_table(m));
  EXPECT_EQ(verdict(a, 10), F) << claim(a, 10).at("reason");
  for (int id = 1; id <= 9; ++id) EXPECT_EQ(verdict(a, id), H) << id << ": " << claim(a, id).at("reason");
}

TEST(Claims, Claim10NeedsTheStroboscopicDisplacement) {
  std::vector<ClaimResult> rows = make_table(Model{});
  for (ClaimResult& r : rows) r.stroboscopic_msd = kNaN;  // an engine before issue 31
  const Json a = analyse_claims(rows);
  EXPECT_EQ(verdict(a, 10), N);
  EXPECT_NE(claim(a, 10).at("reason").get<std::string>().find("γ_Y undefined"), std::string::npos)
      << claim(a, 10).at("reason");
  for (const Json& s : a.at("critical_strains")) EXPECT_TRUE(s.at("gamma_y").is_null());
  Grid two;
  two.seeds = 2;  // under min_seeds: undecided too
  EXPECT_EQ(verdict(analyse_claims(make_table(Model{}, two)), 10), N);
}

}  // namespace

