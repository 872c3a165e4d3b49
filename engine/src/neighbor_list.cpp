#include "dilatancy/neighbor_list.hpp"

#include "dilatancy/step/team.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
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

void build_pairs(State& s) { build_pairs(s, nullptr); }

void build_pairs(State& s, StepTeam* team) {
  auto& p = s.particles;
  const std::size_t n = p.size();
  const std::size_t nb = s.n_bulk;
  const double lx = s.box.lx, ly = s.box.ly;
  const double skin = s.pairs.skin;

  const int members = team ? team->size() : 1;
  // The passes below run on the team, each member over its share of the disks (share_of), and
  // give the serial build's values: the reductions are minima and maxima, and the counting
  // sort keeps the serial order (within a cell, member m's disks after those of the members
  // before it, each member's in index order: index order).
  auto sync = [&] {
    if (team) team->sync();
  };
  // An empty share's extent leaves the combined one as it is.
  struct Extent {
    double r_max = 0, y_lo = HUGE_VAL, y_hi = -HUGE_VAL;
  };
  std::vector<Extent> extents(static_cast<std::size_t>(members));
  split_range(team, n, [&](int m, std::size_t i0, std::size_t i1) {
    for (std::size_t i = i0; i < std::min(i1, nb); ++i) {
      p.x[i] = wrap(p.x[i], lx);
      if (s.box.periodic_y) p.y[i] = wrap(p.y[i], ly);
    }
    Extent e;
    for (std::size_t i = i0; i < i1; ++i) {
      e.r_max = std::max(e.r_max, p.radius[i]);
      e.y_lo = std::min(e.y_lo, p.y[i]);
      e.y_hi = std::max(e.y_hi, p.y[i]);
    }
    extents[static_cast<std::size_t>(m)] = e;
  });
  double r_max = 0, y_lo = 0, y_hi = ly;
  if (n > 0 && !s.box.periodic_y) y_lo = y_hi = p.y[0];
  for (const Extent& e : extents) {
    r_max = std::max(r_max, e.r_max);
    if (!s.box.periodic_y) {
      y_lo = std::min(y_lo, e.y_lo);
      y_hi = std::max(y_hi, e.y_hi);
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

  // Counting sort of particles into cells, stable. counts[m][c]: member m's disks in cell c,
  // then where the first of them goes.
  const std::size_t n_cells = static_cast<std::size_t>(ax.cells) * ay.cells;
  std::vector<std::uint32_t> cell_of(n), cell_start(n_cells + 1), cell_items(n);
  std::vector<std::vector<std::uint32_t>> counts(static_cast<std::size_t>(members));
  std::vector<std::uint32_t> cells_total(static_cast<std::size_t>(members)), bulk_seen(cells_total);
  // old_index[i]: the index particle i had before this build (identity unless sorting).
  std::vector<std::uint32_t> old_index(n);
  const bool sorting = s.pairs.sort_spatially;
  auto sort_job = [&](int m) {
    const std::size_t mm = static_cast<std::size_t>(m);
    std::vector<std::uint32_t>& count = counts[mm];
    count.assign(n_cells, 0);
    const auto [i0, i1] = share_of(members, m, n);
    for (std::size_t i = i0; i < i1; ++i) {
      const int cx = ax.cell_of(wrap(p.x[i], lx));
      const int cy = ay.cell_of(s.box.periodic_y ? wrap(p.y[i], ly) : p.y[i]);
      cell_of[i] = static_cast<std::uint32_t>(cy * ax.cells + cx);
      ++count[cell_of[i]];
    }
    sync();
    const auto [c0, c1] = share_of(members, m, n_cells);
    std::uint32_t total = 0;
    for (std::size_t c = c0; c < c1; ++c)
      for (int k = 0; k < members; ++k) total += counts[static_cast<std::size_t>(k)][c];
    cells_total[mm] = total;
    sync();
    std::uint32_t at = 0;
    for (std::size_t k = 0; k < mm; ++k) at += cells_total[k];
    for (std::size_t c = c0; c < c1; ++c) {
      cell_start[c] = at;
      for (int k = 0; k < members; ++k) {
        std::uint32_t& slot = counts[static_cast<std::size_t>(k)][c];
        const std::uint32_t here = slot;
        slot = at;
        at += here;
      }
    }
    if (m == members - 1) cell_start[n_cells] = static_cast<std::uint32_t>(n);
    sync();
    for (std::size_t i = i0; i < i1; ++i) cell_items[count[cell_of[i]]++] = static_cast<std::uint32_t>(i);
    for (std::size_t i = i0; i < i1; ++i) old_index[i] = static_cast<std::uint32_t>(i);
    if (!sorting) return;
    sync();
    // The bulk in cell order (walls stay last): member m's share of cell_items goes after the
    // bulk disks of the shares before it.
    std::uint32_t bulk = 0;
    for (std::size_t q = i0; q < i1; ++q) bulk += cell_items[q] < nb ? 1 : 0;
    bulk_seen[mm] = bulk;
    sync();
    std::size_t next = 0;
    for (std::size_t k = 0; k < mm; ++k) next += bulk_seen[k];
    for (std::size_t q = i0; q < i1; ++q)
      if (cell_items[q] < nb) old_index[next++] = cell_items[q];
  };
  if (team) team->run(sort_job);
  else sort_job(0);

  if (sorting) {
    // One scratch array passed along (each array's old storage is the next one's scratch): a
    // fresh array per field made the first touch of every page a fault at large N.
    std::vector<double> moved(n);
    const std::uint32_t* const order = old_index.data();
    for (auto* v : {&p.x, &p.y, &p.vx, &p.vy, &p.spin, &p.ux, &p.uy, &p.radius, &p.inv_mass,
                    &p.inv_inertia}) {
      const double* from = v->data();
      double* to = moved.data();
      split_range(team, n, [&](int, std::size_t i0, std::size_t i1) {
        for (std::size_t i = i0; i < i1; ++i) to[i] = from[order[i]];
      });
      v->swap(moved);
    }
    auto permuted = [&](const std::vector<std::uint32_t>& v) {
      std::vector<std::uint32_t> to(n);
      split_range(team, n, [&](int, std::size_t i0, std::size_t i1) {
        for (std::size_t i = i0; i < i1; ++i) to[i] = v[order[i]];
      });
      return to;
    };
    if (p.tag.size() == n) p.tag = permuted(p.tag);  // the disks' identities follow them (state.hpp)
    cell_of = permuted(cell_of);
    std::vector<std::uint32_t> new_index(n);
    split_range(team, n, [&](int, std::size_t i0, std::size_t i1) {  // a permutation: disjoint writes
      for (std::size_t i = i0; i < i1; ++i) new_index[order[i]] = static_cast<std::uint32_t>(i);
    });
    split_range(team, n, [&](int, std::size_t i0, std::size_t i1) {
      for (std::size_t q = i0; q < i1; ++q) cell_items[q] = new_index[cell_items[q]];
    });
  }

  PairList old = std::move(s.pairs);
  PairList& out = s.pairs;
  out = PairList{};
  out.skin = old.skin;
  out.builds = old.builds + 1;
  out.sort_spatially = old.sort_spatially;
  out.begin.assign(n + 1, 0);
  const bool carry = old.begin.size() == n + 1;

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
  // Positions are in [0, L) (bulk wrapped above, walls as placed), so |Δ| < L and the minimum
  // image is one shift by ±L or none: no call to nearbyint, whose call spilled the loop's
  // registers. The shifts as products of the tests, not selects, which gcc made branches
  // (mispredicted wherever candidates straddle the seam). The same values: d − L, d + L or d,
  // give or take an exact zero.
  auto minimum_image = [](double d, double length) {
    const double half = 0.5 * length;
    return d - length * static_cast<double>(d > half) + length * static_cast<double>(d < -half);
  };

  // The candidates' fields in cell order, so each cell's candidates are read in one stream.
  std::vector<double> cand_x(n), cand_y(n), cand_r(n);
  split_range(team, n, [&](int, std::size_t q0, std::size_t q1) {
    for (std::size_t q = q0; q < q1; ++q) {
      const std::uint32_t j = cell_items[q];
      cand_x[q] = p.x[j];
      cand_y[q] = p.y[j];
      cand_r[q] = p.radius[j];
    }
  });
  const bool periodic_y = s.box.periodic_y;
  const std::uint32_t n_bulk = static_cast<std::uint32_t>(nb);
  // The pairs of disks [i0, i1) appended to (first, second) from `count` on; begin[i] = the
  // count where disk i's pairs start. Branch-free compaction: every candidate is written, and
  // the count advances only for a pair (whether a candidate is one is a coin toss the branch
  // predictor loses).
  auto search = [&](std::size_t i0, std::size_t i1, std::vector<std::uint32_t>& first,
                    std::vector<std::uint32_t>& second, std::uint32_t* begin) {
    // Locals, not the closure's references: the stores of the list's uint32 entries could
    // otherwise alias them, and every candidate would reload them (8 % slower).
    const std::uint32_t* const starts = cell_start.data();
    const std::uint32_t* const items = cell_items.data();
    const double *const xs_c = cand_x.data(), *const ys_c = cand_y.data(), *const rs_c = cand_r.data();
    const double box_x = lx, box_y = ly, skin_d = skin;
    const bool wrap_y = periodic_y;
    const std::uint32_t bulk = n_bulk;
    std::uint32_t* f = first.data();
    std::uint32_t* sec = second.data();
    std::size_t capacity = first.size();
    std::size_t count = 0;
    for (std::size_t i = i0; i < i1; ++i) {
      begin[i] = static_cast<std::uint32_t>(count);
      if (i >= bulk) continue;  // wall–wall pairs are never listed: a wall disk pairs with no j > i
      const int cx = static_cast<int>(cell_of[i] % ax.cells), cy = static_cast<int>(cell_of[i] / ax.cells);
      int xs[3], ys[3];
      const int nxs = neighbours(ax, cx, xs), nys = neighbours(ay, cy, ys);
      std::size_t cells[9], n_near = 0, candidates = 0;
      for (int a = 0; a < nys; ++a)
        for (int b = 0; b < nxs; ++b) {
          cells[n_near] = static_cast<std::size_t>(ys[a]) * ax.cells + xs[b];
          candidates += starts[cells[n_near] + 1] - starts[cells[n_near]];
          ++n_near;
        }
      if (count + candidates > capacity) {
        first.resize(2 * (count + candidates));
        second.resize(first.size());
        f = first.data();
        sec = second.data();
        capacity = first.size();
      }
      const double xi = p.x[i], yi = p.y[i], reach_i = p.radius[i] + skin_d;
      const std::uint32_t ii = static_cast<std::uint32_t>(i);
      const std::uint32_t j_min = ii + 1;
      for (std::size_t c = 0; c < n_near; ++c) {
        const std::uint32_t q_end = starts[cells[c] + 1];
        std::uint32_t q = starts[cells[c]];
        // A cell's items are in ascending order (the counting sort is stable, and the spatial
        // sort numbers a cell's bulk disks in that order), so the candidates below j_min, which
        // could never pair, are a prefix: skipped, and a cell of them all (a cell before the
        // disk's own, in cell order) costs one test.
        if (q == q_end || items[q_end - 1] < j_min) continue;
        while (items[q] < j_min) ++q;
        for (; q < q_end; ++q) {
          const std::uint32_t j = items[q];
          const double dx = minimum_image(xi - xs_c[q], box_x);
          const double dy = wrap_y ? minimum_image(yi - ys_c[q], box_y) : yi - ys_c[q];
          const double reach = reach_i + rs_c[q];
          const bool pair = dx * dx + dy * dy < reach * reach;
          f[count] = ii;
          sec[count] = j;
          count += pair ? 1 : 0;
        }
      }
    }
    first.resize(count);
    second.resize(count);
  };
  // The stored spring is a scalar along t_ij; swapping i and j flips both the relative
  // displacement and t, so it carries over whichever disk was listed first.
  auto carry_history = [&](std::size_t k0, std::size_t k1) {
    const std::uint32_t* const old_begin = old.begin.data();
    const std::uint32_t* const old_second = old.second.data();
    const double* const old_history = old.history.data();
    for (std::size_t k = k0; k < k1; ++k) {
      const std::uint32_t a = std::min(old_index[out.first[k]], old_index[out.second[k]]);
      const std::uint32_t b = std::max(old_index[out.first[k]], old_index[out.second[k]]);
      // The match's bits or'ed in under a mask (at most one pair matches): gcc made the
      // select a branch, mispredicted at random.
      std::uint64_t h = 0;
      for (std::uint32_t o = old_begin[a]; o < old_begin[a + 1]; ++o) {
        std::uint64_t bits;
        std::memcpy(&bits, &old_history[o], sizeof bits);
        h |= bits & (std::uint64_t{0} - static_cast<std::uint64_t>(old_second[o] == b));
      }
      std::memcpy(&out.history[k], &h, sizeof h);
    }
  };

  if (members == 1) {
    out.first.resize(std::max<std::size_t>(old.first.size() + n, 64));
    out.second.resize(out.first.size());
    search(0, n, out.first, out.second, out.begin.data());
    out.history.assign(out.first.size(), 0.0);
    if (carry) carry_history(0, out.first.size());
  } else {
    // Member m searches disks [n m / T, n (m + 1) / T) into its own lists; then each copies
    // its lists to their place in the one list. The list is the serial build's, bit for bit.
    std::vector<std::vector<std::uint32_t>> firsts(members), seconds(members);
    std::vector<std::size_t> offset(static_cast<std::size_t>(members) + 1, 0);
    auto job = [&](int m) {
      const auto [i0, i1] = share_of(members, m, n);
      firsts[m].resize(std::max<std::size_t>((old.first.size() + n) / members, 64));
      seconds[m].resize(firsts[m].size());
      search(i0, i1, firsts[m], seconds[m], out.begin.data());
      team->sync();
      if (m == 0) {
        for (int k = 0; k < members; ++k) offset[k + 1] = offset[k] + firsts[k].size();
        out.first.resize(offset[members]);
        out.second.resize(offset[members]);
        out.history.assign(offset[members], 0.0);
      }
      team->sync();
      const std::uint32_t shift = static_cast<std::uint32_t>(offset[m]);
      for (std::size_t i = i0; i < i1; ++i) out.begin[i] += shift;
      std::copy(firsts[m].begin(), firsts[m].end(), out.first.begin() + static_cast<std::ptrdiff_t>(offset[m]));
      std::copy(seconds[m].begin(), seconds[m].end(), out.second.begin() + static_cast<std::ptrdiff_t>(offset[m]));
      if (carry) carry_history(offset[m], offset[m + 1]);
    };
    team->run(job);
  }
  out.begin[n] = static_cast<std::uint32_t>(out.first.size());
  p.x_at_build.resize(n);
  p.y_at_build.resize(n);
  split_range(team, n, [&](int, std::size_t i0, std::size_t i1) {
    std::copy(p.x.begin() + i0, p.x.begin() + i1, p.x_at_build.begin() + i0);
    std::copy(p.y.begin() + i0, p.y.begin() + i1, p.y_at_build.begin() + i0);
  });
}

}  // namespace dilatancy
