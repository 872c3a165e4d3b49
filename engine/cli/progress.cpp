#include "progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace dilatancy::cli {

namespace {

constexpr double kPlainInterval_s = 2.0;   // plain lines: at most one per interval
constexpr double kRedrawInterval_s = 0.1;  // terminal bar: redraws beyond ~10 Hz are wasted
constexpr int kBarWidth = 24;

std::string format_duration(double s) {
  char buf[32];
  if (!std::isfinite(s) || s < 0) return "?";
  const long long t = std::llround(s);
  if (t < 60) std::snprintf(buf, sizeof buf, "%llds", t);
  else if (t < 3600) std::snprintf(buf, sizeof buf, "%lldm%02llds", t / 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%lldh%02lldm", t / 3600, (t / 60) % 60);
  return buf;
}

}  // namespace

ProgressReporter::ProgressReporter(bool enabled)
    : enabled_(enabled), tty_(enabled && isatty(STDERR_FILENO) == 1), start_(Clock::now()),
      last_print_(start_) {}

ProgressReporter::~ProgressReporter() { finish(); }

std::string ProgressReporter::describe(const Snapshot& p, bool bar) const {
  const double fraction = std::clamp(p.fraction, 0.0, 1.0);
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  // Before a percent of the run (or a second) has passed the rate says little.
  const double eta = fraction > 0.01 && elapsed > 1 ? elapsed * (1 - fraction) / fraction : NAN;
  char buf[160];
  std::string out = p.phase;
  if (p.phase == "shear") {
    std::snprintf(buf, sizeof buf, " cycle %.1f/%d", p.cycle, p.cycles_total);
    out += buf;
  }
  if (bar) {
    const int filled = static_cast<int>(fraction * kBarWidth);
    out += " [" + std::string(filled, '#') + std::string(kBarWidth - filled, '-') + "]";
  }
  std::snprintf(buf, sizeof buf, " %.0f%% phi=%.5f ETA %s", 100 * fraction, p.phi,
                format_duration(eta).c_str());
  return out + buf;
}

void ProgressReporter::update(const ProtocolProgress& p) {
  if (!enabled_) return;
  const bool new_phase = p.phase != latest_.phase;
  latest_ = {p.phase, p.cycle, p.fraction, p.phi, p.cycles_total};
  pending_ = true;
  const double since = std::chrono::duration<double>(Clock::now() - last_print_).count();
  if (new_phase || since >= (tty_ ? kRedrawInterval_s : kPlainInterval_s)) show(latest_);
}

void ProgressReporter::show(const Snapshot& p) {
  if (tty_) {
    std::fprintf(stderr, "\r%s\033[K", describe(p, true).c_str());  // \033[K: clear the rest
    bar_drawn_ = true;
  } else {
    std::fprintf(stderr, "%s\n", describe(p, false).c_str());
  }
  std::fflush(stderr);
  last_print_ = Clock::now();
  pending_ = false;
}

void ProgressReporter::note(const std::string& line) {
  if (!enabled_) return;
  finish();
  std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
}

void ProgressReporter::finish() {
  if (pending_) show(latest_);
  if (!bar_drawn_) return;
  std::fputc('\n', stderr);
  std::fflush(stderr);
  bar_drawn_ = false;
}

}  // namespace dilatancy::cli
