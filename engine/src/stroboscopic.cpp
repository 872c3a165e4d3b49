#include "dilatancy/stroboscopic.hpp"

#include <cmath>

namespace dilatancy {

StroboscopicFrame stroboscopic_frame(const State& s) {
  StroboscopicFrame f;
  const auto& p = s.particles;
  const std::size_t n = s.n_bulk;
  f.x.resize(n);
  f.y.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t id = p.tag.size() == p.size() ? p.tag[i] : i;
    f.x[id] = p.x[i];
    f.y[id] = p.y[i];
  }
  f.lx = s.box.lx;
  f.y_bottom = s.walls.present ? s.walls.y_bottom : 0.0;
  f.height = s.walls.present ? s.walls.y_top - s.walls.y_bottom : s.box.ly;
  return f;
}

StroboscopicStep stroboscopic_step(const StroboscopicFrame& before, const StroboscopicFrame& after,
                                   double tolerance) {
  StroboscopicStep out;
  const std::size_t n = before.x.size();
  if (n == 0 || after.x.size() != n) return out;
  const double scale = after.height > 0 ? before.height / after.height : 1.0;
  double sum = 0;
  std::size_t moved = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double dx = after.x[i] - before.x[i];
    dx -= before.lx * std::round(dx / before.lx);  // the minimum image across the period
    const double dy = (after.y[i] - after.y_bottom) * scale - (before.y[i] - before.y_bottom);
    const double d2 = dx * dx + dy * dy;
    sum += d2;
    moved += d2 > tolerance * tolerance;
  }
  out.msd = sum / static_cast<double>(n);
  out.irreversible_fraction = static_cast<double>(moved) / static_cast<double>(n);
  return out;
}

}  // namespace dilatancy
