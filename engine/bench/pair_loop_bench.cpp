// The pair loop alone, portable against the hand-vectorised forms (issue 19: the AVX2 loop
// against the portable one on AVX2 machines, and against the AVX-512 one where a CPU has
// both), on the same sheared N = 4000 walled packing as dilatancy-bench and micro_bench.cpp.
// Each benchmark is one loop and law: `Portable` is PairForces<…>::portable<false> over the
// whole list, `Avx2` and `Avx512` their loop plus the portable remainder (what
// PairForces::fast runs); Arg 100 is μ = 1 (Cundall–Strack), 0 frictionless. Forces pile up and
// springs move on between iterations: only the time matters.
//
// The counter `ns_per_particle_step` is the loop's time per bulk disk. The machine is shared:
// run the loops interleaved and take medians, e.g.
//   dilatancy-pair-loop-bench --benchmark_repetitions=15
//       --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <map>

#include "dilatancy/engine.hpp"
#include "dilatancy/neighbor_list.hpp"
#include "dilatancy/stepper.hpp"
#include "sheared_packing.hpp"

namespace {

using dilatancy::Contact;
using dilatancy::NormalLinearDashpot;
using Frictional = Contact<NormalLinearDashpot, dilatancy::TangentialCundallStrack>;
using Frictionless = Contact<NormalLinearDashpot, dilatancy::TangentialNone>;

struct Prepared {
  dilatancy::State state;
  dilatancy::StepSettings settings;
};

// The shared workload (sheared_packing.hpp) with a fresh list and hot rows.
const Prepared& fresh_packing(double mu) {
  static std::map<double, Prepared> cache;
  auto it = cache.find(mu);
  if (it != cache.end()) return it->second;
  const dilatancy::bench::Prepared& shared = dilatancy::bench::sheared_packing(mu);
  Prepared out{shared.state, shared.settings};
  dilatancy::build_pairs(out.state);
  dilatancy::refresh_hot(out.state, 0, out.state.n_total());
  return cache.emplace(mu, std::move(out)).first->second;
}

enum class Form { portable, avx2, avx512 };

template <class C, Form F>
void BM_PairLoop(benchmark::State& st) {
  using Loop = dilatancy::PairForces<C, true>;
  Prepared run = fresh_packing(st.range(0) / 100.0);
  dilatancy::VectorPairLoop vector_loop = nullptr;
  if constexpr (F == Form::avx2) {
    if (!dilatancy::avx2_available()) return st.SkipWithError("no AVX2 on this CPU");
    vector_loop = dilatancy::avx2_pair_loop(C::Normal::id, C::Tangential::id, true);
  } else if constexpr (F == Form::avx512) {
    if (!dilatancy::avx512_available()) return st.SkipWithError("no AVX-512 on this CPU");
    vector_loop = dilatancy::avx512_pair_loop(C::Normal::id, C::Tangential::id, true);
  }
  if (F != Form::portable && !vector_loop) return st.SkipWithError("not in this build");
  const dilatancy::PairLoopArgs q = Loop::args(run.state, run.settings, 0, run.state.pairs.size());
  for (auto _ : st) {
    const std::size_t done = vector_loop ? vector_loop(q) : 0;
    Loop::template portable<false>(q, done);
    benchmark::ClobberMemory();
  }
  const double items = static_cast<double>(st.iterations()) * static_cast<double>(run.state.n_bulk);
  st.SetItemsProcessed(static_cast<long long>(items));
  // Seconds per 1e-9 items: ns per particle-step.
  st.counters["ns_per_particle_step"] =
      benchmark::Counter(items * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  st.counters["pairs_per_particle"] =
      static_cast<double>(run.state.pairs.size()) / static_cast<double>(run.state.n_bulk);
}

BENCHMARK(BM_PairLoop<Frictional, Form::portable>)->Name("Portable/mu1")->Arg(100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PairLoop<Frictional, Form::avx2>)->Name("Avx2/mu1")->Arg(100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PairLoop<Frictional, Form::avx512>)->Name("Avx512/mu1")->Arg(100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PairLoop<Frictionless, Form::portable>)->Name("Portable/mu0")->Arg(0)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PairLoop<Frictionless, Form::avx2>)->Name("Avx2/mu0")->Arg(0)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PairLoop<Frictionless, Form::avx512>)->Name("Avx512/mu0")->Arg(0)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
