#pragma once
// Test-only hooks of a protocol run (docs/testing.md "Testing"). Never set outside tests: they exist so
// that a test acts when a run has reached the state it needs, instead of guessing how long the
// run takes, and so that the suite can be run with the engine made much faster.
//
//   DILATANCY_TEST_HOLD_AT=F       hold at the first safe point whose progress fraction is at
//                                  least F, F in (0, 1); with checkpoints on, one is written
//                                  there first, so a test that kills the run while it is held
//                                  knows a checkpoint of that point exists;
//   DILATANCY_TEST_HOLD_RELEASE=P  the hold ends when the file P exists (without it only a stop
//                                  ends it: a signal, a cancel, a final checkpoint);
//   DILATANCY_TEST_SHORTEN=K       the relaxation's windows and limits and the steps per cycle
//                                  (the frequency times K, within the walls' speed limit)
//                                  divided by K, K an integer in [1, 1000]: a run about K times
//                                  shorter (the growth, a small share, is kept: faster it is
//                                  unstable; a large γ0,eff's cycle less), to show that no
//                                  verdict depends on the engine's speed. It changes the
//                                  physics; results made with it are for that check only.
//
// dilatancy-run and dilatancy-worker read them (test_hooks_from_environment) into RunControl.
// A held run says so once on stderr: "test hold: held at <where> (fraction F) ...".
#include <string>

namespace dilatancy {

struct TestHooks {
  double hold_at = 0;              // 0: no hold
  std::string hold_release_file;   // empty: only a stop ends the hold
  int shorten = 1;                 // 1: the protocol as given
  bool any() const { return hold_at > 0 || shorten != 1; }
};

// The variables above; a malformed value throws InvalidParameter naming the variable and the
// allowed range (so a test that sets one wrongly fails at once, not by a run that never holds).
TestHooks test_hooks_from_environment();

struct ProtocolParams;
// The step counts a run with `shorten` = K uses: params' own for K = 1.
ProtocolParams shortened_for_test(const ProtocolParams& params, int shorten);

}  // namespace dilatancy
