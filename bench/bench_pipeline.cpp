// Issue 23: the whole seed run and its variants, one fixture per operation, reported in ns per
// T1 tick (CPU time): (a) the seed's `align`, (c) `compare`, (d) the seed's case with harmonic +
// wind sway and a lever arm (and the sway motion alone), (e) `--method kalman`, the compensated
// chain. The callgrind figures of docs/architecture.md ("Cost") are of the same cases.
#include <benchmark/benchmark.h>

#include <string>

#include "io/scenario_toml.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/estimator/methods/registry.hpp"
#include "sinsalign/sim/simulation.hpp"
#include "sinsalign/sim/sway.hpp"

using namespace sinsalign;

namespace {

Scenario seed() {
    return io::load_scenario(std::string(SINSALIGN_SOURCE_DIR) + "/scenarios/seed.toml");
}

/// The sway of target (d): 60″ at 2 Hz, phases (0, 90°, 216°), r = (0.5, 3, 0.5) m, wind 30″
/// RMS at 0.3 Hz, ζ = 0.05.
SwayParams sway_d(bool wind_and_lever) {
    SwayParams p;
    p.amplitude_rad = Vec3::Constant(units::arcsec_to_rad(60.0));
    p.frequency_hz = 2.0;
    p.phase_rad = Vec3(0.0, units::deg_to_rad(90.0), units::deg_to_rad(216.0));
    if (wind_and_lever) {
        p.lever_arm_m = Vec3(0.5, 3.0, 0.5);
        p.random_rms_rad = Vec3::Constant(units::arcsec_to_rad(30.0));
        p.random_frequency_hz = 0.3;
        p.random_damping = 0.05;
    }
    return p;
}

void per_tick(benchmark::State& state, const Scenario& s) {
    const double ticks = static_cast<double>(s.timing.ticks_t1());
    state.counters["ns_per_tick"] =
        benchmark::Counter(static_cast<double>(state.iterations()) * ticks * 1e-9,
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void run_align(benchmark::State& state, const Scenario& s, const std::string& method) {
    RunOptions o;
    o.method = method;
    for (auto _ : state) benchmark::DoNotOptimize(simulate_alignment(s, o));
    per_tick(state, s);
}

void BM_SeedAlign(benchmark::State& state) { run_align(state, seed(), "luenberger"); }

void BM_SeedAlignKalman(benchmark::State& state) { run_align(state, seed(), "kalman"); }

void BM_SeedAlignI0(benchmark::State& state) { run_align(state, seed(), "i0"); }

void BM_SeedCompare(benchmark::State& state) {
    const Scenario s = seed();
    for (auto _ : state) benchmark::DoNotOptimize(compare_methods(s, method_names()));
    per_tick(state, s);
}

void BM_SeedSwayHarmonic(benchmark::State& state) {
    Scenario s = seed();
    s.sway = sway_d(false);
    run_align(state, s, "luenberger");
}

void BM_SeedSwayWindLever(benchmark::State& state) {
    Scenario s = seed();
    s.sway = sway_d(true);
    run_align(state, s, "luenberger");
}

void BM_SeedSwayCompensated(benchmark::State& state) {
    Scenario s = seed();
    s.sway = sway_d(true);
    s.compensate_sway = true;
    run_align(state, s, "luenberger");
}

// The motion model alone, one T1 tick.
void BM_SwayMotionTick(benchmark::State& state) {
    const Scenario s = seed();
    SwayMotion m(sway_d(state.range(0) != 0), s.site(), body_turn(s.alpha0_rad),
                 s.timing.sample_period_s, 7);
    for (auto _ : state) benchmark::DoNotOptimize(m.next());
    state.SetItemsProcessed(state.iterations());
}

}  // namespace

BENCHMARK(BM_SeedAlign)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SeedAlignKalman)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SeedAlignI0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SeedCompare)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SeedSwayHarmonic)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SeedSwayWindLever)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SeedSwayCompensated)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SwayMotionTick)->Arg(0)->Arg(1);
