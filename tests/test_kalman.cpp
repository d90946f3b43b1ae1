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
#include "sinsalign/information_bound.hpp"
#include "sinsalign/methods/kalman.hpp"
#include "sinsalign/random.hpp"
#include "sinsalign/units.hpp"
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

/// The design an integrator would build from a scenario: its random-error keys and pulse weights.
KalmanDesign design_for(const Scenario& s) {
    KalmanDesign d;
    d.gyro_arw_radprs = s.random.gyro_arw_radprs;
    d.accel_vrw_mpsprs = s.random.accel_vrw_mpsprs;
    d.gyro_bias_instability_radps = s.random.gyro_bias_instability_radps;
    d.gyro_bias_correlation_s = s.random.gyro_bias_correlation_s;
    d.accel_bias_instability_mps2 = s.random.accel_bias_instability_mps2;
    d.accel_bias_correlation_s = s.random.accel_bias_correlation_s;
    d.gyro_quantum_rad = s.gyro.quantum;
    d.accel_quantum_mps = s.accel.quantum;
    return d;
}

MethodRun run_kalman(const Scenario& s, NoiseSource* noise = nullptr) {
    KalmanAlignment k(s.site(), design_for(s), s.timing.t_s);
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
Scenario envelope_case(std::mt19937_64& rng, int k) {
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
    std::mt19937_64 rng(20261214);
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
        RandomSensorErrors noise(s.random, s.timing.t1_s, rng);
        const MethodRun r = run_kalman(s, &noise);
        Estimate6 e;
        e << r.estimate.alpha_rad.x() - r.analytic.beta_rad.x(),
            wrap_pi(r.estimate.alpha_rad.y() - r.analytic.beta_rad.y()),
            r.estimate.alpha_rad.z() - r.analytic.beta_rad.z(),
            r.estimate.eps3_radps.x() - r.analytic.eps3_radps.x(),
            r.estimate.eps3_radps.y() - r.analytic.eps3_radps.y(),
            r.estimate.delta_ay0_mps2 - r.analytic.delta_ay0_mps2;
        // NEES in the normalised (correlation) form, which is well conditioned
        const Estimate6 sd = r.estimate.covariance.diagonal().cwiseSqrt();
        const Matrix6 corr = sd.cwiseInverse().asDiagonal() * r.estimate.covariance *
                             sd.cwiseInverse().asDiagonal();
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
    const double record = s.timing.duration_s - s.observer.start_s;
    const InformationBound b540 =
        information_bound(site, s.alpha0_rad, s.random.gyro_arw_radprs, s.random.accel_vrw_mpsprs,
                          record);
    const InformationBound b590 = information_bound(site, s.random.gyro_arw_radprs,
                                                    s.random.accel_vrw_mpsprs, 590.0);
    const double sd_az = rad_to_arcmin(sample_std(c.err, 1));
    double rep_az = 0;
    for (const auto& p : c.cov) rep_az += p(1, 1);
    rep_az = rad_to_arcmin(std::sqrt(rep_az / runs));
    std::printf("azimuth sigma: sample %.3f', reported %.3f', bound(540 s) %.3f', bound(590 s) %.3f'\n",
                sd_az, rep_az, rad_to_arcmin(b540.azimuth_rad), rad_to_arcmin(b590.azimuth_rad));
    EXPECT_NEAR(rad_to_arcmin(b590.azimuth_rad), 8.0, 0.05);  // METHODS-NOTES' figure
    EXPECT_LE(sd_az, 9.2);                                   // within 15 % of the 590 s bound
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
