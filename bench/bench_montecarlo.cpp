// Monte Carlo (issue 6): the sampler, the per-tick noise source, one run of the seed's case with
// its dispersion, a small campaign on 1 and 2 threads, and the prediction (docs/montecarlo.md
// quotes the numbers).
#include <benchmark/benchmark.h>

#include <string>

#include "io/scenario_toml.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/sim/montecarlo.hpp"

using namespace sinsalign;

namespace {

const Scenario& mc_scenario() {
    static const Scenario s =
        io::load_scenario(std::string(SINSALIGN_SOURCE_DIR) + "/scenarios/seed_montecarlo.toml");
    return s;
}

void BM_RngNormal(benchmark::State& state) {
    Rng r(1);
    for (auto _ : state) benchmark::DoNotOptimize(r.normal());
    state.SetItemsProcessed(state.iterations());
}

void BM_RngUniform(benchmark::State& state) {
    Rng r(1);
    for (auto _ : state) benchmark::DoNotOptimize(r.uniform());
    state.SetItemsProcessed(state.iterations());
}

// One T1 tick with every random error on: 6 white + 6 Gauss-Markov channels (18 normals).
void BM_RandomSensorErrorsTick(benchmark::State& state) {
    RandomErrors e;
    e.gyro_arw_radprs = units::deg_rth_to_rad_rts(0.003);
    e.accel_vrw_mpsprs = units::mps_rth_to_mps_rts(0.02);
    e.gyro_bias_instability_radps = units::degph_to_radps(0.01);
    e.gyro_bias_correlation_s = 300.0;
    e.accel_bias_instability_mps2 = 1e-4;
    e.accel_bias_correlation_s = 100.0;
    Rng r(2);
    RandomSensorErrors n(e, 1e-3, r);
    Array6 x = Array6::Zero();
    for (auto _ : state) {
        n.add(x);
        benchmark::DoNotOptimize(x);
    }
    state.SetItemsProcessed(state.iterations());
}

// One run of the seed's case with its dispersion: 600 000 T1 ticks, 12 000 T steps.
void BM_MonteCarloRun(benchmark::State& state) {
    const Scenario& s = mc_scenario();
    long k = 0;
    for (auto _ : state) benchmark::DoNotOptimize(run_monte_carlo_one(s, 1, k++));
    state.SetItemsProcessed(state.iterations());
}

// The same with white gyro noise (3 normals per tick).
void BM_MonteCarloRunArw(benchmark::State& state) {
    Scenario s = mc_scenario();
    s.random.gyro_arw_radprs = units::deg_rth_to_rad_rts(0.003);
    long k = 0;
    for (auto _ : state) benchmark::DoNotOptimize(run_monte_carlo_one(s, 1, k++));
    state.SetItemsProcessed(state.iterations());
}

// A campaign of 16 runs on range(0) threads (wall time).
void BM_Campaign16(benchmark::State& state) {
    const Scenario& s = mc_scenario();
    CampaignOptions o;
    o.runs = 16;
    o.threads = static_cast<int>(state.range(0));
    for (auto _ : state) benchmark::DoNotOptimize(run_campaign(s, o));
    state.SetItemsProcessed(state.iterations() * o.runs);
}

void BM_Prediction(benchmark::State& state) {
    const Scenario& s = mc_scenario();
    for (auto _ : state) benchmark::DoNotOptimize(predict_monte_carlo(s));
}

}  // namespace

BENCHMARK(BM_RngNormal);
BENCHMARK(BM_RngUniform);
BENCHMARK(BM_RandomSensorErrorsTick);
BENCHMARK(BM_MonteCarloRun)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MonteCarloRunArw)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Campaign16)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Prediction)->Unit(benchmark::kMillisecond);
