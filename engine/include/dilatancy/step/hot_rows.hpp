#pragma once
// The packed rows the pair loop reads (HotRow, state.hpp) and the flat arrays they copy.
//
// Between rebuilds the integrator keeps the bulk's positions, u and spin in the hot rows only
// (fewer streams in its loop); the flat arrays are brought up to date before a build and when
// a run returns, the only times anything else reads them.
#include <cstddef>

#include "dilatancy/state.hpp"

namespace dilatancy {

inline void refresh_hot(State& s, std::size_t from, std::size_t to) {
  auto& p = s.particles;
  for (std::size_t i = from; i < to; ++i) {
    p.hot[i] = HotRow{p.x[i], p.y[i], p.ux[i], p.uy[i], p.radius[i], p.spin[i], p.x_at_build[i], p.y_at_build[i]};
  }
}

template <bool Spin>
void sync_bulk_from_hot(State& s, std::size_t from, std::size_t to) {
  auto& p = s.particles;
  const HotRow* __restrict hot = p.hot.data();
  for (std::size_t i = from; i < to; ++i) {
    p.x[i] = hot[i].x;
    p.y[i] = hot[i].y;
    p.ux[i] = hot[i].ux;
    p.uy[i] = hot[i].uy;
    if constexpr (Spin) p.spin[i] = hot[i].spin;
  }
}

template <bool Spin>
void sync_bulk_from_hot(State& s) {
  sync_bulk_from_hot<Spin>(s, 0, s.n_bulk);
}

}  // namespace dilatancy
