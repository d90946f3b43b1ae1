// The Kalman fine alignment (issue 11): the analytic limit on the seed's case and over the
// envelope, the white-noise spread against the information bound, consistency (NEES), the
// error-free truth, closed-form error responses, determinism and short records.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>

#include "envelope.hpp"
#include "io/scenario_toml.hpp"
#include "method_harness.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/estimator/information_bound.hpp"
#include "sinsalign/estimator/methods/kalman.hpp"
#include "sinsalign/sim/random.hpp"
#include "test_helpers.hpp"

using namespace sinsalign;
using namespace sinsalign::units;
using sinsalign::testing::MethodRun;
using sinsalign::testing::run_method;

namespace {

struct Diff {
    double level_arcmin, azimuth_arcmin, drift_degph, vertical_mps2;
};

Diff minus_analytic(const MethodRun& r) {
    const Vec3 da = (r.estimate.alpha_rad - r.analytic.beta_rad) / kRadPerArcmin;
    const double daz = wrap_pi(r.estimate.alpha_rad.y() - r.analytic.beta_rad.y()) / kRadPerArcmin;
    const Eigen::Vector2d de =
        (r.estimate.eps3_radps - r.analytic.eps3_radps.head<2>()) / kRadpsPerDegph;
    return {std::max(std::abs(da.x()), std::abs(da.z())), std::abs(daz),
            std::max(std::abs(de.x()), std::abs(de.y())),
            std::abs(r.estimate.delta_ay0_mps2 - r.analytic.delta_ay0_mps2)};
}

/// The design an integrator would build from a scenario: its random-error keys.
KalmanDesign design_for(const Scenario& s) {
    KalmanDesign d;
    d.gyro_arw_radprs = s.random.gyro_arw_radprs;
    d.accel_vrw_mpsprs = s.random.accel_vrw_mpsprs;
    d.gyro_bias_instability_radps = s.random.gyro_bias_instability_radps;
    d.gyro_bias_correlation_s = s.random.gyro_bias_correlation_s;
    d.accel_bias_instability_mps2 = s.random.accel_bias_instability_mps2;
    d.accel_bias_correlation_s = s.random.accel_bias_correlation_s;
    return d;
}

MethodRun run_kalman(const Scenario& s, const Rng* noise = nullptr) {
    KalmanAlignment k(s.site(), design_for(s), s.pulses, s.timing.step_period_s);
    return run_method(s, k, noise);
}

Scenario seed_file() {
    return io::load_scenario(std::string(SINSALIGN_SOURCE_DIR) + "/scenarios/seed.toml");
}

void print(const char* what, const Diff& d) {
    std::printf("%s: level %.5f', azimuth %.5f', drift %.2e deg/h, vertical %.2e m/s^2\n", what,
                d.level_arcmin, d.azimuth_arcmin, d.drift_degph, d.vertical_mps2);
}

Diff worst_of(const Diff& a, const Diff& b) {
    return {std::max(a.level_arcmin, b.level_arcmin), std::max(a.azimuth_arcmin, b.azimuth_arcmin),
            std::max(a.drift_degph, b.drift_degph), std::max(a.vertical_mps2, b.vertical_mps2)};
}

/// The envelope sample of test_alignment.cpp: a third at 0.25-4 Hz, half at the seed's full
/// amplitudes on every axis.
Scenario envelope_case(Rng& rng, int k) {
    Scenario s = k % 3 == 0 ? sinsalign::testing::envelope_scenario(rng, 0.25, 4.0)
                            : sinsalign::testing::envelope_scenario(rng);
    if (k % 2 == 0) {
        s.accel.disturbance = Vec3::Constant(2.934);
        s.gyro.disturbance = Vec3::Constant(degph_to_radps(4.512));
    }
    return s;
}

}  // namespace

TEST(Kalman, SeedCaseReachesTheAnalyticLimit) {
    const Scenario s = seed_file();
    const MethodRun r = run_kalman(s);
    const Diff d = minus_analytic(r);
    print("kalman seed 600 s", d);
    EXPECT_LT(d.level_arcmin, 0.02);
    EXPECT_LT(d.azimuth_arcmin, 0.05);
    EXPECT_LT(d.drift_degph, 0.001);
    EXPECT_LT(d.vertical_mps2, 1e-5);
    // the seed's table digits: α̂ = (359.4, 579.9, 2820)′, ε̂_3^Σ = (−8.39e-2, 0.18) °/h
    EXPECT_NEAR(rad_to_arcmin(r.estimate.alpha_rad.x()), 359.4, 0.05);
    EXPECT_NEAR(rad_to_arcmin(r.estimate.alpha_rad.y()), 579.9, 0.1);
    EXPECT_NEAR(rad_to_arcmin(r.estimate.alpha_rad.z()), 2820.0, 0.05);
    EXPECT_NEAR(radps_to_degph(r.estimate.eps3_radps.x()), -0.0839, 5e-5);
    EXPECT_TRUE(r.estimate.has_covariance);
}

TEST(Kalman, EnvelopeSampleReachesTheAnalyticLimit) {
    Rng rng(20261214);
    Diff worst{0, 0, 0, 0};
    const int n = 48;
    for (int k = 0; k < n; ++k) {
        const Scenario s = envelope_case(rng, k);
        const Diff d = minus_analytic(run_kalman(s));
        EXPECT_LT(d.level_arcmin, 0.05) << "case " << k << " f " << s.disturbance_frequency_hz;
        EXPECT_LT(d.azimuth_arcmin, 0.2) << "case " << k << " f " << s.disturbance_frequency_hz;
        EXPECT_LT(d.drift_degph, 0.002) << "case " << k << " f " << s.disturbance_frequency_hz;
        EXPECT_LT(d.vertical_mps2, 2e-5) << "case " << k << " f " << s.disturbance_frequency_hz;
        worst = worst_of(worst, d);
    }
    std::printf("worst over %d envelope cases (600 s): ", n);
    print("kalman", worst);
}

namespace {

/// A campaign of noisy runs of the seed's case: the errors against the analytic limit, the
/// filter's reported covariance, and the NEES of each run.
struct Campaign {
    std::vector<Estimate6> err;
    std::vector<Matrix6> cov;
    std::vector<double> nees;
};

Campaign noisy_campaign(const Scenario& s, int runs, std::uint64_t seed) {
    Campaign c;
    for (int k = 0; k < runs; ++k) {
        Rng rng(run_stream_seed(seed, static_cast<std::uint64_t>(k)));
        const MethodRun r = run_kalman(s, &rng);
        Estimate6 e;
        e << r.estimate.alpha_rad.x() - r.analytic.beta_rad.x(),
            wrap_pi(r.estimate.alpha_rad.y() - r.analytic.beta_rad.y()),
            r.estimate.alpha_rad.z() - r.analytic.beta_rad.z(),
            r.estimate.eps3_radps.x() - r.analytic.eps3_radps.x(),
            r.estimate.eps3_radps.y() - r.analytic.eps3_radps.y(),
            r.estimate.delta_ay0_mps2 - r.analytic.delta_ay0_mps2;
        // NEES in the normalised (correlation) form, which is well conditioned
        const Estimate6 sd = r.estimate.covariance.diagonal().cwiseSqrt();
        const Matrix6 corr =
            sd.cwiseInverse().asDiagonal() * r.estimate.covariance * sd.cwiseInverse().asDiagonal();
        const Estimate6 z = e.cwiseQuotient(sd);
        c.nees.push_back(z.dot(corr.ldlt().solve(z)));
        c.err.push_back(e);
        c.cov.push_back(r.estimate.covariance);
    }
    return c;
}

double sample_std(const std::vector<Estimate6>& v, int i) {
    double m = 0;
    for (const auto& e : v) m += e[i];
    m /= static_cast<double>(v.size());
    double s = 0;
    for (const auto& e : v) s += (e[i] - m) * (e[i] - m);
    return std::sqrt(s / static_cast<double>(v.size() - 1));
}

}  // namespace

TEST(Kalman, WhiteNoiseSpreadNearTheBoundAndConsistent) {
    // The seed's case (disturbance, biases, quantization) with white noise: ARW 0.01 °/√h,
    // VRW 0.1 m/s/√h. 200 runs.
    Scenario s = seed_file();
    s.random.gyro_arw_radprs = deg_rth_to_rad_rts(0.01);
    s.random.accel_vrw_mpsprs = mps_rth_to_mps_rts(0.1);
    const int runs = 200;
    const Campaign c = noisy_campaign(s, runs, 7);
    const Site site = s.site();
    // the record the filter sees: from the start (60 s) to the end (600 s)
    const double record = s.timing.duration_s - resolve_time_line(s.observer, s.timing).start_s;
    const InformationBound b540 = information_bound(site, s.alpha0_rad, s.random.gyro_arw_radprs,
                                                    s.random.accel_vrw_mpsprs, record);
    const InformationBound b590 =
        information_bound(site, s.random.gyro_arw_radprs, s.random.accel_vrw_mpsprs, 590.0);
    const double sd_az = rad_to_arcmin(sample_std(c.err, 1));
    double rep_az = 0;
    for (const auto& p : c.cov) rep_az += p(1, 1);
    rep_az = rad_to_arcmin(std::sqrt(rep_az / runs));
    std::printf(
        "azimuth sigma: sample %.3f', reported %.3f', bound(540 s) %.3f', bound(590 s) %.3f'\n",
        sd_az, rep_az, rad_to_arcmin(b540.azimuth_rad), rad_to_arcmin(b590.azimuth_rad));
    EXPECT_NEAR(rad_to_arcmin(b590.azimuth_rad), 8.0, 0.05);   // METHODS-NOTES' figure
    EXPECT_LE(sd_az, 9.2);                                     // within 15 % of the 590 s bound
    EXPECT_LE(sd_az, 1.10 * rad_to_arcmin(b540.azimuth_rad));  // and of its own record's
    // every component: the sample spread matches the reported σ — not above it by more than the
    // 95 % sampling interval of σ for 200 runs of a normal (+9.8 %), and not below it by more
    // than 15 %: the reported covariance carries the sway model's share (docs/methods.md), which
    // for the actual sinusoid is a small fixed error, not a spread — and the reported σ is
    // within 10 % of the bound of the record
    const Estimate6 bound = b540.covariance.diagonal().cwiseSqrt();
    for (int i = 0; i < 6; ++i) {
        double rep = 0;
        for (const auto& p : c.cov) rep += p(i, i);
        rep = std::sqrt(rep / runs);
        const double sd = sample_std(c.err, i);
        std::printf("  component %d: sample %.4e reported %.4e bound %.4e\n", i, sd, rep, bound[i]);
        EXPECT_LT(sd / rep, 1.098) << "component " << i;
        EXPECT_GT(sd / rep, 0.85) << "component " << i;
        EXPECT_LE(rep, 1.10 * bound[i]) << "component " << i;
        EXPECT_GE(rep, 0.999 * bound[i]) << "component " << i;  // nothing beats the bound
    }
    // NEES: the mean of 200 χ²(6) lies in [χ²_0.025(1200), χ²_0.975(1200)]/200 = [5.53, 6.49]
    double nees = 0;
    for (double v : c.nees) nees += v;
    nees /= runs;
    std::printf("mean NEES %.3f (95%% interval [5.53, 6.49] for 200 runs of 6 dof)\n", nees);
    EXPECT_GT(nees, 5.53);
    EXPECT_LT(nees, 6.49);
}

TEST(Kalman, ModelDiscretisationIsExact) {
    // the (p, c) block: p' = c + n is exact over T: Φ = [[1, T], [0, 1]], Q_pp = N² T (c
    // constant); the sway block has unit variance rate x2 preserved: P∞ = Φ P∞ Φᵀ + Q.
    const double t = 0.05, n = 3e-6;
    const KalmanTriadModel m = make_kalman_triad_model(t, n, 0.0, 2.934, 0.25, 0.5, 1e-3, 0.2);
    EXPECT_NEAR(m.phi(0, 0), 1.0, 1e-15);
    EXPECT_NEAR(m.phi(0, 1), t, 1e-15);
    EXPECT_NEAR(m.phi(1, 1), 1.0, 1e-15);
    EXPECT_NEAR(m.q(0, 0), n * n * t, 1e-12 * n * n * t);
    EXPECT_NEAR(m.q(1, 1), 0.0, 1e-30);
    Eigen::Matrix2d p = m.p0.bottomRightCorner<2, 2>();
    const Eigen::Matrix2d phi = m.phi.bottomRightCorner<2, 2>();
    const Eigen::Matrix2d next = phi * p * phi.transpose() + m.q.bottomRightCorner<2, 2>();
    EXPECT_NEAR(next(1, 1), p(1, 1), 1e-9 * p(1, 1));  // stationary σ_d² = (A/ω_lo)²/2
    EXPECT_NEAR(p(1, 1), std::pow(2.934 / (2 * kPi * 0.25), 2) / 2, 1e-12);
    EXPECT_NEAR(m.r, 1e-6 / 12, 1e-20);
}

TEST(Kalman, ErrorFreeStationaryRunGivesTheTruth) {
    Rng rng(5);
    for (int k = 0; k < 4; ++k) {
        Scenario s = sinsalign::testing::envelope_scenario(rng);
        sinsalign::testing::remove_sensor_errors(s);
        const MethodRun r = run_kalman(s);
        Vec3 d = r.estimate.alpha_rad - s.alpha0_rad;
        d.y() = wrap_pi(d.y());
        EXPECT_EIGEN_NEAR(d / kRadPerArcmin, Vec3::Zero(), 0.005);
        EXPECT_NEAR(r.estimate.delta_ay0_mps2, 0.0, 2e-6);
        EXPECT_NEAR(radps_to_degph(r.estimate.eps3_radps.x()), 0.0, 2e-4);
        EXPECT_NEAR(radps_to_degph(r.estimate.eps3_radps.y()), 0.0, 2e-4);
    }
}

TEST(Kalman, ClosedFormLevelAndAzimuthErrors) {
    // a horizontal accelerometer error alone tilts by Δa/g, an east drift alone turns the
    // azimuth by ε_E/(Ω cos(φ+μ)): the unobservable pairs (docs/methods.md)
    Scenario s = sinsalign::testing::seed_scenario();
    sinsalign::testing::remove_sensor_errors(s);
    s.pulses.accel_mps = 1e-4;
    s.pulses.gyro_rad = arcsec_to_rad(0.05);
    s.alpha0_rad = Vec3(0.0, 0.0, deg_to_rad(45.0));
    const Site site = s.site();
    const Quat q_0_1 = body_turn(s.alpha0_rad);
    const double da = 2e-3;
    s.accel.bias = to_turned(q_0_1, Vec3(0, 0, da));
    const double eps = degph_to_radps(0.2);
    s.gyro.bias = to_turned(site.q_3_0 * q_0_1, Vec3(0, 0, eps));
    const MethodRun r = run_kalman(s);
    const Vec3 theta_0 = rotation_vector(q_0_1 * body_turn(r.estimate.alpha_rad).conjugate());
    EXPECT_NEAR(std::abs(theta_0.x()), da / site.g_mps2, 0.01 * da / site.g_mps2);
    const double az = std::abs(r.estimate.alpha_rad.y() - s.alpha0_rad.y());
    EXPECT_NEAR(az, eps / site.omega_north(), 0.01 * eps / site.omega_north());
}

TEST(Kalman, SameInputsSameBitsAndCloneContinues) {
    Rng rng(11);
    const Scenario s = sinsalign::testing::envelope_scenario(rng, 0.25, 2.0);
    const MethodRun a = run_kalman(s);
    const MethodRun b = run_kalman(s);
    EXPECT_EQ(0, std::memcmp(a.estimate.alpha_rad.data(), b.estimate.alpha_rad.data(),
                             sizeof(double) * 3));
    EXPECT_EQ(0, std::memcmp(a.estimate.covariance.data(), b.estimate.covariance.data(),
                             sizeof(double) * 36));
    // a clone taken mid-run and stepped with the same samples ends on the same bits
    KalmanAlignment k(s.site(), design_for(s), s.pulses, s.timing.step_period_s);
    std::unique_ptr<AlignmentMethod> copy;
    std::vector<RateSample> later;
    later.reserve(static_cast<size_t>(s.timing.ticks_t()));
    run_method(s, k, nullptr, [&](const RateSample& r, const AlignmentMethod& m) {
        if (copy) later.push_back(r);
        if (!copy && r.t_s >= 300.0) copy = m.clone();
    });
    ASSERT_TRUE(copy);
    EXPECT_GT(later.size(), 5000u);
    for (const RateSample& r : later) copy->step(r);
    EXPECT_EQ(copy->name(), "kalman");
    EXPECT_EQ(copy->time_line(), TimeLine::last_estimate);
    EXPECT_EQ(0, std::memcmp(k.estimate().alpha_rad.data(), a.estimate.alpha_rad.data(),
                             sizeof(double) * 3));
    EXPECT_EQ(0, std::memcmp(copy->estimate().alpha_rad.data(), a.estimate.alpha_rad.data(),
                             sizeof(double) * 3));
    EXPECT_EQ(0, std::memcmp(copy->estimate().covariance.data(), a.estimate.covariance.data(),
                             sizeof(double) * 36));
}

namespace {

/// A record of `duration` seconds with the Kalman filter started at `start` (the coarse mean of
/// (8) over [2 s, start)).
Scenario with_record(Scenario s, double duration, double start) {
    s.timing.duration_s = duration;
    s.timing.average_from_s = 0.75 * duration;
    s.observer.start_s = start;
    s.observer.coarse_from_s = std::min(2.0, 0.5 * start);
    s.observer.filter_start_s = s.observer.coarse_from_s;
    return s;
}

}  // namespace

TEST(Kalman, MoonshotSeedCaseIn180Seconds) {
    // 180 s, the filter started at 10 s: the 600 s targets
    const Scenario s = with_record(seed_file(), 180.0, 10.0);
    const Diff d = minus_analytic(run_kalman(s));
    print("kalman seed 180 s (start 10 s)", d);
    EXPECT_LT(d.level_arcmin, 0.02);
    EXPECT_LT(d.azimuth_arcmin, 0.05);
    EXPECT_LT(d.drift_degph, 0.001);
    EXPECT_LT(d.vertical_mps2, 1e-5);
}

TEST(Kalman, MoonshotEnvelopeIn180Seconds) {
    Rng rng(20261214);
    Diff worst{0, 0, 0, 0};
    const int n = 24;
    for (int k = 0; k < n; ++k) {
        const Scenario s = with_record(envelope_case(rng, k), 180.0, 10.0);
        const Diff d = minus_analytic(run_kalman(s));
        EXPECT_LT(d.level_arcmin, 0.05) << "case " << k << " f " << s.disturbance_frequency_hz;
        EXPECT_LT(d.azimuth_arcmin, 0.2) << "case " << k << " f " << s.disturbance_frequency_hz;
        EXPECT_LT(d.drift_degph, 0.002) << "case " << k << " f " << s.disturbance_frequency_hz;
        EXPECT_LT(d.vertical_mps2, 2e-5) << "case " << k << " f " << s.disturbance_frequency_hz;
        worst = worst_of(worst, d);
    }
    std::printf("worst over %d envelope cases (180 s): ", n);
    print("kalman", worst);
}
