// The analytic alignment of section 3 against the seed's table (SEED-NOTES) and closed-form
// truths over the envelope of issue 2.
#include <gtest/gtest.h>

#include <random>

#include "sinsalign/core/units.hpp"
#include "sinsalign/sim/methodical_errors.hpp"
#include "test_helpers.hpp"

using namespace sinsalign;
using namespace sinsalign::units;

namespace {

struct Case {
    Site site;
    Vec3 alpha;
    TriadErrors accel, gyro;
};

Case seed_case() {
    Case c;
    c.site = make_site(EarthConstants{}, deg_to_rad(45.0), deg_to_rad(45.0));
    c.alpha = Vec3(arcmin_to_rad(360), arcmin_to_rad(540), arcmin_to_rad(2820));
    c.accel.bias = Vec3::Constant(0.001);
    c.accel.scale_error = Vec3::Constant(2e-4);
    c.gyro.bias = Vec3::Constant(degph_to_radps(0.134));
    c.gyro.scale_error = Vec3::Constant(2e-4);
    return c;
}

Vec3 arcmin(const Vec3& v) { return v / kRadPerArcmin; }
Vec3 degph(const Vec3& v) { return v / kRadpsPerDegph; }

Case random_case(std::mt19937_64& rng, bool with_errors) {
    std::uniform_real_distribution<double> lat(-70, 70), az(-180, 180), tilt(-30, 30), incl(0, 60),
        bias(-5e-3, 5e-3), drift(-0.67, 0.67), scale(-1e-3, 1e-3);
    Case c;
    c.site = make_site(EarthConstants{}, deg_to_rad(lat(rng)), deg_to_rad(az(rng)));
    c.alpha = Vec3(deg_to_rad(tilt(rng)), deg_to_rad(tilt(rng)), deg_to_rad(incl(rng)));
    if (with_errors) {
        for (int i = 0; i < 3; ++i) {
            c.accel.bias[i] = bias(rng);
            c.gyro.bias[i] = degph_to_radps(drift(rng));
            c.accel.scale_error[i] = scale(rng);
            c.gyro.scale_error[i] = scale(rng);
        }
    }
    return c;
}

}  // namespace

TEST(Earth, SeedConstants) {
    const Site s = make_site(EarthConstants{}, deg_to_rad(45.0), deg_to_rad(45.0));
    EXPECT_NEAR(s.g_mps2, 9.806248, 5e-7);
    EXPECT_NEAR(s.mu_rad, 0.00334685, 5e-9);
    EXPECT_NEAR(s.omega_3.norm(), 7.292e-5, 1e-18);
    EXPECT_NEAR(s.omega_north(), 7.292e-5 * std::cos(M_PI / 4 + s.mu_rad), 1e-18);
    // the nominal velocity and the centripetal term are consistent: a^ц = Ω × V^H
    EXPECT_EIGEN_NEAR(s.centripetal_0, s.omega_0.cross(s.velocity_0), 1e-15);
    // the launch x axis points at the azimuth N, horizontal
    const Vec3 x0_in_3 = to_base(s.q_3_0, Vec3::UnitX());
    EXPECT_NEAR(std::atan2(x0_in_3.z(), x0_in_3.x()), deg_to_rad(45.0), 1e-15);
}

TEST(Analytic, SeedTableStaticRows) {
    const Case c = seed_case();
    const StaticTruth t = static_truth(c.site, c.alpha, c.accel, c.gyro);
    const AnalyticSolution s = analytic_alignment(c.site, t.a_1c, t.omega_1c);
    const MethodErrors m = method_errors(c.site, c.alpha, t, s);
    // SEED-NOTES "this reading" column, to its printed digits.
    EXPECT_EIGEN_NEAR(arcmin(s.beta_rad), Vec3(359.435, 579.829, 2820.011), 5e-4);
    EXPECT_EIGEN_NEAR(t.delta_a0_sigma, Vec3(2.026e-4, -6.228e-4, 1.0804e-3), 5e-8);
    EXPECT_EIGEN_NEAR(t.delta_a3_sigma, Vec3(-6.207e-4, -6.228e-4, 9.073e-4), 1e-7);
    EXPECT_NEAR(s.delta_ay0_mps2, -6.2274e-4, 5e-9);
    EXPECT_EIGEN_NEAR(degph(t.eps3), Vec3(-0.08319, 0.17934, 0.12160), 5e-6);
    EXPECT_EIGEN_NEAR(degph(t.eps3_sigma), Vec3(-0.08530, 0.17717, 0.12157), 5e-6);
    EXPECT_EIGEN_NEAR(degph(s.eps3_radps), Vec3(-0.08392, 0.17651, 0.0), 5e-6);
    EXPECT_NEAR(rad_to_arcmin(m.alpha_actual_rad.x()), 0.5649, 5e-5);
    EXPECT_NEAR(rad_to_arcmin(m.alpha_actual_rad.y()), -39.83, 5e-3);
    // the seed's own printed digits (its table, rounded)
    EXPECT_NEAR(rad_to_arcmin(s.beta_rad.x()), 359.4, 0.05);
    EXPECT_NEAR(rad_to_arcmin(s.beta_rad.y()), 579.9, 0.1);
    EXPECT_NEAR(rad_to_arcmin(s.beta_rad.z()), 2820.0, 0.05);
    // the seed's conclusions: δε_x3 = −0.138e-2 °/h, δε_y3 ≈ −0.068e-2 printed (sign of the
    // difference ε^Σ − ε̂ as computed here is +0.066e-2)
    EXPECT_NEAR(radps_to_degph(m.eps3_actual_radps.x()), -0.00138, 1e-5);
    EXPECT_NEAR(std::abs(radps_to_degph(m.eps3_actual_radps.y())), 0.00066, 2e-5);
}

TEST(Analytic, ErrorFreeStationaryGivesTrueAnglesExactly) {
    std::mt19937_64 rng(2024);
    for (int i = 0; i < 500; ++i) {
        const Case c = random_case(rng, false);
        const StaticTruth t = static_truth(c.site, c.alpha, c.accel, c.gyro);
        const AnalyticSolution s = analytic_alignment(c.site, t.a_1c, t.omega_1c);
        EXPECT_EIGEN_NEAR(s.beta_rad, c.alpha, 1e-9);
        EXPECT_NEAR(s.delta_ay0_mps2, 0.0, 1e-12);
        EXPECT_EIGEN_NEAR(s.eps3_radps, Vec3::Zero(), 1e-15);
        EXPECT_NEAR(turn_angle_between(s.q_0_1, t.q_0_1), 0.0, 1e-9);
    }
}

TEST(Analytic, ClosedFormLevelAndAzimuthErrors) {
    // A single accelerometer error along a frame-2 horizontal axis tilts the solution by Δa/g; a
    // single east drift turns the azimuth by ε_east / (Ω cos(φ+μ)).
    std::mt19937_64 rng(77);
    for (int i = 0; i < 100; ++i) {
        Case c = random_case(rng, false);
        const StaticTruth t0 = static_truth(c.site, c.alpha, c.accel, c.gyro);
        const Quat q_0_2 = turn_y(c.alpha.y());
        const Quat q_2_1 = turn_z(c.alpha.z()) * turn_x(c.alpha.x());
        const double da = 1e-3;
        // error along z2 (horizontal, frame 2): rotation about the x axis of frame 2 by da/g
        const Vec3 a_err = to_turned(q_2_1, Vec3(0, 0, da));
        const AnalyticSolution s = analytic_alignment(c.site, t0.a_1n + a_err, t0.omega_1n);
        const Quat q_est = body_turn(s.beta_rad);
        const Vec3 theta_0 = rotation_vector(t0.q_0_1 * q_est.conjugate());  // about frame-0 axes
        const Vec3 theta_2 = to_turned(q_0_2, theta_0);
        EXPECT_NEAR(std::abs(theta_2.x()), da / c.site.g_mps2, 1e-3 * da / c.site.g_mps2);
        EXPECT_NEAR(theta_2.z(), 0.0, 2.0 * std::pow(da / c.site.g_mps2, 2));
        // east drift
        const double eps = degph_to_radps(0.1);
        const Vec3 eps_1 = to_turned(c.site.q_3_0 * t0.q_0_1, Vec3(0, 0, eps));
        const AnalyticSolution s2 = analytic_alignment(c.site, t0.a_1n, t0.omega_1n + eps_1);
        const double expected = eps / c.site.omega_north();
        EXPECT_NEAR(std::abs(s2.beta_rad.y() - c.alpha.y()), expected, 1e-3 * expected);
    }
}

TEST(Analytic, MethodErrorFormulasAgreeToTheirOrder) {
    std::mt19937_64 rng(99);
    for (int i = 0; i < 500; ++i) {
        const Case c = random_case(rng, true);
        const StaticTruth t = static_truth(c.site, c.alpha, c.accel, c.gyro);
        const AnalyticSolution s = analytic_alignment(c.site, t.a_1c, t.omega_1c);
        const MethodErrors m = method_errors(c.site, c.alpha, t, s);
        const double g = c.site.g_mps2;
        const double lvl = t.delta_a0_sigma.norm() / g;  // first-order size of the tilt errors
        // (20): tilts, exact up to second order in Δa/g
        EXPECT_NEAR(m.alpha_rad.x(), m.alpha_actual_rad.x(), 4.0 * lvl * lvl + 1e-12);
        EXPECT_NEAR(m.alpha_rad.z(), m.alpha_actual_rad.z(), 4.0 * lvl * lvl + 1e-12);
        // (26): azimuth from the east drift; first order in ε/Ω_h, zeroth order in the tilt
        // errors, whose Ω_up leaks into the horizontal (tan(φ+μ)·δθ).
        const double r = t.eps3_sigma.norm() / c.site.omega_north();
        const double tilt = std::abs(m.alpha_actual_rad.x()) + std::abs(m.alpha_actual_rad.z());
        const double lat = c.site.latitude_rad + c.site.mu_rad;
        EXPECT_NEAR(m.alpha_rad.y(), m.alpha_actual_rad.y(),
                    2.0 * r * r +
                        2.0 * (1.0 + std::abs(std::tan(lat))) * tilt / std::cos(c.alpha.z()) +
                        1e-12);
        // (28): exact projection of Ω_3 through the attitude error, to first order in the drifts
        const double theta = m.alpha3_rad.norm();
        const double eps = t.eps3_sigma.norm();
        EXPECT_EIGEN_NEAR(m.eps3_exact_radps, m.eps3_actual_radps, 2.0 * theta * eps + 1e-18);
        // (29): the linearization of (28), to second order in the attitude error
        EXPECT_EIGEN_NEAR(m.eps3_radps, m.eps3_exact_radps, 2.0 * theta * theta * 7.3e-5 + 1e-18);
    }
}
