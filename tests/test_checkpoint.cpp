// Checkpoints and restart (issue 16): a run checkpointed anywhere and resumed ends with the bits
// of the uninterrupted run — every double of the final state and of the result compared
// memcmp-exact — with walls, pressure and shear on, for μ = 1 and μ = 0 and with frictionless
// relaxation after a frictional growth; writing checkpoints changes nothing; damaged, truncated
// and mismatched checkpoints are refused with their reason.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dilatancy/checkpoint.hpp"
#include "scenes.hpp"

namespace dilatancy {
namespace {

struct Config {
  const char* name;
  double mu;
  int growth_friction, relax_friction;
};

ProtocolParams small_run(const Config& c) {
  ProtocolParams p;
  p.n = 160;
  p.mu = c.mu;
  p.growth_friction = c.growth_friction;
  p.relax_friction = c.relax_friction;
  p.pressure = 2e-3;
  p.gamma = 0.05;
  p.frequency = 0.01;  // 2000 steps per cycle
  p.transient_cycles = 1;
  p.measured_cycles = 2;
  p.growth_steps = 2000;
  p.samples_per_cycle = 20;
  p.relax_max_steps = 40000;
  return p;
}

void PrintTo(const Config& c, std::ostream* os) { *os << c.name; }

const Config kConfigs[] = {{"mu1", 1.0, 0, 1}, {"mu0", 0.0, 0, 1}, {"mu1_frictional_growth_frictionless_relax", 1.0, 1, 0}};

// One progress report, to compare the reports of a resumed run with the uninterrupted one's.
struct Report {
  std::string phase;
  double cycle, fraction, phi;
  std::size_t phi_cycles;
  bool operator==(const Report& o) const {
    return phase == o.phase && std::memcmp(&cycle, &o.cycle, 8) == 0 && std::memcmp(&fraction, &o.fraction, 8) == 0 &&
           std::memcmp(&phi, &o.phi, 8) == 0 && phi_cycles == o.phi_cycles;
  }
};

struct Captured {
  std::string bytes;
  std::string where;
  long long step;
  std::size_t reports_before;  // progress reports made before it
};

struct Outcome {
  ProtocolResult result;
  std::vector<Report> reports;
  std::vector<Captured> checkpoints;
};

// Runs `p` (from `resume` if given), taking a checkpoint at every safe point when `capture`.
Outcome run_once(const ProtocolParams& p, bool capture, const ProtocolCheckpoint* resume = nullptr) {
  Outcome out;
  RunControl c;
  c.progress = [&](const ProtocolProgress& g) {
    out.reports.push_back({g.phase, g.cycle, g.fraction, g.phi, g.phi_cycles.size()});
    return true;
  };
  c.resume = resume;
  if (capture) {
    c.checkpoint_due = [] { return true; };
    c.checkpoint = [&](const ProtocolCheckpoint& ck) {
      out.checkpoints.push_back({encode_checkpoint(ck), ck.where(), ck.state.step, out.reports.size()});
      return true;
    };
  }
  out.result = run_protocol(p, c);
  return out;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every double of the state, through the checkpoint encoding (which holds each field of State
// but the hot rows), and the hot rows themselves.
std::string state_bytes(const State& s) {
  ProtocolCheckpoint c;
  c.state = s;
  return encode_checkpoint(c);
}

void expect_identical(const ProtocolResult& a, const ProtocolResult& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_TRUE(same_bits(a.delta_phi, b.delta_phi)) << a.delta_phi << " vs " << b.delta_phi;
  EXPECT_TRUE(same_bits(a.delta_phi_err, b.delta_phi_err));
  EXPECT_TRUE(same_bits(a.phi0, b.phi0));
  EXPECT_TRUE(same_bits(a.storage_modulus, b.storage_modulus));
  EXPECT_TRUE(same_bits(a.loss_modulus, b.loss_modulus));
  EXPECT_TRUE(same_bits(a.l0, b.l0));
  EXPECT_EQ(a.wall_disks, b.wall_disks);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_TRUE(a.shear_effects == b.shear_effects);
  EXPECT_TRUE(same_bits(a.phi_cycles, b.phi_cycles));
  EXPECT_TRUE(same_bits(a.transient_phi_cycles, b.transient_phi_cycles));
  EXPECT_TRUE(same_bits(a.stroboscopic_msd_cycles, b.stroboscopic_msd_cycles));
  EXPECT_TRUE(same_bits(a.irreversible_fraction_cycles, b.irreversible_fraction_cycles));
  EXPECT_TRUE(same_bits(a.stroboscopic_msd, b.stroboscopic_msd));
  EXPECT_EQ(a.stroboscopic_msd_cycles.size(), a.phi_cycles.size());
  EXPECT_EQ(a.relaxation.steps, b.relaxation.steps);
  EXPECT_EQ(a.relaxation.converged, b.relaxation.converged);
  EXPECT_TRUE(same_bits(a.relaxation.phi0, b.relaxation.phi0));
  EXPECT_TRUE(same_bits(a.relaxation.pressure_top, b.relaxation.pressure_top));
  EXPECT_TRUE(same_bits(a.relaxation.pressure_bottom, b.relaxation.pressure_bottom));
  EXPECT_TRUE(same_bits(a.relaxation.kinetic_energy, b.relaxation.kinetic_energy));
  const Series &x = a.series, &y = b.series;
  EXPECT_TRUE(same_bits(x.time, y.time));
  EXPECT_TRUE(same_bits(x.strain, y.strain));
  EXPECT_TRUE(same_bits(x.phi, y.phi));
  EXPECT_TRUE(same_bits(x.pressure_top, y.pressure_top));
  EXPECT_TRUE(same_bits(x.pressure_bottom, y.pressure_bottom));
  EXPECT_TRUE(same_bits(x.shear_stress, y.shear_stress));
  EXPECT_TRUE(same_bits(x.coordination, y.coordination));
  EXPECT_TRUE(same_bits(x.sliding_fraction, y.sliding_fraction));
  EXPECT_TRUE(same_bits(x.kinetic_energy, y.kinetic_energy));
  const StepSettings &s = a.final_settings, &t = b.final_settings;
  EXPECT_EQ(std::memcmp(&s.contact, &t.contact, sizeof s.contact), 0);
  EXPECT_EQ(std::memcmp(&s.drive, &t.drive, sizeof s.drive), 0);
  EXPECT_TRUE(same_bits(s.dt, t.dt) && same_bits(s.max_overlap, t.max_overlap));
  EXPECT_TRUE(state_bytes(a.final_state) == state_bytes(b.final_state)) << "final states differ";
  const auto &ha = a.final_state.particles.hot, &hb = b.final_state.particles.hot;
  ASSERT_EQ(ha.size(), hb.size());
  EXPECT_EQ(std::memcmp(ha.data(), hb.data(), ha.size() * sizeof(HotRow)), 0) << "hot rows differ";
  // A state that moved at all: the comparison is not between two empty runs.
  EXPECT_GT(a.final_state.pairs.size(), 0u);
  EXPECT_GT(a.series.time.size(), 0u);
}

class Resume : public ::testing::TestWithParam<Config> {};

// The uninterrupted run, with and without checkpoints taken at each of its safe points, then
// resumed from checkpoints in each phase: growth (mid and before settling), the start of the
// relaxation, inside it, the start of the shear, transient and measured cycles, the last sample.
TEST_P(Resume, FromEveryPhaseEndsWithTheUninterruptedBits) {
  const ProtocolParams p = small_run(GetParam());
  const Outcome plain = run_once(p, false);
  const Outcome full = run_once(p, true);
  expect_identical(plain.result, full.result, "writing checkpoints changes nothing");
  EXPECT_TRUE(plain.reports == full.reports);
  ASSERT_GT(full.checkpoints.size(), 100u);

  std::vector<std::size_t> picks;
  auto pick_first = [&](const char* prefix) {
    for (std::size_t i = 0; i < full.checkpoints.size(); ++i)
      if (full.checkpoints[i].where.rfind(prefix, 0) == 0) return picks.push_back(i), i;
    ADD_FAILURE() << "no checkpoint in " << prefix;
    return std::size_t{0};
  };
  const std::size_t g = pick_first("growth, increment 1 of");
  picks.push_back(g + 49);   // growth, increment 50
  picks.push_back(g + 99);   // growth, increment 100: the settling still to come
  const std::size_t r = pick_first("relaxation, 0 steps");
  picks.push_back(r + 1);    // one window in
  const std::size_t s = pick_first("shear, cycle 0 ");
  picks.push_back(s + 7);                               // transient cycle
  picks.push_back(s + 30);                              // measured cycle
  picks.push_back(full.checkpoints.size() - 1);         // the last sample before the end
  (void)r;
  for (std::size_t i : picks) {
    const Captured& c = full.checkpoints.at(i);
    const ProtocolCheckpoint ck = decode_checkpoint(c.bytes);
    EXPECT_EQ(encode_checkpoint(ck), c.bytes) << "decode and encode round-trip";
    const Outcome resumed = run_once(p, false, &ck);
    expect_identical(full.result, resumed.result, "resumed from " + c.where);
    std::vector<Report> tail(full.reports.begin() + static_cast<std::ptrdiff_t>(c.reports_before), full.reports.end());
    EXPECT_TRUE(tail == resumed.reports) << "progress after resuming from " << c.where;
    std::printf("%s: resumed from %s: identical\n", GetParam().name, c.where.c_str());
  }
}

// A run of 2T is a run of T that stops after its checkpoint (as a worker that hands its job on),
// then a new run resumed from that checkpoint's file for the other T.
TEST_P(Resume, HalfThenHalfThroughAFileEqualsTheWhole) {
  ProtocolParams p = small_run(GetParam());
  p.frequency = 0.005;  // a longer shear, so that the half falls in it
  p.transient_cycles = 3;
  p.measured_cycles = 8;
  const Outcome whole = run_once(p, false);
  const long long half = whole.result.steps / 2;

  const std::string path = (std::filesystem::temp_directory_path() /
                            ("dilatancy_ck_" + std::to_string(::getpid()) + "_" + GetParam().name)).string();
  RunControl first;
  long long stopped_at = -1;
  first.checkpoint_due = [] { return true; };
  first.checkpoint = [&](const ProtocolCheckpoint& ck) {
    if (ck.state.step < half) return true;
    write_file_atomically(path, encode_checkpoint(ck));
    stopped_at = ck.state.step;
    return false;  // stop here
  };
  EXPECT_THROW(run_protocol(p, first), Cancelled);
  ASSERT_GE(stopped_at, half);
  ASSERT_LT(stopped_at, whole.result.steps);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));

  const ProtocolCheckpoint ck = read_checkpoint_file(path);
  EXPECT_EQ(ck.cursor.phase, ProtocolCursor::Phase::shear) << ck.where();
  std::printf("%s: stopped at %s of %lld steps\n", GetParam().name, ck.where().c_str(), whole.result.steps);
  RunControl second;
  second.resume = &ck;
  const ProtocolResult rest = run_protocol(p, second);
  expect_identical(whole.result, rest, "T + T");
  EXPECT_GE(rest.wall_time_s, ck.wall_time_s) << "wall time counts the first part";
  std::filesystem::remove(path);
}

INSTANTIATE_TEST_SUITE_P(Checkpoint, Resume, ::testing::ValuesIn(kConfigs),
                         [](const auto& info) { return std::string(info.param.name); });

// One checkpoint of a short run, taken in the shear.
std::string shear_checkpoint(const ProtocolParams& p) {
  std::string bytes;
  RunControl c;
  c.checkpoint_due = [] { return true; };
  c.checkpoint = [&](const ProtocolCheckpoint& ck) {
    if (ck.cursor.phase != ProtocolCursor::Phase::shear || ck.cursor.shear.samples_done < 5) return true;
    bytes = encode_checkpoint(ck);
    return false;
  };
  EXPECT_THROW(run_protocol(p, c), Cancelled);
  return bytes;
}

std::string refusal(const std::string& bytes, const ProtocolParams& p) {
  try {
    const ProtocolCheckpoint ck = decode_checkpoint(bytes);
    RunControl c;
    c.resume = &ck;
    run_protocol(p, c);
  } catch (const CheckpointError& e) {
    return e.what();
  }
  return "";
}

TEST(CheckpointRefused, DamagedTruncatedOrMismatched) {
  ProtocolParams p = testing::one_fast_cycle(64, 0.5, 0.05);
  p.relax_max_steps = 10000;
  const std::string good = shear_checkpoint(p);
  ASSERT_GT(good.size(), 1000u);
  ASSERT_EQ(refusal(good, p), "") << "the good one resumes";

  auto expect = [&](const std::string& bytes, const std::string& words, const ProtocolParams& params) {
    const std::string why = refusal(bytes, params);
    EXPECT_NE(why.find(words), std::string::npos) << "expected '" << words << "' in '" << why << "'";
    std::printf("refused: %s\n", why.c_str());
  };
  // A flipped byte anywhere: in the magic, the format version, the length, the checksum, and
  // through the payload (every 97th byte, and the last).
  auto flipped = [&](std::size_t at) {
    std::string b = good;
    b[at] = static_cast<char>(b[at] ^ 0x5a);
    return b;
  };
  expect(flipped(0), "not a dilatancy checkpoint", p);
  expect(flipped(9), "format version", p);
  expect(flipped(17), "the header announces", p);
  expect(flipped(25), "checksum mismatch", p);
  for (std::size_t at = 32; at < good.size(); at += 97) {
    const std::string why = refusal(flipped(at), p);
    ASSERT_NE(why.find("checksum mismatch"), std::string::npos) << "byte " << at << ": '" << why << "'";
  }
  expect(flipped(good.size() - 1), "checksum mismatch", p);
  // Truncated anywhere, or with bytes after its end.
  expect(good.substr(0, good.size() - 1), "truncated", p);
  expect(good.substr(0, good.size() / 2), "truncated", p);
  expect(good.substr(0, 20), "truncated", p);
  expect("", "not a dilatancy checkpoint", p);
  expect(good + "x", "damaged", p);
  // Other parameters.
  ProtocolParams other = p;
  other.mu = 0.25;
  expect(good, "made with other parameters: mu = 0.5 in the checkpoint, 0.25 in this run", other);
  other = p;
  other.seed = 2;
  expect(good, "seed = 1 in the checkpoint, 2 in this run", other);
  // Another engine version (a well-formed checkpoint that says so).
  ProtocolCheckpoint ck = decode_checkpoint(good);
  ck.engine_version = "0.0.1-other";
  expect(encode_checkpoint(ck), "made by engine version 0.0.1-other", p);
  // A payload that passes its checksum but describes no state: an index beyond the particles.
  ck = decode_checkpoint(good);
  ck.state.pairs.second.back() = 1000000;
  expect(encode_checkpoint(ck), "inconsistent payload", p);
  // A file that does not exist.
  EXPECT_THROW(read_checkpoint_file("/nonexistent/dilatancy.ckpt"), CheckpointError);
}

}  // namespace
}  // namespace dilatancy
