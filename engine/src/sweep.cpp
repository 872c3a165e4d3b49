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
  runs.resize(members);
  for (std::size_t m = 0; m < members; ++m) {
    MemberRuns& r = runs[m];
    const std::uint32_t from = begin[lo[m]], to = begin[lo[m + 1]];
    r.spilling_chunks.assign((to - from + kSweepChunk - 1) / kSweepChunk, 0);
    if (m + 1 < members)
      for (std::uint32_t k = from; k < to; ++k)
        if (second[k] >= lo[m + 1]) r.spilling_chunks[(k - from) / kSweepChunk] = 1;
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
