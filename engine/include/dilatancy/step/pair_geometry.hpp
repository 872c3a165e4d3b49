#pragma once
// A pair's separation in the box: x is periodic; y is periodic only without walls.
namespace dilatancy {

// The minimum image as two selects (vectorisable without SSE4.1's round): exact while
// |d| < 1.5 L, which holds because bulk positions are wrapped at each rebuild and move less
// than half the skin between rebuilds, and wall disks are wrapped as they are placed.
[[gnu::always_inline]] inline double minimum_image(double d, double length, double half) {
  d = d > half ? d - length : d;
  return d < -half ? d + length : d;
}

// d = x_a − x_b as a minimum image; returns |d|².
template <bool HasWalls>
[[gnu::always_inline]] inline double pair_separation(double lx, double half_lx, double ly,
                                                     double half_ly, double xa, double ya,
                                                     double xb, double yb, double& dx,
                                                     double& dy) {
  dx = minimum_image(xa - xb, lx, half_lx);
  dy = ya - yb;
  if constexpr (!HasWalls) dy = minimum_image(dy, ly, half_ly);
  return dx * dx + dy * dy;
}

}  // namespace dilatancy
