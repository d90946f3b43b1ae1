// The inertial-frame coarse alignment (issue 11): exact on an error-free base, the analytic
// limit's first-order errors with sensor errors, immune to the mean velocity of a sway, and a
// coarse start the Kalman alignment reaches the analytic limit from.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "envelope.hpp"
#include "io/scenario_toml.hpp"
#include "method_harness.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/estimator/methods/i0.hpp"
#include "sinsalign/estimator/methods/kalman.hpp"
#include "test_helpers.hpp"

using namespace sinsalign;
using namespace sinsalign::units;
using sinsalign::testing::MethodRun;
using sinsalign::testing::run_method;

namespace {

Scenario seed_file() {
    return io::load_scenario(std::string(SINSALIGN_SOURCE_DIR) + "/scenarios/seed.toml");
}

MethodRun run_i0(const Scenario& s) {
    I0Alignment m(s.site(), s.timing.sample_period_s);
    return run_method(s, m);
}

Vec3 minus_analytic_arcmin(const MethodRun& r) {
    Vec3 d = r.estimate.alpha_rad - r.analytic.beta_rad;
    d.y() = wrap_pi(d.y());
    return d / kRadPerArcmin;
}

}  // namespace

TEST(I0, GravityIntegralIsTheIntegralOfTheRotatingSpecificForce) {
    const Site site = seed_file().site();
    I0Alignment m(site, 0.001);
    // d/dt V_i0 = f_i0(t): |f| = g, the component along the Earth axis is g sin(φ+μ), and at
    // t = 0 it is the vertical of frame 3
    const double h = 1e-3;
    for (double t : {0.0, 100.0, 600.0}) {
        const Vec3 f = (m.gravity_integral_i0(t + h) - m.gravity_integral_i0(t - h)) / (2 * h);
        EXPECT_NEAR(f.norm(), site.g_mps2, 1e-9);
        EXPECT_NEAR(f.dot(site.omega_3.normalized()),
                    site.g_mps2 * std::sin(std::atan2(site.omega_up(), site.omega_north())), 1e-9);
        if (t == 0.0) {
            EXPECT_EIGEN_NEAR(f, Vec3(0, site.g_mps2, 0), 1e-9);
        }
        // turned about the Earth axis by Ωt
        const Quat q = from_rotation_vector(site.omega_3 * t);
        EXPECT_EIGEN_NEAR(f, q * Vec3(0, site.g_mps2, 0), 1e-9);
    }
}

TEST(I0, ErrorFreeBaseGivesTheTruth) {
    Rng rng(5);
    for (int k = 0; k < 4; ++k) {
        Scenario s = sinsalign::testing::envelope_scenario(rng);
        sinsalign::testing::remove_sensor_errors(s);
        s.pulses.accel_mps = 1e-4;
        s.pulses.gyro_rad = arcsec_to_rad(0.05);
        const MethodRun r = run_i0(s);
        Vec3 d = r.estimate.alpha_rad - s.alpha0_rad;
        d.y() = wrap_pi(d.y());
        EXPECT_EIGEN_NEAR(d / kRadPerArcmin, Vec3::Zero(), 0.02) << "case " << k;
        EXPECT_NEAR(r.estimate.delta_ay0_mps2, 0.0, 2e-5);
        EXPECT_EQ(r.estimate.eps3_radps, Eigen::Vector2d::Zero());
    }
}

TEST(I0, SeedCaseNearTheAnalyticLimitWhateverTheSwayPhase) {
    // The analytic limit's errors are first order in the sensor errors: horizontal bias → tilt,
    // east drift → azimuth (40′ here). i0 sees them the same way; what it does not model, the
    // north and vertical drifts (0.18 °/h), turn its body-inertial frame by ε t over the record.
    Scenario s = seed_file();
    Vec3 first;
    for (double phase_deg : {0.0, 90.0, 45.0}) {
        s.disturbance_phase_rad = Vec3::Constant(deg_to_rad(phase_deg));
        const MethodRun r = run_i0(s);
        const Vec3 d = minus_analytic_arcmin(r);
        std::printf("i0 seed, phase %.0f deg: minus analytic (%.4f, %.4f, %.4f)'\n", phase_deg,
                    d.x(), d.y(), d.z());
        EXPECT_LT(std::abs(d.x()), 1.0);
        EXPECT_LT(std::abs(d.y()), 3.0);
        EXPECT_LT(std::abs(d.z()), 1.0);
        if (phase_deg == 0.0) first = d;
        // the mean velocity of the sway, A cos Φ/ω = 1.87 m/s on each axis, moves a two-time
        // double-vector solution by ~200′ (METHODS-NOTES); the centered fit by < 0.2′
        EXPECT_EIGEN_NEAR(d, first, 0.2);
    }
}

TEST(I0, EnvelopeSampleWithinACoarseMethodsReach) {
    // over the envelope: within 4′ of level and 10′ of azimuth of the analytic limit: the
    // unmodelled drifts (up to 0.67·√3 °/h) turn ib0 by ε t, and the fit, centered on the
    // record, leaves about ε T/2 (up to 5.8′) at its end; α_x is about a tilted axis (1/cos α_z)
    Rng rng(99);
    Vec3 worst = Vec3::Zero();
    for (int k = 0; k < 12; ++k) {
        Scenario s = sinsalign::testing::envelope_scenario(rng, 0.25, k % 2 ? 4.0 : 500.0);
        const MethodRun r = run_i0(s);
        const Vec3 d = minus_analytic_arcmin(r).cwiseAbs();
        worst = worst.cwiseMax(d);
        EXPECT_LT(d.x(), 4.0) << "case " << k;
        EXPECT_LT(d.y(), 10.0) << "case " << k;
        EXPECT_LT(d.z(), 4.0) << "case " << k;
    }
    std::printf("i0 envelope worst minus analytic: (%.3f, %.3f, %.3f)'\n", worst.x(), worst.y(),
                worst.z());
}

TEST(I0, KalmanStartedFromTheI0SolutionReachesTheAnalyticLimit) {
    // the pipeline's alternative coarse start: i0 over [0, 60 s), then the Kalman filter from it
    const Scenario s = seed_file();
    Scenario first = s;
    first.timing.duration_s = resolve_time_line(s.observer, s.timing).start_s;
    I0Alignment i0(s.site(), s.timing.sample_period_s);
    run_method(first, i0);
    const AnalyticSolution coarse = i0_coarse_solution(i0);
    EXPECT_NEAR(i0.time_s(), resolve_time_line(s.observer, s.timing).start_s, 1e-9);
    KalmanDesign d;
    KalmanAlignment k(s.site(), d, PulseWeights{4.8481368110953599e-7, 1e-3},
                      s.timing.step_period_s);
    const MethodRun r = run_method(s, k, nullptr, {}, &coarse);
    const Vec3 da = minus_analytic_arcmin(r);
    EXPECT_LT(std::abs(da.x()), 0.02);
    EXPECT_LT(std::abs(da.y()), 0.05);
    EXPECT_LT(std::abs(da.z()), 0.02);
    EXPECT_LT(std::abs(r.estimate.delta_ay0_mps2 - r.analytic.delta_ay0_mps2), 1e-5);
    const Vec3 dc =
        minus_analytic_arcmin(MethodRun{r.truth, r.analytic, coarse, {coarse.beta_rad}});
    std::printf("i0 coarse at 60 s minus analytic: (%.3f, %.3f, %.3f)'\n", dc.x(), dc.y(), dc.z());
    // at 60 s gravity has turned by only Ωt cos(φ+μ) = 0.18°: its t² term (0.9 m/s) is below
    // the 1.87 m/s sway, so the i0 azimuth is degrees off — the Kalman needs only the level
    EXPECT_LT(std::abs(dc.x()), 1.0);
    EXPECT_LT(std::abs(dc.z()), 1.0);
}

// The ib0 track at two rates (ticks summed per segment, the quaternion updated per segment) is
// the tick-by-tick composition L_k = L_{k−1} ∘ exp(φ_k), V_k = V_{k−1} + L_{k−1} Δv'_k to well
// below the fits' noise under a coning sway (60″ at 2 Hz, 90° apart on two axes, plus 0.5°/s
// about the third), at every tick and not only at the segments' ends; its segment sums are the
// sums of the values at the ticks.
TEST(I0, TwoRateIb0TrackIsTheTickByTickComposition) {
    const double t1 = 1e-3, a = 60.0 / 206264.806, w = 2.0 * M_PI * 2.0, g = 9.80665;
    Ib0Track track;
    Quat q_ref = Quat::Identity();
    Vec3 v_ref = Vec3::Zero(), th_prev = Vec3::Zero(), dv_prev = Vec3::Zero();
    Vec3 sum_v = Vec3::Zero();
    Eigen::Vector4d sum_q = Eigen::Vector4d::Zero();
    double worst_turn = 0.0, worst_v = 0.0, worst_sum_v = 0.0, worst_sum_q = 0.0;
    for (int k = 1; k <= 20000; ++k) {
        const double t0 = (k - 1) * t1, t = k * t1;
        const Vec3 th(a * (std::sin(w * t) - std::sin(w * t0)),
                      a * (std::cos(w * t0) - std::cos(w * t)), 0.5 * M_PI / 180.0 * t1);
        const Vec3 dv(0.3 * g * t1 * std::cos(w * t), g * t1, 0.1 * g * t1);
        const StrapdownIncrement inc = strapdown_increment(th, dv, th_prev, dv_prev);
        v_ref += q_ref * inc.dv_mps;
        q_ref = (q_ref * from_rotation_vector(inc.phi_rad)).normalized();
        th_prev = th;
        dv_prev = dv;
        const long flushes = track.flushes;
        track.advance(th, dv);
        sum_v += track.velocity();
        sum_q += track.attitude().coeffs();
        worst_turn = std::max(worst_turn, turn_angle_between(q_ref, track.attitude()));
        worst_v = std::max(worst_v, (v_ref - track.velocity()).norm());
        if (track.flushes != flushes) {
            worst_sum_v =
                std::max(worst_sum_v, (sum_v - track.last_sum.v).norm() / Ib0Track::kFlushEvery);
            const Quat mean(Eigen::Vector4d(sum_q / Ib0Track::kFlushEvery));
            const Quat mean_track(Eigen::Vector4d(track.last_sum.q / Ib0Track::kFlushEvery));
            worst_sum_q = std::max(worst_sum_q,
                                   turn_angle_between(mean.normalized(), mean_track.normalized()));
            sum_v.setZero();
            sum_q.setZero();
        }
    }
    EXPECT_LT(worst_turn, 1e-10);   // rad
    EXPECT_LT(worst_v, 5e-7);       // m/s over 20 s
    EXPECT_LT(worst_sum_v, 1e-6);   // m/s, the segment means of V
    EXPECT_LT(worst_sum_q, 1e-10);  // rad, the segment means of L
    std::printf("two-rate ib0 track: turn %.2e rad, V %.2e m/s, means %.2e m/s %.2e rad\n",
                worst_turn, worst_v, worst_sum_v, worst_sum_q);
}
