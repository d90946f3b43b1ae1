// The per-tick code of the flight (docs/navigation.md quotes the numbers): one strapdown step
// at T1, the compensation of one tick's counts, one RK4 tick of the truth, one tick of the error
// budget, and a whole 60 s flight at 1 kHz (alignment excluded).
#include <benchmark/benchmark.h>

#include <cmath>

#include "sinsalign/core/units.hpp"
#include "sinsalign/sim/flight.hpp"

using namespace sinsalign;

namespace {

Scenario bench_scenario() {
    Scenario s;
    s.latitude_rad = units::deg_to_rad(45.0);
    s.azimuth_rad = units::deg_to_rad(45.0);
    s.alpha0_rad = Vec3(units::arcmin_to_rad(360.0), units::arcmin_to_rad(540.0),
                        units::arcmin_to_rad(2820.0));
    s.accel.bias = Vec3::Constant(1e-3);
    s.accel.scale_error = Vec3::Constant(2e-4);
    s.pulses.accel_mps = 1e-3;
    s.gyro.bias = Vec3::Constant(units::degph_to_radps(0.134));
    s.gyro.scale_error = Vec3::Constant(2e-4);
    s.pulses.gyro_rad = units::arcsec_to_rad(0.1);
    s.flight.present = true;
    s.flight.thrust_mps2 = 30.0;
    s.flight.pitch_rate_radps = units::deg_to_rad(0.5);
    s.flight.duration_s = 60.0;
    return s;
}

void BM_StrapdownStep(benchmark::State& state, StrapdownOptions options) {
    const Site site = bench_scenario().site();
    const GravityModel g(site);
    NavState x0;
    x0.q_i_1 = body_turn(bench_scenario().alpha0_rad);
    x0.v_i = site.velocity_0;
    Strapdown nav(g, x0, 1e-3, options);
    // Increments that change every tick, as real ones do.
    Vec3 dth(1e-7, -2e-7, 8.7e-6), dv(1e-4, 0.03, -2e-4);
    double wobble = 1e-9;
    for (auto _ : state) {
        dth.x() += wobble;
        dv.z() -= wobble;
        wobble = -wobble;
        nav.step(dth, dv);
        benchmark::DoNotOptimize(nav.state());
    }
    state.SetItemsProcessed(state.iterations());
}

void BM_StrapdownStep_Corrected(benchmark::State& s) {
    BM_StrapdownStep(s, StrapdownOptions{true, true});
}
void BM_StrapdownStep_NoCorrections(benchmark::State& s) {
    BM_StrapdownStep(s, StrapdownOptions{false, false});
}

void BM_CompensateAndStep(benchmark::State& state) {
    const Scenario sc = bench_scenario();
    const Site site = sc.site();
    const GravityModel g(site);
    NavState x0;
    x0.q_i_1 = body_turn(sc.alpha0_rad);
    x0.v_i = site.velocity_0;
    Strapdown nav(g, x0, 1e-3);
    const FlightTruth truth(g, sc.flight, x0.q_i_1, x0.v_i, 1e-3);
    SensorSimulator sensors = make_flight_sensors(sc, truth);
    ReadingCompensator comp(sensors.nominal_weights(), Vec3::Constant(1e-7), 1e-3);
    Vec3 dth, dv;
    for (auto _ : state) {
        comp.increments(sensors.next(), dth, dv);
        nav.step(dth, dv);
        benchmark::DoNotOptimize(nav.state());
    }
    state.SetItemsProcessed(state.iterations());
}

void BM_FlightTruthStep(benchmark::State& state) {
    const Scenario sc = bench_scenario();
    const Site site = sc.site();
    const GravityModel g(site);
    FlightTruth truth(g, sc.flight, body_turn(sc.alpha0_rad), site.velocity_0, 1e-3);
    for (auto _ : state) {
        truth.step();
        benchmark::DoNotOptimize(truth.state());
    }
    state.SetItemsProcessed(state.iterations());
}

void BM_ErrorBudgetStep(benchmark::State& state) {
    const Scenario sc = bench_scenario();
    const Site site = sc.site();
    const GravityModel g(site);
    const FlightTruth truth(g, sc.flight, body_turn(sc.alpha0_rad), site.velocity_0, 1e-3);
    std::array<ErrorSource, kBudgetTerms> src{};
    src[kAttitudeTerm].psi0_rad = Vec3(1e-4, -1e-2, 1e-5);
    src[kAccelBiasTerm].df_1 = Vec3::Constant(1e-3);
    src[kGyroDriftTerm].dw_1 = Vec3::Constant(1e-7);
    ErrorBudget budget(g, truth, src, 1e-3);
    const Vec3 p(100.0, 200.0, 50.0);
    for (auto _ : state) {
        budget.step(p);
        benchmark::DoNotOptimize(budget.term(0));
    }
    state.SetItemsProcessed(state.iterations());
}

void BM_WholeFlight60s(benchmark::State& state) {
    const Scenario sc = bench_scenario();
    AlignmentRun run;
    run.truth.q_0_1 = body_turn(sc.alpha0_rad);
    run.filter.q_0_1 = body_turn(sc.alpha0_rad + Vec3(1e-4, -1.1e-2, 1e-6));
    run.filter.eps1_radps = Vec3::Constant(1e-7);
    for (auto _ : state) benchmark::DoNotOptimize(simulate_flight(sc, run));
}

}  // namespace

BENCHMARK(BM_StrapdownStep_Corrected);
BENCHMARK(BM_StrapdownStep_NoCorrections);
BENCHMARK(BM_CompensateAndStep);
BENCHMARK(BM_FlightTruthStep);
BENCHMARK(BM_ErrorBudgetStep);
BENCHMARK(BM_WholeFlight60s)->Unit(benchmark::kMillisecond);
