// Google Benchmark microbenchmarks of the parts of a step: one whole step, the pair loop alone
// (AVX-512 and portable), the neighbour-list build, on the same sheared N = 4000 packing as
// dilatancy-bench. Items are particle-steps, so
// `items_per_second` inverts to ns per particle-step.
#include <benchmark/benchmark.h>


#include "dilatancy/engine.hpp"
#include "dilatancy/neighbor_list.hpp"
#include "dilatancy/stepper.hpp"
#include "sheared_packing.hpp"

namespace {

using dilatancy::bench::Prepared;
using dilatancy::bench::sheared_packing;

void BM_Step(benchmark::State& st) {
  const double mu = st.range(0) / 100.0;
  Prepared run = sheared_packing(mu);
  dilatancy::StepSums sums;
  for (auto _ : st) dilatancy::advance(run.state, run.effects, run.settings, 100, sums);
  st.SetItemsProcessed(st.iterations() * 100 * static_cast<long long>(run.state.n_bulk));
  st.counters["pairs_per_particle"] =
      static_cast<double>(run.state.pairs.size()) / run.state.n_bulk;
}
BENCHMARK(BM_Step)->Arg(100)->Arg(0)->Unit(benchmark::kMillisecond);

// The frictional pair loop alone on a fresh list (forces accumulate and springs move on between
// iterations: only the time matters). Arg: 1 for the fastest loop the CPU allows, 0 portable.
void BM_PairLoop(benchmark::State& st) {
  using Frictional = dilatancy::Contact<dilatancy::NormalLinearDashpot, dilatancy::TangentialCundallStrack>;
  using Loop = dilatancy::PairForces<Frictional, true>;
  Prepared run = sheared_packing(1.0);
  dilatancy::build_pairs(run.state);
  dilatancy::refresh_hot(run.state, 0, run.state.n_total());
  dilatancy::set_pair_loop(st.range(0) ? dilatancy::PairLoop::fastest : dilatancy::PairLoop::portable);
  st.SetLabel(dilatancy::pair_loop_in_use());
  const dilatancy::VectorPairLoop vector_loop =
      dilatancy::vector_pair_loop(Frictional::Normal::id, Frictional::Tangential::id, true);
  for (auto _ : st) Loop::fast(run.state, run.settings, vector_loop);
  dilatancy::set_pair_loop(dilatancy::PairLoop::fastest);
  st.SetItemsProcessed(st.iterations() * static_cast<long long>(run.state.n_bulk));
  st.counters["pairs_per_particle"] =
      static_cast<double>(run.state.pairs.size()) / run.state.n_bulk;
}
BENCHMARK(BM_PairLoop)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

void BM_BuildPairs(benchmark::State& st) {
  Prepared run = sheared_packing(st.range(0) / 100.0);
  for (auto _ : st) dilatancy::build_pairs(run.state);
  st.SetItemsProcessed(st.iterations() * static_cast<long long>(run.state.n_total()));
}
BENCHMARK(BM_BuildPairs)->Arg(100)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
