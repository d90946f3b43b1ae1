// Speed of the alignment: the 1 kHz sensor-and-filter tick, one observer step at T, and the whole
// ten-minute run of the seed's case (simulation included).
#include <benchmark/benchmark.h>

#include "io/scenario_toml.hpp"
#include "sinsalign/estimator/observers.hpp"
#include "sinsalign/sim/simulation.hpp"

using namespace sinsalign;

namespace {
Scenario seed() {
    return io::load_scenario(std::string(SINSALIGN_SOURCE_DIR) + "/scenarios/seed.toml");
}
}  // namespace

static void BM_SensorAndFilterTick(benchmark::State& state) {
    const Scenario s = seed();
    const StaticTruth truth = static_truth(s);
    SensorSimulator sim(s, s, truth);
    const SeedFilters f =
        design_seed_filters(s.filters, s.timing.sample_period_s, s.timing.step_period_s);
    Prefilter pre(f, s.timing, resolve_time_line(s.observer, s.timing).filter_start_s);
    const Array6& w = sim.nominal_weights();
    for (auto _ : state) {
        const PulseCounts& c = sim.next();
        Array6 cum;
        for (int i = 0; i < 6; ++i) cum[i] = static_cast<double>(c[static_cast<size_t>(i)]) * w[i];
        benchmark::DoNotOptimize(pre.tick(cum));
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SensorAndFilterTick);

static void BM_ObserverStep(benchmark::State& state) {
    const Scenario s = seed();
    const Site site = s.site();
    const StaticTruth t = static_truth(s);
    const ObserverGains k = design_observer_gains(s.observer, site.g_mps2);
    LevelingObserver lv;
    lv.start(turn_z(s.alpha0_rad.z()) * turn_x(s.alpha0_rad.x()), 0.0);
    AzimuthObserver az;
    az.start(turn_y(s.alpha0_rad.y()), Eigen::Vector2d::Zero());
    for (auto _ : state) {
        lv.step(site, t.a_1c, k, s.timing.step_period_s);
        az.step(site, t.omega_1c, lv.p(), k, s.timing.step_period_s);
        benchmark::DoNotOptimize(az.lambda());
    }
}
BENCHMARK(BM_ObserverStep);

static void BM_WholeAlignmentSeedCase(benchmark::State& state) {
    const Scenario s = seed();
    for (auto _ : state) {
        AlignmentRun r = simulate_alignment(s);
        benchmark::DoNotOptimize(r.filter.alpha_rad);
    }
    state.counters["ns_per_tick"] = benchmark::Counter(
        static_cast<double>(s.timing.ticks_t1()) * static_cast<double>(state.iterations()),
        benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["runs_per_s"] =
        benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_WholeAlignmentSeedCase)->Unit(benchmark::kMillisecond);
