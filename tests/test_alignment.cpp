// The whole time-domain alignment (issue 4): the observers reach the analytic limit on the
// seed's case and over a seeded sample of the envelope.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "envelope.hpp"
#include "io/scenario_toml.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/sim/simulation.hpp"
#include "test_helpers.hpp"

using namespace sinsalign;
using namespace sinsalign::units;

namespace {

struct Diff {
    double level_arcmin, azimuth_arcmin, drift_degph, vertical_mps2;
};

Diff filter_minus_analytic(const AlignmentRun& r) {
    const Vec3 da = (r.filter.alpha_rad - r.analytic.beta_rad) / kRadPerArcmin;
    const Vec3 de = (r.filter.eps3_radps - r.analytic.eps3_radps) / kRadpsPerDegph;
    return {std::max(std::abs(da.x()), std::abs(da.z())), std::abs(da.y()),
            std::max(std::abs(de.x()), std::abs(de.y())),
            std::abs(r.filter.delta_ay0_mps2 - r.analytic.delta_ay0_mps2)};
}

}  // namespace

TEST(Alignment, SeedCaseReachesTheAnalyticLimit) {
    const Scenario s =
        io::load_scenario(std::string(SINSALIGN_SOURCE_DIR) + "/scenarios/seed.toml");
    const AlignmentRun r = simulate_alignment(s);
    const Diff d = filter_minus_analytic(r);
    EXPECT_LT(d.level_arcmin, 0.02);
    EXPECT_LT(d.azimuth_arcmin, 0.05);
    EXPECT_LT(d.drift_degph, 0.001);
    EXPECT_LT(d.vertical_mps2, 1e-5);
    // and the seed's table digits for the filter rows: α̂ = (359.4, 579.9, 2820), ε̂_3^Σ = (−8.39e-2,
    // 0.18)
    EXPECT_NEAR(rad_to_arcmin(r.filter.alpha_rad.x()), 359.4, 0.05);
    EXPECT_NEAR(rad_to_arcmin(r.filter.alpha_rad.y()), 579.9, 0.1);
    EXPECT_NEAR(rad_to_arcmin(r.filter.alpha_rad.z()), 2820.0, 0.05);
    EXPECT_NEAR(radps_to_degph(r.filter.eps3_radps.x()), -0.0839, 5e-5);
    EXPECT_NEAR(radps_to_degph(r.filter.eps3_radps.y()), 0.18, 5e-3);
    EXPECT_EQ(r.filter.averaged_steps, 3000);
    // body-frame drift estimate (45) is the frame-3 estimate turned back
    const Vec3 back = to_base(s.site().q_3_0, to_base(r.filter.q_0_1, r.filter.eps1_radps));
    EXPECT_EIGEN_NEAR(back, r.filter.eps3_radps, 1e-18);
}

TEST(Alignment, EnvelopeSampleReachesTheAnalyticLimit) {
    Rng rng(20261214);
    Diff worst{0, 0, 0, 0};
    const int n = 48;
    for (int k = 0; k < n; ++k) {
        // a third of the sample at the hardest, in-band low frequencies (0.25-4 Hz)
        Scenario s = k % 3 == 0 ? sinsalign::testing::envelope_scenario(rng, 0.25, 4.0)
                                : sinsalign::testing::envelope_scenario(rng);
        if (k % 2 == 0) {  // half of the sample at the full amplitudes of the seed on every axis
            s.accel.disturbance = Vec3::Constant(2.934);
            s.gyro.disturbance = Vec3::Constant(degph_to_radps(4.512));
        }
        const AlignmentRun r = simulate_alignment(s);
        const Diff d = filter_minus_analytic(r);
        EXPECT_LT(d.level_arcmin, 0.05) << "case " << k;
        EXPECT_LT(d.azimuth_arcmin, 0.2) << "case " << k;
        EXPECT_LT(d.drift_degph, 0.002) << "case " << k;
        EXPECT_LT(d.vertical_mps2, 2e-5) << "case " << k;
        worst.level_arcmin = std::max(worst.level_arcmin, d.level_arcmin);
        worst.azimuth_arcmin = std::max(worst.azimuth_arcmin, d.azimuth_arcmin);
        worst.drift_degph = std::max(worst.drift_degph, d.drift_degph);
        worst.vertical_mps2 = std::max(worst.vertical_mps2, d.vertical_mps2);
    }
    RecordProperty("worst_level_arcmin", std::to_string(worst.level_arcmin));
    RecordProperty("worst_azimuth_arcmin", std::to_string(worst.azimuth_arcmin));
    std::printf(
        "worst over %d envelope cases: level %.5f', azimuth %.5f', drift %.2e deg/h, "
        "vertical %.2e m/s^2\n",
        n, worst.level_arcmin, worst.azimuth_arcmin, worst.drift_degph, worst.vertical_mps2);
}

TEST(Alignment, ErrorFreeStationaryRunGivesTheTruth) {
    // No errors, no disturbance, fine pulses: the observers must end at α(0) (within what one
    // pulse over the window allows) and at zero drift and vertical error.
    Rng rng(5);
    for (int k = 0; k < 4; ++k) {
        Scenario s = sinsalign::testing::envelope_scenario(rng);
        sinsalign::testing::remove_sensor_errors(s);
        const AlignmentRun r = simulate_alignment(s);
        EXPECT_EIGEN_NEAR(r.analytic.beta_rad, s.alpha0_rad, 1e-9);
        EXPECT_EIGEN_NEAR(r.filter.alpha_rad / kRadPerArcmin, s.alpha0_rad / kRadPerArcmin, 0.005);
        EXPECT_NEAR(r.filter.delta_ay0_mps2, 0.0, 2e-6);
        EXPECT_NEAR(radps_to_degph(r.filter.eps3_radps.x()), 0.0, 2e-4);
        EXPECT_NEAR(radps_to_degph(r.filter.eps3_radps.y()), 0.0, 2e-4);
    }
}

TEST(Alignment, ClosedFormLevelAndAzimuthErrorsInTheTimeDomain) {
    // One horizontal accelerometer error and one east drift, nothing else: the filter's level
    // error is Δa/g and its azimuth error ε_east / (Ω cos(φ+μ)).
    Scenario s = sinsalign::testing::seed_scenario();
    sinsalign::testing::remove_sensor_errors(s);
    s.pulses.accel_mps = 1e-4;
    s.pulses.gyro_rad = arcsec_to_rad(0.05);
    s.alpha0_rad = Vec3(0.0, 0.0, deg_to_rad(45.0));
    const Site site = s.site();
    // frame 2 = frame 0 here (α_y = 0); the body is frame 2 turned by Z(45°)
    const Quat q_0_1 = body_turn(s.alpha0_rad);
    const double da = 2e-3;
    s.accel.bias = to_turned(q_0_1, Vec3(0, 0, da));  // along z0, horizontal
    const double eps = degph_to_radps(0.2);
    s.gyro.bias = to_turned(site.q_3_0 * q_0_1, Vec3(0, 0, eps));  // east
    const AlignmentRun r = simulate_alignment(s);
    const Vec3 theta_0 = rotation_vector(q_0_1 * r.filter.q_0_1.conjugate());
    EXPECT_NEAR(std::abs(theta_0.x()), da / site.g_mps2, 0.01 * da / site.g_mps2);
    const double az = std::abs(r.filter.alpha_rad.y() - s.alpha0_rad.y());
    EXPECT_NEAR(az, eps / site.omega_north(), 0.01 * eps / site.omega_north());
}

TEST(Alignment, SameInputsSameBits) {
    Rng rng(11);
    const Scenario s = sinsalign::testing::envelope_scenario(rng, 0.25, 2.0);
    const AlignmentRun a = simulate_alignment(s);
    const AlignmentRun b = simulate_alignment(s);
    EXPECT_EQ(
        0, std::memcmp(a.filter.alpha_rad.data(), b.filter.alpha_rad.data(), sizeof(double) * 3));
    EXPECT_EQ(
        0, std::memcmp(a.filter.eps3_radps.data(), b.filter.eps3_radps.data(), sizeof(double) * 3));
    EXPECT_EQ(0, std::memcmp(&a.filter.delta_ay0_mps2, &b.filter.delta_ay0_mps2, sizeof(double)));
}

TEST(Alignment, ShortRunAdaptsTheObserverTimeLine) {
    std::ifstream in(std::string(SINSALIGN_SOURCE_DIR) + "/scenarios/seed.toml");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    text.replace(text.find("duration_s = 600.0"), 18, "duration_s = 120.0");
    text.replace(text.find("average_from_s = 450.0"), 22, "average_from_s = 90.0");
    const Scenario s = io::parse_scenario(text, "short.toml");
    const ResolvedTimeLine tl = resolve_time_line(s.observer, s.timing);
    EXPECT_NEAR(tl.start_s, 36.0, 1e-12);
    EXPECT_NEAR(tl.coarse_from_s, 1.2, 1e-12);
    EXPECT_NEAR(tl.filter_start_s, 1.2, 1e-12);
    const AlignmentRun r = simulate_alignment(s);
    EXPECT_EQ(r.filter.averaged_steps, 600);
    EXPECT_TRUE(r.filter.alpha_rad.allFinite());
    // two minutes cannot reach the ten-minute accuracy, but the result is the right one
    EXPECT_NEAR(rad_to_arcmin(r.filter.alpha_rad.y() - r.analytic.beta_rad.y()), 0.0, 10.0);
}

TEST(Alignment, AzimuthNearHalfTurnIsAveragedAcrossTheWrap) {
    Scenario s = sinsalign::testing::seed_scenario();
    s.alpha0_rad.y() = deg_to_rad(179.99);
    const AlignmentRun r = simulate_alignment(s);
    double d = r.filter.alpha_rad.y() - r.analytic.beta_rad.y();
    d -= 2 * kPi * std::round(d / (2 * kPi));
    EXPECT_LT(std::abs(rad_to_arcmin(d)), 0.05);
    EXPECT_LE(std::abs(r.filter.alpha_rad.y()), kPi);
}
