#pragma once
// Progress of a run on stderr. On a terminal: one line redrawn with '\r' (phase, cycle, bar,
// percent, φ, ETA). Otherwise (a log file, CI): plain lines at phase changes and at most every
// two seconds between them, so logs stay short however long the run.
#include <chrono>
#include <string>

#include "dilatancy/protocol.hpp"

namespace dilatancy::cli {

class ProgressReporter {
 public:
  explicit ProgressReporter(bool enabled);  // draws a bar when stderr is a terminal
  ~ProgressReporter();                      // ends an unfinished bar's line
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  void update(const ProtocolProgress& p);
  void note(const std::string& line);  // a line of its own (start and end messages)
  void finish();  // shows the latest state if it was skipped, then ends the bar's line

 private:
  using Clock = std::chrono::steady_clock;
  struct Snapshot {  // what a line shows; ProtocolProgress less its growing phi_cycles
    std::string phase;
    double cycle = 0, fraction = 0, phi = 0;
    int cycles_total = 0;
  };
  std::string describe(const Snapshot& p, bool bar) const;
  void show(const Snapshot& p);

  bool enabled_, tty_;
  bool bar_drawn_ = false;
  bool pending_ = false;  // latest_ not shown yet
  Snapshot latest_;
  Clock::time_point start_, last_print_;
};

}  // namespace dilatancy::cli
