#pragma once
// Random sequential placement of non-overlapping disks (the first step of the paper's
// preparation: disks at 0.6 of their final diameters, placed at random).
#include <cstdint>
#include <vector>

namespace dilatancy {

// A portable uniform double in [0, 1) from a 64-bit generator (std distributions differ
// between standard libraries; this does not).
struct Random {
  explicit Random(std::uint64_t seed);
  double uniform();
  std::uint64_t next();

 private:
  std::uint64_t s_[4];
};

// Places disks of the given radii in [0, lx) × [y_lo, y_hi] (periodic in x), largest first,
// none overlapping. Returns x and y; throws InvalidParameter("phi_ini", …) when it cannot.
void place_random(const std::vector<double>& radii, double lx, double y_lo, double y_hi,
                  Random& rng, std::vector<double>& x, std::vector<double>& y);

}  // namespace dilatancy
