// Test-only: runs one AlignmentMethod end to end on a simulated scenario, the way the pipeline
// does (Aligner in src/estimator/pipeline.cpp): SensorSimulator -> counts × nominal weights ->
// Prefilter (6)-(10); the coarse solution is the analytic solution of the mean of (8) over
// [coarse_from_s, start_s), exactly as Aligner::start_observers computes it; then start() and a
// step() every T (from the start step on), the 1 kHz increments from the first tick when the
// method wants them.
#pragma once

#include <cmath>
#include <functional>

#include "sinsalign/estimator/analytic.hpp"
#include "sinsalign/estimator/filters.hpp"
#include "sinsalign/estimator/method.hpp"
#include "sinsalign/estimator/prefilter.hpp"
#include "sinsalign/sim/random.hpp"
#include "sinsalign/sim/sensor.hpp"
#include "sinsalign/sim/sensor_sim.hpp"

namespace sinsalign::testing {

struct MethodRun {
    StaticTruth truth;
    AnalyticSolution analytic;  ///< the analytic limit: (14)-(27) of the true constant readings
    AnalyticSolution coarse;
    MethodEstimate estimate;
};

inline long harness_step_at(double t_s, double step_s) {
    return std::lround(std::ceil(t_s / step_s - 1e-9));
}

/// on_step (optional) is called after every step() with (the sample, the method).
inline MethodRun run_method(
    const Scenario& s, AlignmentMethod& m, const Rng* noise = nullptr,
    const std::function<void(const RateSample&, const AlignmentMethod&)>& on_step = {},
    const AnalyticSolution* coarse_override = nullptr) {
    MethodRun run;
    const Site site = s.site();
    run.truth = static_truth(site, s.alpha0_rad, s.accel, s.gyro);
    run.analytic = analytic_alignment(site, run.truth.a_1c, run.truth.omega_1c);
    SensorSimulator sim(s, s, run.truth);
    if (noise != nullptr) sim.add_random_errors(s.random, *noise);
    const ResolvedTimeLine tl = resolve_time_line(s.observer, s.timing);
    const SeedFilters filters =
        design_seed_filters(s.filters, s.timing.sample_period_s, s.timing.step_period_s);
    Prefilter pre(filters, s.timing, tl.filter_start_s);
    const Array6 w = sim.nominal_weights();
    const long coarse_from = harness_step_at(tl.coarse_from_s, s.timing.step_period_s);
    const long start = harness_step_at(tl.start_s, s.timing.step_period_s);
    RunningMean<6> coarse_mean;
    bool started = false;
    Array6 prev = Array6::Zero();
    const long ticks = s.timing.ticks_t1();
    for (long i = 0; i < ticks; ++i) {
        const PulseCounts& c = sim.next();
        Array6 cum;
        for (int k = 0; k < 6; ++k) cum[k] = static_cast<double>(c[static_cast<size_t>(k)]) * w[k];
        if (m.wants_increments()) {
            m.increment(cum - prev);
            prev = cum;
        }
        if (!pre.tick(cum)) continue;
        const long n = pre.steps();
        if (!started) {
            if (n > coarse_from) coarse_mean.add(pre.rate_raw());
            if (n >= start) {
                const Array6& mr = coarse_mean.mean();
                run.coarse =
                    coarse_override != nullptr
                        ? *coarse_override
                        : analytic_alignment(site, mr.tail<3>().matrix(), mr.head<3>().matrix());
                m.start(run.coarse);
                started = true;
            }
        }
        if (started) {
            RateSample r;
            r.step = n;
            r.t_s = static_cast<double>(n) * s.timing.step_period_s;
            r.dt_s = s.timing.step_period_s;
            r.rate = pre.rate();
            r.rate_raw = pre.rate_raw();
            m.step(r);
            if (on_step) on_step(r, m);
        }
    }
    run.estimate = m.estimate();
    return run;
}

}  // namespace sinsalign::testing
