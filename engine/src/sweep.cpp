#include "dilatancy/step/sweep.hpp"

namespace dilatancy {

void split_member_runs(const State& s, const std::vector<std::uint32_t>& lo,
                       std::vector<MemberRuns>& runs, std::vector<std::uint8_t>& late_mark) {
  const std::size_t members = lo.size() - 1;
  const std::uint32_t n_bulk = static_cast<std::uint32_t>(s.n_bulk);
  const std::uint32_t* begin = s.pairs.begin.data();
  const std::uint32_t* second = s.pairs.second.data();
  late_mark.assign(n_bulk, 0);
  // The pairs of member m list first disks in [lo[m], lo[m+1]): a second disk past that range
  // (and in the bulk: wall disks are never integrated here) is a later member's, and waits.
  for (std::size_t m = 0; m + 1 < members; ++m)
    for (std::uint32_t k = begin[lo[m]]; k < begin[lo[m + 1]]; ++k)
      if (second[k] >= lo[m + 1] && second[k] < n_bulk) late_mark[second[k]] = 1;
  // toucher[w]: the one member whose pairs list wall disk n_bulk + w, none or several.
  constexpr std::int32_t kNone = -1, kSeveral = -2;
  const std::uint32_t n_walls = static_cast<std::uint32_t>(s.n_total()) - n_bulk;
  std::vector<std::int32_t> toucher(n_walls, kNone);
  for (std::size_t m = 0; m < members; ++m)
    for (std::uint32_t k = begin[lo[m]]; k < begin[lo[m + 1]]; ++k)
      if (second[k] >= n_bulk) {
        std::int32_t& t = toucher[second[k] - n_bulk];
        t = (t == kNone || t == static_cast<std::int32_t>(m)) ? static_cast<std::int32_t>(m) : kSeveral;
      }
  runs.resize(members);
  for (std::size_t m = 0; m < members; ++m) {
    MemberRuns& r = runs[m];
    // The run of wall disks touched by m alone (or by no one) holding most of m's.
    r.direct_walls = {0, 0};
    if (m + 1 < members) {
      std::uint32_t best = 0;
      for (std::uint32_t w = 0; w < n_walls;) {
        const std::int32_t own = static_cast<std::int32_t>(m);
        if (toucher[w] != own && toucher[w] != kNone) {
          ++w;
          continue;
        }
        std::uint32_t e = w, mine = 0;
        for (; e < n_walls && (toucher[e] == own || toucher[e] == kNone); ++e) mine += toucher[e] == own;
        if (mine > best) {
          best = mine;
          r.direct_walls = {n_bulk + w, n_bulk + e};
        }
        w = e;
      }
    }
    const std::uint32_t from = begin[lo[m]], to = begin[lo[m + 1]];
    r.spilling_chunks.assign((to - from + kSweepChunk - 1) / kSweepChunk, 0);
    if (m + 1 < members)
      for (std::uint32_t k = from; k < to; ++k)
        if (second[k] >= lo[m + 1] && (second[k] < r.direct_walls.begin || second[k] >= r.direct_walls.end))
          r.spilling_chunks[(k - from) / kSweepChunk] = 1;
    r.early.clear();
    r.late.clear();
    std::uint32_t d = lo[m];
    const std::uint32_t end = lo[m + 1];
    while (d < end) {
      std::uint32_t e = d;
      while (e < end && !late_mark[e]) ++e;
      // [d, e) free of marks: early if long enough (or the member's whole rest).
      if (e > d && (e - d >= kMinEarlyRun || (d == lo[m] && e == end))) {
        r.early.push_back({d, e});
      } else if (e > d) {
        if (!r.late.empty() && r.late.back().end == d) r.late.back().end = e;
        else r.late.push_back({d, e});
      }
      d = e;
      while (e < end && late_mark[e]) ++e;
      if (e > d) {
        if (!r.late.empty() && r.late.back().end == d) r.late.back().end = e;
        else r.late.push_back({d, e});
      }
      d = e;
    }
  }
}

}  // namespace dilatancy
