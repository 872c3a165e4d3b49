#include "dilatancy/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace dilatancy {

namespace {

// One periodic or bounded axis of the cell grid.
struct Axis {
  double origin = 0, width = 1;
  int cells = 1;
  bool periodic = false;

  // A periodic axis needs at least three cells, or the ±1 stencil would visit a cell twice;
  // with fewer it is one cell and the minimum image finds every neighbour.
  static Axis make(double lo, double hi, double cutoff, bool periodic) {
    Axis a;
    a.origin = lo;
    a.periodic = periodic;
    const double length = std::max(hi - lo, 1e-12);
    // Clamped as a double first: the cast of a huge quotient to int is undefined behaviour.
    a.cells = static_cast<int>(std::clamp(std::floor(length / cutoff), 1.0, double{1 << 15}));
    if (periodic && a.cells < 3) a.cells = 1;
    a.width = length / a.cells;
    return a;
  }
  // Fewer, wider cells: still at least the cutoff wide, so the ±1 stencil finds every pair.
  void coarsen(int to) {
    const double length = width * cells;
    cells = std::max(1, to);
    if (periodic && cells < 3) cells = 1;
    width = length / cells;
  }
  int cell_of(double v) const {
    const int c = static_cast<int>(std::floor((v - origin) / width));
    return std::clamp(c, 0, cells - 1);  // clamping keeps neighbours within one cell
  }
};

double wrap(double v, double length) { return v - length * std::floor(v / length); }

}  // namespace

bool needs_rebuild(const State& s) {
  const auto& p = s.particles;
  const std::size_t n = p.size();
  if (s.pairs.begin.size() != n + 1) return true;
  const double limit2 = 0.25 * s.pairs.skin * s.pairs.skin;
  const double lx = s.box.lx, half_lx = 0.5 * lx;
  double max2 = 0;
  // Wall disks are wrapped into the box as they move, so displacements are minimum images.
  for (std::size_t i = 0; i < n; ++i) {
    double dx = p.x[i] - p.x_at_build[i];
    dx = dx > half_lx ? dx - lx : (dx < -half_lx ? dx + lx : dx);
    const double dy = p.y[i] - p.y_at_build[i];
    max2 = std::max(max2, dx * dx + dy * dy);
  }
  return max2 > limit2;
}

void build_pairs(State& s) {
  auto& p = s.particles;
  const std::size_t n = p.size();
  const std::size_t nb = s.n_bulk;
  const double lx = s.box.lx, ly = s.box.ly;
  const double skin = s.pairs.skin;

  for (std::size_t i = 0; i < nb; ++i) {
    p.x[i] = wrap(p.x[i], lx);
    if (s.box.periodic_y) p.y[i] = wrap(p.y[i], ly);
  }
  double r_max = 0, y_lo = 0, y_hi = ly;
  if (n > 0 && !s.box.periodic_y) y_lo = y_hi = p.y[0];
  for (std::size_t i = 0; i < n; ++i) {
    r_max = std::max(r_max, p.radius[i]);
    if (!s.box.periodic_y) {
      y_lo = std::min(y_lo, p.y[i]);
      y_hi = std::max(y_hi, p.y[i]);
    }
  }
  const double cutoff = 2 * r_max + skin;
  Axis ax = Axis::make(0, lx, cutoff, true);
  Axis ay = Axis::make(y_lo, y_hi, cutoff, s.box.periodic_y);
  // A sparse scene (a few disks in a huge box) would otherwise allocate a cell per cutoff²
  // of empty space: keep at most a few cells per particle, coarsening both axes alike.
  const double max_cells = 4.0 * static_cast<double>(n) + 64;
  const double grid = static_cast<double>(ax.cells) * ay.cells;
  if (grid > max_cells) {
    const double shrink = std::sqrt(max_cells / grid);
    ax.coarsen(static_cast<int>(ax.cells * shrink));
    ay.coarsen(static_cast<int>(ay.cells * shrink));
  }

  // Counting sort of particles into cells.
  const std::size_t n_cells = static_cast<std::size_t>(ax.cells) * ay.cells;
  std::vector<std::uint32_t> cell_of(n), cell_start(n_cells + 1, 0), cell_items(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int cx = ax.cell_of(wrap(p.x[i], lx));
    const int cy = ay.cell_of(s.box.periodic_y ? wrap(p.y[i], ly) : p.y[i]);
    cell_of[i] = static_cast<std::uint32_t>(cy * ax.cells + cx);
    ++cell_start[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) cell_start[c + 1] += cell_start[c];
  {
    std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) cell_items[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }

  // old_index[i]: the index particle i had before this build (identity unless sorting).
  std::vector<std::uint32_t> old_index(n);
  for (std::size_t i = 0; i < n; ++i) old_index[i] = static_cast<std::uint32_t>(i);
  if (s.pairs.sort_spatially) {
    std::size_t next = 0;
    for (std::uint32_t item : cell_items)
      if (item < nb) old_index[next++] = item;  // bulk in cell order; walls stay last
    for (auto* v : {&p.x, &p.y, &p.vx, &p.vy, &p.spin, &p.ux, &p.uy, &p.radius, &p.inv_mass,
                    &p.inv_inertia}) {
      std::vector<double> moved(n);
      for (std::size_t i = 0; i < n; ++i) moved[i] = (*v)[old_index[i]];
      v->swap(moved);
    }
    std::vector<std::uint32_t> new_index(n);
    for (std::size_t i = 0; i < n; ++i) new_index[old_index[i]] = static_cast<std::uint32_t>(i);
    std::vector<std::uint32_t> moved_cell(n);
    for (std::size_t i = 0; i < n; ++i) moved_cell[i] = cell_of[old_index[i]];
    cell_of.swap(moved_cell);
    for (auto& item : cell_items) item = new_index[item];
  }

  PairList old = std::move(s.pairs);
  PairList& out = s.pairs;
  out = PairList{};
  out.skin = old.skin;
  out.builds = old.builds + 1;
  out.sort_spatially = old.sort_spatially;
  out.begin.assign(n + 1, 0);
  out.first.reserve(old.first.size() + n);
  out.second.reserve(old.first.size() + n);
  out.history.reserve(old.first.size() + n);
  const bool carry = old.begin.size() == n + 1;
  const double inv_lx = 1.0 / lx, inv_ly = ly > 0 ? 1.0 / ly : 0.0;

  auto neighbours = [](const Axis& a, int c, int* out_cells) {
    if (a.cells == 1) {
      out_cells[0] = 0;
      return 1;
    }
    int k = 0;
    for (int d = -1; d <= 1; ++d) {
      int v = c + d;
      if (a.periodic) v = (v + a.cells) % a.cells;
      else if (v < 0 || v >= a.cells) continue;
      out_cells[k++] = v;
    }
    return k;
  };

  for (std::size_t i = 0; i < n; ++i) {
    out.begin[i] = static_cast<std::uint32_t>(out.first.size());
    const int cx = static_cast<int>(cell_of[i] % ax.cells), cy = static_cast<int>(cell_of[i] / ax.cells);
    int xs[3], ys[3];
    const int nxs = neighbours(ax, cx, xs), nys = neighbours(ay, cy, ys);
    for (int a = 0; a < nys; ++a) {
      for (int b = 0; b < nxs; ++b) {
        const std::size_t c = static_cast<std::size_t>(ys[a]) * ax.cells + xs[b];
        for (std::uint32_t q = cell_start[c]; q < cell_start[c + 1]; ++q) {
          const std::uint32_t j = cell_items[q];
          if (j <= i || (i >= nb && j >= nb)) continue;  // half list; walls are rigid
          double dx = p.x[i] - p.x[j];
          dx -= lx * std::nearbyint(dx * inv_lx);
          double dy = p.y[i] - p.y[j];
          if (s.box.periodic_y) dy -= ly * std::nearbyint(dy * inv_ly);
          const double reach = p.radius[i] + p.radius[j] + skin;
          if (dx * dx + dy * dy >= reach * reach) continue;
          // The stored spring is a scalar along t_ij; swapping i and j flips both the relative
          // displacement and t, so it carries over whichever disk was listed first.
          double h = 0;
          if (carry) {
            const std::uint32_t a = std::min(old_index[i], old_index[j]);
            const std::uint32_t b = std::max(old_index[i], old_index[j]);
            for (std::uint32_t o = old.begin[a]; o < old.begin[a + 1]; ++o)
              if (old.second[o] == b) h = old.history[o];
          }
          out.first.push_back(static_cast<std::uint32_t>(i));
          out.second.push_back(j);
          out.history.push_back(h);
        }
      }
    }
  }
  out.begin[n] = static_cast<std::uint32_t>(out.first.size());
  p.x_at_build = p.x;
  p.y_at_build = p.y;
}

}  // namespace dilatancy
