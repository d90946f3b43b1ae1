// Issue 15: the lock-step batch against the scalar path, per run and per T1 tick of the seed's
// Monte Carlo case (600 000 ticks per run), and campaigns of 32 runs on 1 and 2 threads with the
// scalar path (lanes = 1, what run_campaign did before) and the batch (lanes = 8). The numbers
// quoted in docs/montecarlo.md come from here and from callgrind.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "io/scenario_toml.hpp"
#include "sinsalign/sim/montecarlo.hpp"

using namespace sinsalign;

namespace {

const Scenario& seed_mc() {
    static const Scenario s =
        io::load_scenario(std::string(SINSALIGN_SOURCE_DIR) + "/scenarios/seed_montecarlo.toml");
    return s;
}

void set_counters(benchmark::State& state, long runs) {
    const double ticks = static_cast<double>(seed_mc().timing.ticks_t1());
    state.SetItemsProcessed(runs);
    state.counters["ns_per_tick"] =
        benchmark::Counter(static_cast<double>(runs) * ticks * 1e-9,
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// One run on the scalar path (run_monte_carlo_one = simulate_alignment).
void BM_ScalarRun(benchmark::State& state) {
    long k = 0;
    for (auto _ : state) benchmark::DoNotOptimize(run_monte_carlo_one(seed_mc(), 1, k++));
    set_counters(state, state.iterations());
}

// range(0) runs in lock-step; time per batch, items = runs.
void BM_BatchRuns(benchmark::State& state) {
    const long lanes = state.range(0);
    long k = 0;
    for (auto _ : state) {
        std::vector<long> idx;
        for (long i = 0; i < lanes; ++i) idx.push_back(k++);
        benchmark::DoNotOptimize(run_monte_carlo_batch(seed_mc(), 1, idx));
    }
    set_counters(state, state.iterations() * lanes);
}

// A campaign of 32 runs: range(0) threads, range(1) lanes (1 = the scalar path), no prediction.
void BM_Campaign32(benchmark::State& state) {
    CampaignOptions o;
    o.runs = 32;
    o.threads = static_cast<int>(state.range(0));
    o.batch = static_cast<int>(state.range(1));
    o.predict = false;
    for (auto _ : state) benchmark::DoNotOptimize(run_campaign(seed_mc(), o));
    set_counters(state, state.iterations() * o.runs);
}

}  // namespace

BENCHMARK(BM_ScalarRun)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BatchRuns)->Arg(1)->Arg(2)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Campaign32)
    ->Args({1, 1})
    ->Args({1, 8})
    ->Args({2, 1})
    ->Args({2, 8})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
