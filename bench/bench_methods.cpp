// One step of the alignment methods of issue 11: a Kalman step (two 4×4 covariance updates and
// six state updates), a Kalman estimate() (the analytic solution and its Jacobian), an i0 T1
// increment.
#include <benchmark/benchmark.h>

#include "sinsalign/core/units.hpp"
#include "sinsalign/estimator/analytic.hpp"
#include "sinsalign/estimator/methods/i0.hpp"
#include "sinsalign/estimator/methods/i0kf.hpp"
#include "sinsalign/estimator/methods/kalman.hpp"
#include "sinsalign/sim/sensor.hpp"

using namespace sinsalign;
using namespace sinsalign::units;

namespace {

Scenario bench_scenario() {
    Scenario s;
    s.latitude_rad = deg_to_rad(45.0);
    s.azimuth_rad = deg_to_rad(45.0);
    s.alpha0_rad = Vec3(arcmin_to_rad(360), arcmin_to_rad(540), arcmin_to_rad(2820));
    return s;
}

RateSample sample_of(const StaticTruth& t) {
    RateSample r;
    r.rate_raw.head<3>() = t.omega_1c.array();
    r.rate_raw.tail<3>() = t.a_1c.array();
    r.rate = r.rate_raw;
    return r;
}

/// A Kalman alignment on the bench's case, started from its analytic solution; `r` becomes the
/// case's true rates.
KalmanAlignment started_kalman(RateSample& r) {
    const Scenario s = bench_scenario();
    const Site site = s.site();
    const StaticTruth t = static_truth(s);
    KalmanAlignment k(site, KalmanDesign{}, s.pulses, 0.05);
    k.start(analytic_alignment(site, t.a_1c, t.omega_1c));
    r = sample_of(t);
    return k;
}

/// One T1 = 1 ms increment of the static case's true readings.
Array6 static_increment(const StaticTruth& t) {
    Array6 d;
    d.head<3>() = t.omega_1c.array() * 0.001;
    d.tail<3>() = t.a_1c.array() * 0.001;
    return d;
}

/// The bench's case with fine pulses (0.1″, 1 mm/s) and an i0kf alignment on it after `ticks`
/// of its increments `d`.
struct I0KfFed {
    Array6 d;
    I0KfAlignment m;
};
I0KfFed fed_i0kf(int ticks) {
    Scenario s = bench_scenario();
    s.pulses.gyro_rad = arcsec_to_rad(0.1);
    s.pulses.accel_mps = 1e-3;
    I0KfFed f{static_increment(static_truth(s)), I0KfAlignment(s.config(), s.site())};
    for (int i = 0; i < ticks; ++i) f.m.increment(f.d);
    return f;
}

}  // namespace

static void BM_KalmanStep(benchmark::State& state) {
    RateSample r;
    KalmanAlignment k = started_kalman(r);
    for (auto _ : state) {
        ++r.step;
        r.rate_raw[4] += 1e-9;  // a changing input
        k.step(r);
        benchmark::DoNotOptimize(k);
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_KalmanStep);

static void BM_KalmanEstimate(benchmark::State& state) {
    RateSample r;
    KalmanAlignment k = started_kalman(r);
    for (int i = 0; i < 1000; ++i) k.step(r);
    for (auto _ : state) benchmark::DoNotOptimize(k.estimate());
}
BENCHMARK(BM_KalmanEstimate);

static void BM_I0Increment(benchmark::State& state) {
    const Scenario s = bench_scenario();
    const StaticTruth t = static_truth(s);
    I0Alignment m(s.site(), 0.001);
    const Array6 d = static_increment(t);
    for (auto _ : state) {
        m.increment(d);
        benchmark::DoNotOptimize(m);
    }
}
BENCHMARK(BM_I0Increment);

// i0kf: one T1 increment, averaged over whole T steps (the strapdown and sums at every tick, the
// two-stage filter and the vertical bank every 50th): the per-tick cost of the alignment part.
static void BM_I0KfIncrement(benchmark::State& state) {
    I0KfFed f = fed_i0kf(70000);  // past the vertical channel's start (60 s)
    for (auto _ : state) {
        f.m.increment(f.d);
        benchmark::DoNotOptimize(f.m);
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_I0KfIncrement);

// i0kf's estimate() at the end of a record: the Gauss–Newton solves of the bank.
static void BM_I0KfEstimate(benchmark::State& state) {
    const I0KfFed f = fed_i0kf(120000);
    for (auto _ : state) benchmark::DoNotOptimize(f.m.estimate());
}
BENCHMARK(BM_I0KfEstimate);
