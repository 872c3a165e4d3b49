#include "dilatancy/placement.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "dilatancy/errors.hpp"

namespace dilatancy {

namespace {
std::uint64_t splitmix64(std::uint64_t& z) {
  std::uint64_t r = (z += 0x9e3779b97f4a7c15ULL);
  r = (r ^ (r >> 30)) * 0xbf58476d1ce4e5b9ULL;
  r = (r ^ (r >> 27)) * 0x94d049bb133111ebULL;
  return r ^ (r >> 31);
}
std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
}  // namespace

// xoshiro256** (Blackman & Vigna 2018), seeded by splitmix64: same numbers on every platform.
Random::Random(std::uint64_t seed) {
  for (auto& v : s_) v = splitmix64(seed);
}

std::uint64_t Random::next() {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Random::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

void place_random(const std::vector<double>& radii, double lx, double y_lo, double y_hi,
                  Random& rng, std::vector<double>& x, std::vector<double>& y) {
  const std::size_t n = radii.size();
  x.assign(n, 0.0);
  y.assign(n, 0.0);
  if (n == 0) return;
  const double r_max = *std::max_element(radii.begin(), radii.end());
  // Grid of cells at least one largest diameter wide: a disk can only touch the 3×3 around it.
  const int ncx = std::max(1, static_cast<int>(std::floor(lx / (2 * r_max))));
  const int ncy = std::max(1, static_cast<int>(std::floor((y_hi - y_lo) / (2 * r_max))));
  const double wx = lx / ncx, wy = (y_hi - y_lo) / ncy;
  std::vector<std::vector<std::uint32_t>> cells(static_cast<std::size_t>(ncx) * ncy);

  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return radii[a] > radii[b]; });

  const int max_attempts = 100000;
  for (std::size_t idx : order) {
    const double r = radii[idx];
    if (y_hi - y_lo < 2 * r) throw InvalidParameter("phi_ini", "the box is too thin for the disks");
    bool placed = false;
    for (int attempt = 0; attempt < max_attempts && !placed; ++attempt) {
      const double px = lx * rng.uniform();
      const double py = y_lo + r + (y_hi - y_lo - 2 * r) * rng.uniform();
      const int cx = std::min(ncx - 1, static_cast<int>(px / wx));
      const int cy = std::min(ncy - 1, static_cast<int>((py - y_lo) / wy));
      bool free = true;
      for (int dy = -1; dy <= 1 && free; ++dy) {
        const int yy = cy + dy;
        if (yy < 0 || yy >= ncy) continue;
        for (int dx = -1; dx <= 1 && free; ++dx) {
          if (ncx < 3 && dx != 0) continue;
          const int xx = (cx + dx + ncx) % ncx;
          for (std::uint32_t other : cells[static_cast<std::size_t>(yy) * ncx + xx]) {
            double ddx = px - x[other];
            ddx -= lx * std::nearbyint(ddx / lx);
            const double ddy = py - y[other];
            const double reach = r + radii[other];
            if (ddx * ddx + ddy * ddy < reach * reach) {
              free = false;
              break;
            }
          }
        }
      }
      if (free) {
        x[idx] = px;
        y[idx] = py;
        cells[static_cast<std::size_t>(cy) * ncx + cx].push_back(static_cast<std::uint32_t>(idx));
        placed = true;
      }
    }
    if (!placed)
      throw InvalidParameter("phi_ini", "random placement found no free spot; lower phi_ini");
  }
}

}  // namespace dilatancy
