// The test-only hooks (dilatancy/test_hooks.hpp) that let the suite wait on a run's state
// instead of its speed: a hold at a progress fraction (after a checkpoint there, until a release
// file exists or the caller stops or asks for a checkpoint), a shortened protocol, and their
// environment variables, refused by name when malformed.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dilatancy/checkpoint.hpp"
#include "dilatancy/errors.hpp"
#include "dilatancy/protocol.hpp"
#include "dilatancy/test_hooks.hpp"

namespace dilatancy {
namespace {

ProtocolParams quick_protocol() {
  ProtocolParams p;
  p.n = 120;
  p.pressure = 2e-3;
  p.gamma = 0.05;
  p.frequency = 0.01;  // 2000 steps per cycle
  p.transient_cycles = 1;
  p.measured_cycles = 2;
  p.growth_steps = 2000;
  p.samples_per_cycle = 10;
  p.relax_max_steps = 30000;
  return p;
}

std::filesystem::path fresh_path(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() /
                 ("dilatancy-hooks-" + std::to_string(::getpid()) + "-" + name);
  std::filesystem::remove(p);
  return p;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

// The hold: at the first safe point at or past its fraction, one checkpoint, then the same
// progress report repeated until the release file exists; the run then ends with the bits of
// the run without a hold.
TEST(TestHooks, HoldWaitsAfterACheckpointAtTheFirstSafePointPastItsFractionUntilReleased) {
  const ProtocolParams p = quick_protocol();
  const ProtocolResult plain = run_protocol(p);

  const auto release = fresh_path("release");
  RunControl c;
  c.test.hold_at = 0.5;
  c.test.hold_release_file = release.string();
  std::vector<double> fractions;
  std::vector<std::size_t> checkpoint_after;  // reports made before each checkpoint
  std::vector<double> checkpoint_fraction;
  int repeats_while_held = 0;
  c.progress = [&](const ProtocolProgress& g) {
    if (!checkpoint_after.empty() && !std::filesystem::exists(release) && g.fraction == fractions.back()) {
      // Held: the same report again. Released after a few, as a test would once it has looked.
      if (++repeats_while_held == 5) std::ofstream(release) << "go";
      return true;
    }
    fractions.push_back(g.fraction);
    return true;
  };
  c.checkpoint_due = [] { return false; };  // only the hold writes one
  c.checkpoint = [&](const ProtocolCheckpoint& ck) {
    checkpoint_after.push_back(fractions.size());
    checkpoint_fraction.push_back(ck.cursor.progress_fraction);
    return true;
  };
  const ProtocolResult held = run_protocol(p, c);
  std::filesystem::remove(release);

  ASSERT_EQ(checkpoint_after.size(), 1u) << "one checkpoint, the hold's";
  EXPECT_EQ(repeats_while_held, 5);
  const std::size_t k = checkpoint_after[0];
  ASSERT_GE(k, 2u);
  EXPECT_GE(checkpoint_fraction[0], 0.5);
  EXPECT_GE(fractions[k - 1], 0.5) << "held at a safe point past the fraction";
  EXPECT_LT(fractions[k - 2], 0.5) << "the first such safe point";
  EXPECT_EQ(held.steps, plain.steps);
  EXPECT_TRUE(same_bits(held.phi_cycles, plain.phi_cycles)) << "a hold changes nothing";
  EXPECT_TRUE(same_bits(held.series.phi, plain.series.phi));
  EXPECT_EQ(std::memcmp(&held.delta_phi, &plain.delta_phi, sizeof(double)), 0);
}

// Without a release file a hold ends only by a stop: a checkpoint that becomes due (a signal,
// a worker's final checkpoint) is written and the run stops there; or the progress callback
// says stop. Either way the run is Cancelled, never finished.
TEST(TestHooks, HoldEndsByADueCheckpointOrAStop) {
  const ProtocolParams p = quick_protocol();
  {
    RunControl c;
    c.test.hold_at = 0.3;
    int reports_while_held = 0;
    bool stop_asked = false;
    std::vector<std::string> written;
    c.progress = [&](const ProtocolProgress&) {
      if (!written.empty() && ++reports_while_held == 3) stop_asked = true;
      return true;
    };
    c.checkpoint_due = [&] { return stop_asked; };
    c.checkpoint = [&](const ProtocolCheckpoint& ck) {
      written.push_back(ck.where());
      return !stop_asked;  // the final one stops the run
    };
    EXPECT_THROW(run_protocol(p, c), Cancelled);
    ASSERT_EQ(written.size(), 2u) << "the hold's checkpoint, then the due one";
    EXPECT_EQ(written[0], written[1]) << "both where the run is held";
  }
  {
    RunControl c;
    c.test.hold_at = 0.3;
    double last = 0;
    int same = 0;
    c.progress = [&](const ProtocolProgress& g) {
      same = g.fraction == last ? same + 1 : 0;
      last = g.fraction;
      return same < 3;  // held: the third repeat says stop
    };
    EXPECT_THROW(run_protocol(p, c), Cancelled);
    EXPECT_GE(last, 0.3);
  }
}

// A periodic checkpoint that comes due while held is written, and the hold goes on (only the
// release file, or a checkpoint whose writer says stop, ends it): a worker that checkpoints every
// 0.3 s stays held until the test kills it.
TEST(TestHooks, APeriodicCheckpointWhileHeldDoesNotEndTheHold) {
  const ProtocolParams p = quick_protocol();
  const auto release = fresh_path("release-periodic");
  RunControl c;
  c.test.hold_at = 0.5;
  c.test.hold_release_file = release.string();
  std::vector<std::string> written;  // where each checkpoint stood
  c.progress = [&](const ProtocolProgress&) { return true; };
  c.checkpoint_due = [&] { return !written.empty(); };  // due at every look once held: the periodic case
  c.checkpoint = [&](const ProtocolCheckpoint& ck) {
    written.push_back(ck.where());
    if (written.size() == 21) std::ofstream(release) << "go";
    return true;
  };
  const ProtocolResult r = run_protocol(p, c);
  std::filesystem::remove(release);
  ASSERT_GE(written.size(), 21u);
  for (std::size_t k = 1; k <= 20; ++k)
    EXPECT_EQ(written[k], written[0]) << "checkpoint " << k << " was not written while held";
  EXPECT_EQ(r.phi_cycles.size(), static_cast<std::size_t>(p.measured_cycles)) << "and then the run finished";
}

// Shortened K times: about K times fewer steps (the growth kept), the same number of samples and cycles, and the
// result still names the parameters as given.
TEST(TestHooks, ShortenDividesEveryStepCountAndKeepsTheParameters) {
  ProtocolParams p = quick_protocol();
  p.frequency = 0.001;  // 20000 steps per cycle
  p.relax_min_steps = 20000;
  const ProtocolResult whole = run_protocol(p);
  RunControl c;
  c.test.shorten = 10;
  const ProtocolResult short_run = run_protocol(p, c);
  EXPECT_LT(short_run.steps * 5, whole.steps) << short_run.steps << " vs " << whole.steps;
  EXPECT_GT(short_run.steps * 20, whole.steps) << short_run.steps << " vs " << whole.steps;
  EXPECT_EQ(short_run.series.time.size(), whole.series.time.size());
  EXPECT_EQ(short_run.phi_cycles.size(), whole.phi_cycles.size());
  EXPECT_EQ(short_run.params.frequency, p.frequency);
  EXPECT_EQ(short_run.params.growth_steps, p.growth_steps);

  const ProtocolParams s = shortened_for_test(p, 10);
  EXPECT_EQ(s.growth_steps, p.growth_steps) << "the growth is kept";
  EXPECT_EQ(s.relax_min_steps, 2000);
  EXPECT_DOUBLE_EQ(s.frequency, 0.01);
  // A cycle keeps at least its samples' steps: the frequency stops where it would lose them.
  p.frequency = 0.01;
  p.samples_per_cycle = 300;
  EXPECT_DOUBLE_EQ(shortened_for_test(p, 10).frequency, 1.0 / (p.dt * 300));
}

struct ScopedEnv {
  explicit ScopedEnv(std::vector<std::pair<const char*, const char*>> vars) {
    for (const char* n : {"DILATANCY_TEST_HOLD_AT", "DILATANCY_TEST_HOLD_RELEASE", "DILATANCY_TEST_SHORTEN"})
      ::unsetenv(n);
    for (auto [name, value] : vars) ::setenv(name, value, 1);
  }
  ~ScopedEnv() {
    for (const char* n : {"DILATANCY_TEST_HOLD_AT", "DILATANCY_TEST_HOLD_RELEASE", "DILATANCY_TEST_SHORTEN"})
      ::unsetenv(n);
  }
};

TEST(TestHooks, EnvironmentIsReadAndMalformedValuesAreRefusedByName) {
  {
    ScopedEnv env({});
    const TestHooks h = test_hooks_from_environment();
    EXPECT_FALSE(h.any());
  }
  {
    ScopedEnv env({{"DILATANCY_TEST_HOLD_AT", "0.25"}, {"DILATANCY_TEST_HOLD_RELEASE", "/tmp/x"},
                   {"DILATANCY_TEST_SHORTEN", "10"}});
    const TestHooks h = test_hooks_from_environment();
    EXPECT_DOUBLE_EQ(h.hold_at, 0.25);
    EXPECT_EQ(h.hold_release_file, "/tmp/x");
    EXPECT_EQ(h.shorten, 10);
  }
  const auto refused = [](std::vector<std::pair<const char*, const char*>> vars, const std::string& field,
                          const std::string& words) {
    ScopedEnv env(std::move(vars));
    try {
      test_hooks_from_environment();
      ADD_FAILURE() << field << ": accepted";
    } catch (const InvalidParameter& e) {
      EXPECT_EQ(e.field(), field) << e.what();
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  refused({{"DILATANCY_TEST_HOLD_AT", "1"}}, "DILATANCY_TEST_HOLD_AT", "in (0, 1)");
  refused({{"DILATANCY_TEST_HOLD_AT", "0"}}, "DILATANCY_TEST_HOLD_AT", "in (0, 1)");
  refused({{"DILATANCY_TEST_HOLD_AT", "half"}}, "DILATANCY_TEST_HOLD_AT", "must be a number");
  refused({{"DILATANCY_TEST_HOLD_RELEASE", "/tmp/x"}}, "DILATANCY_TEST_HOLD_RELEASE", "needs DILATANCY_TEST_HOLD_AT");
  refused({{"DILATANCY_TEST_SHORTEN", "2.5"}}, "DILATANCY_TEST_SHORTEN", "integer in [1, 1000]");
  refused({{"DILATANCY_TEST_SHORTEN", "0"}}, "DILATANCY_TEST_SHORTEN", "integer in [1, 1000]");
  refused({{"DILATANCY_TEST_SHORTEN", "5000"}}, "DILATANCY_TEST_SHORTEN", "integer in [1, 1000]");
}

}  // namespace
}  // namespace dilatancy
