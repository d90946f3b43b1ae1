// The observers (30)-(38) in isolation: gains from the stated poles, signs checked from a small
// initial error, exact convergence on static error-free inputs.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>

#include "envelope.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/estimator/observers.hpp"
#include "sinsalign/sim/methodical_errors.hpp"
#include "test_helpers.hpp"

using namespace sinsalign;
using namespace sinsalign::units;

namespace {

std::vector<std::complex<double>> roots(const std::vector<double>& monic_coeffs_high_to_low) {
    const int n = static_cast<int>(monic_coeffs_high_to_low.size()) - 1;
    Eigen::MatrixXd c = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i) c(0, i) = -monic_coeffs_high_to_low[static_cast<size_t>(i + 1)];
    for (int i = 1; i < n; ++i) c(i, i - 1) = 1.0;
    Eigen::EigenSolver<Eigen::MatrixXd> es(c);
    std::vector<std::complex<double>> r;
    for (int i = 0; i < n; ++i) r.push_back(es.eigenvalues()[i]);
    std::sort(r.begin(), r.end(), [](auto a, auto b) { return a.imag() < b.imag(); });
    return r;
}

}  // namespace

TEST(Observers, GainsPlaceTheStatedPoles) {
    ObserverDesign d;
    const double g = 9.806248;
    const ObserverGains k = design_observer_gains(d, g);
    const double w = d.leveling_bandwidth_radps;
    const auto lv = roots({1.0, g * k.l_qdd, g * k.l_qd, g * k.l_q});
    // Butterworth: −ω and ω(−1/2 ± j√3/2)
    ASSERT_EQ(lv.size(), 3u);
    EXPECT_NEAR(lv[0].real(), -0.5 * w, 1e-12);
    EXPECT_NEAR(lv[0].imag(), -std::sqrt(3.0) / 2 * w, 1e-12);
    EXPECT_NEAR(lv[1].real(), -w, 1e-12);
    EXPECT_NEAR(lv[2].imag(), std::sqrt(3.0) / 2 * w, 1e-12);
    for (auto [rate, kd, kp, zeta] :
         {std::tuple{d.vertical_bandwidth_radps, k.k_vdot, k.k_v, d.vertical_damping},
          std::tuple{d.azimuth_bandwidth_radps, k.k_alpha_rate, k.k_alpha, d.azimuth_damping},
          std::tuple{d.drift_bandwidth_radps, k.k_omega, k.k_theta, d.drift_damping}}) {
        const auto r = roots({1.0, kd, kp});
        EXPECT_NEAR(std::abs(r[0]), rate, 1e-12);
        EXPECT_NEAR(-r[0].real() / std::abs(r[0]), zeta, 1e-12);
    }
}

TEST(Observers, StationaryAlignedErrorFreeKeepsVelocityZero) {
    const Scenario s = sinsalign::testing::seed_scenario();
    const Site site = s.site();
    const Quat q_0_1 = body_turn(s.alpha0_rad);
    const Vec3 a_1 = to_turned(q_0_1, site.a_0);
    const ObserverGains k = design_observer_gains(s.observer, site.g_mps2);
    LevelingObserver lv;
    lv.start(turn_z(s.alpha0_rad.z()) * turn_x(s.alpha0_rad.x()), 0.0);
    for (int n = 0; n < 12000; ++n) lv.step(site, a_1, k, 0.05);
    EXPECT_LT(lv.delta_v().norm(), 1e-12);
    EXPECT_NEAR(lv.delta_ay0(), 0.0, 1e-13);
    EXPECT_NEAR(lv.tilt()[0], s.alpha0_rad.x(), 1e-12);
    EXPECT_NEAR(lv.tilt()[1], s.alpha0_rad.z(), 1e-12);
}

TEST(Observers, ConvergeFromASmallErrorToTheExactSolution) {
    // Static, error-free inputs from random envelope orientations, observers started 0.5° off:
    // the signs of every feedback are right if they converge; they must reach the truth exactly.
    Rng rng(31);
    for (int c = 0; c < 20; ++c) {
        const Scenario s = sinsalign::testing::envelope_scenario(rng);
        const Site site = s.site();
        const Quat q_0_1 = body_turn(s.alpha0_rad);
        const Vec3 a_1 = to_turned(q_0_1, site.a_0);
        const Vec3 w_1 = to_turned(q_0_1, site.omega_0);
        const ObserverGains k = design_observer_gains(s.observer, site.g_mps2);
        const double off = deg_to_rad(0.5);
        LevelingObserver lv;
        lv.start(turn_y(off) * turn_z(s.alpha0_rad.z() + off) * turn_x(s.alpha0_rad.x() - off),
                 1e-3);
        AzimuthObserver az;
        az.start(turn_y(s.alpha0_rad.y() + off) * turn_x(0.3 * off),
                 Eigen::Vector2d(degph_to_radps(0.1), -degph_to_radps(0.1)));
        for (int n = 0; n < 12000; ++n) {
            lv.step(site, a_1, k, 0.05);
            az.step(site, w_1, lv.p(), k, 0.05);
        }
        EXPECT_NEAR(lv.tilt()[0], s.alpha0_rad.x(), 1e-9);
        EXPECT_NEAR(lv.tilt()[1], s.alpha0_rad.z(), 1e-9);
        EXPECT_NEAR(lv.delta_ay0(), 0.0, 1e-9);
        EXPECT_NEAR(az.azimuth(), s.alpha0_rad.y(), 1e-8);
        EXPECT_NEAR(az.eps5().x(), 0.0, 1e-12);
        EXPECT_NEAR(az.eps5().y(), 0.0, 1e-12);
        // P holds the tilt only, Λ only a turn about the vertical
        const Quat p = lv.p();
        EXPECT_NEAR(p.w() * p.y() - p.x() * p.z(), 0.0, 1e-9);
        EXPECT_NEAR(az.lambda().x(), 0.0, 1e-9);
        EXPECT_NEAR(az.lambda().z(), 0.0, 1e-9);
    }
}

TEST(Observers, ConvergeToTheAnalyticSolutionWithSensorErrors) {
    // With static errors the observers' fixed point is the analytic solution of section 3.
    Rng rng(32);
    for (int c = 0; c < 10; ++c) {
        const Scenario s = sinsalign::testing::envelope_scenario(rng);
        const Site site = s.site();
        const StaticTruth t = static_truth(s);
        const AnalyticSolution a = analytic_alignment(site, t.a_1c, t.omega_1c);
        const ObserverGains k = design_observer_gains(s.observer, site.g_mps2);
        LevelingObserver lv;
        lv.start(turn_z(s.alpha0_rad.z()) * turn_x(s.alpha0_rad.x()), 0.0);
        AzimuthObserver az;
        az.start(turn_y(s.alpha0_rad.y()), Eigen::Vector2d::Zero());
        for (int n = 0; n < 12000; ++n) {
            lv.step(site, t.a_1c, k, 0.05);
            az.step(site, t.omega_1c, lv.p(), k, 0.05);
        }
        EXPECT_NEAR(lv.tilt()[0], a.beta_rad.x(), 1e-9);
        EXPECT_NEAR(lv.tilt()[1], a.beta_rad.z(), 1e-9);
        EXPECT_NEAR(az.azimuth(), a.beta_rad.y(), 1e-8);
        EXPECT_NEAR(lv.delta_ay0(), a.delta_ay0_mps2, 1e-9);
        EXPECT_NEAR(az.eps5().x(), a.eps3_radps.x(), 1e-12);
        EXPECT_NEAR(az.eps5().y(), a.eps3_radps.y(), 1e-12);
    }
}
