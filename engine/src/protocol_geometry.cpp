#include "dilatancy/protocol_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace dilatancy {

int protocol_wall_disks(int n, double phi_ini) {
  double area = 0;  // N/4 disks of each size
  for (double d : kProtocolDiameters) area += (n / 4) * std::numbers::pi * d * d / 4.0;
  // L0 = N_w d0: the wall disks touch, giving a rough wall; N_w is chosen so the box is about
  // square at φ_ini (L_y ≈ L0), and at least 4 so the periodic cell list has room.
  return std::max(4, static_cast<int>(std::lround(std::sqrt(area / phi_ini))));
}

double protocol_box_height(double bulk_area, int n_wall, double phi_ini, int region) {
  const double d0 = 1.0, l0 = n_wall * d0;
  switch (region) {
    case 1: return bulk_area / (phi_ini * l0);
    case 2: return bulk_area / (phi_ini * l0) + d0;  // the walls' inner edges are d0/2 inside
    default: return (bulk_area + n_wall * std::numbers::pi * d0 * d0 / 4.0) / (phi_ini * l0);  // eq. (10)
  }
}

}  // namespace dilatancy
