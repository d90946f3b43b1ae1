// One step of the runtime filters on the per-tick path (docs/filters.md quotes the numbers).
#include <benchmark/benchmark.h>

#include "sinsalign/estimator/filters.hpp"
#include "sinsalign/sim/scenario.hpp"

using namespace sinsalign;

namespace {

const SeedFilters& seed_filters() {
    static const SeedFilters s = design_seed_filters(FilterDesign{}, 0.001, 0.05);
    return s;
}

// The input changes every step (a ramp with a wobble), as the cumulative increments do.
template <int Channels>
void bench_step(benchmark::State& state, const DigitalFilterDesign& d) {
    using Vec = typename IirFilter<Channels>::Vec;
    IirFilter<Channels> f(d);
    Vec x = Vec::LinSpaced(Channels, 1.0, 2.0);
    const Vec inc = Vec::Constant(1e-3);
    f.reset_ramp(x, inc);
    double wobble = 1e-6;
    for (auto _ : state) {
        x += inc;
        x(0) += wobble;
        wobble = -wobble;
        benchmark::DoNotOptimize(f.step(x));
    }
    state.SetItemsProcessed(state.iterations());
}

void BM_IirFilter6_T1(benchmark::State& s) { bench_step<6>(s, seed_filters().t1); }
void BM_IirFilter6_T(benchmark::State& s) { bench_step<6>(s, seed_filters().t); }
void BM_IirFilter5_Chi(benchmark::State& s) { bench_step<5>(s, seed_filters().chi); }

void BM_RunningMean5(benchmark::State& state) {
    RunningMean<5> m;
    RunningMean<5>::Vec x = RunningMean<5>::Vec::LinSpaced(5, 0.0, 1.0);
    for (auto _ : state) {
        x += 1e-9;
        m.add(x);
        benchmark::DoNotOptimize(m.mean());
    }
}

}  // namespace

BENCHMARK(BM_IirFilter6_T1);
BENCHMARK(BM_IirFilter6_T);
BENCHMARK(BM_IirFilter5_Chi);
BENCHMARK(BM_RunningMean5);
