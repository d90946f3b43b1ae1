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
