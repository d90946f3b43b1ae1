// The information bound (issue 11): closed forms against the Jacobian of the analytic solution
// and against a direct Monte Carlo of the optimal estimator (the mean) on synthetic white data.
#include <gtest/gtest.h>

#include <cmath>

#include "envelope.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/estimator/analytic.hpp"
#include "sinsalign/estimator/information_bound.hpp"
#include "sinsalign/sim/random.hpp"
#include "test_helpers.hpp"

using namespace sinsalign;
using namespace sinsalign::units;

TEST(Bound, ClosedFormsOfTheSeedsSite) {
    const Scenario s = sinsalign::testing::seed_scenario();
    const Site site = s.site();
    const double arw = deg_rth_to_rad_rts(0.01), vrw = mps_rth_to_mps_rts(0.1);
    const InformationBound b = information_bound(site, arw, vrw, 590.0);
    // METHODS-NOTES: ARW/(Ω cos(φ+μ) √T) = 8.0′ for 590 s (the level leak adds 5e-6 of it)
    EXPECT_NEAR(rad_to_arcmin(b.azimuth_rad), 8.01, 0.01);
    EXPECT_NEAR(b.azimuth_rad, arw / (site.omega_north() * std::sqrt(590.0)), 1e-5 * b.azimuth_rad);
    EXPECT_DOUBLE_EQ(b.level_rad, vrw / (site.g_mps2 * std::sqrt(590.0)));
    EXPECT_NEAR(b.eps3_radps.x(), arw / std::sqrt(590.0), 1e-5 * b.eps3_radps.x());
    EXPECT_DOUBLE_EQ(b.delta_ay0_mps2, vrw / std::sqrt(590.0));
    // 1/√T
    const InformationBound b4 = information_bound(site, arw, vrw, 4 * 590.0);
    EXPECT_NEAR(b4.azimuth_rad, 0.5 * b.azimuth_rad, 1e-12);
}

TEST(Bound, JacobianFormAgreesWithTheClosedFormForAnyTilt) {
    // The bound in the seed's angles from J (N²/T) Jᵀ: the azimuth (about the vertical) and the
    // drifts do not depend on the tilt; α_z (first turn, horizontal axis) is σ_L; α_x, about the
    // tilted x axis, σ_L / cos α_z.
    const Scenario s = sinsalign::testing::seed_scenario();
    const Site site = s.site();
    const double arw = deg_rth_to_rad_rts(0.01), vrw = mps_rth_to_mps_rts(0.05), t = 540.0;
    const InformationBound c = information_bound(site, arw, vrw, t);
    for (double az_deg : {0.0, 30.0, 47.0, 60.0}) {
        const Vec3 alpha(deg_to_rad(6.0), deg_to_rad(9.0), deg_to_rad(az_deg));
        const InformationBound j = information_bound(site, alpha, arw, vrw, t);
        EXPECT_NEAR(j.alpha_rad.y(), c.azimuth_rad, 1e-4 * c.azimuth_rad) << az_deg;
        EXPECT_NEAR(j.alpha_rad.z(), c.level_rad, 1e-4 * c.level_rad) << az_deg;
        EXPECT_NEAR(j.alpha_rad.x(), c.level_rad / std::cos(alpha.z()), 1e-4 * c.level_rad)
            << az_deg;
        EXPECT_NEAR(j.eps3_radps.x(), c.eps3_radps.x(), 1e-4 * c.eps3_radps.x());
        EXPECT_NEAR(j.eps3_radps.y(), c.eps3_radps.y(), 1e-4 * c.eps3_radps.y());
        EXPECT_NEAR(j.delta_ay0_mps2, c.delta_ay0_mps2, 1e-6 * c.delta_ay0_mps2);
    }
}

TEST(Bound, MonteCarloOfTheMeanOnSyntheticWhiteData) {
    // 4000 records of 600 white samples at 1 Hz (T = 600 s) on the seed's body; the mean of each
    // record through the analytic solution. Its spread is the bound (the sample σ of 4000 normals
    // has a relative spread of 1/√8000 = 1.1 %; six components at 3.3 of it: ±3.7 %, 99.9 %).
    const Scenario s = sinsalign::testing::seed_scenario();
    const Site site = s.site();
    const double arw = deg_rth_to_rad_rts(0.01), vrw = mps_rth_to_mps_rts(0.1), t = 600.0;
    const Quat q = body_turn(s.alpha0_rad);
    Array6 r0;
    r0.head<3>() = to_turned(site.q_3_0 * q, site.omega_3).array();
    r0.tail<3>() = to_turned(q, site.a_0).array();
    const Estimate6 truth = analytic_estimate_vector(site, r0);
    const InformationBound b = information_bound(site, s.alpha0_rad, arw, vrw, t);
    Rng rng(3);
    const int runs = 4000, samples = 600;
    const double dt = t / samples;
    Estimate6 sum = Estimate6::Zero(), sum_sq = Estimate6::Zero();
    for (int k = 0; k < runs; ++k) {
        Array6 mean = Array6::Zero();
        for (int j = 0; j < samples; ++j)
            for (int i = 0; i < 6; ++i)
                mean[i] += (i < 3 ? arw : vrw) / std::sqrt(dt) * rng.normal();
        mean = r0 + mean / samples;
        Estimate6 e = analytic_estimate_vector(site, mean) - truth;
        e[1] = wrap_pi(e[1]);
        sum += e;
        sum_sq += e.cwiseProduct(e);
    }
    for (int i = 0; i < 6; ++i) {
        const double m = sum[i] / runs;
        const double sd = std::sqrt((sum_sq[i] - runs * m * m) / (runs - 1));
        const double bound = std::sqrt(b.covariance(i, i));
        EXPECT_NEAR(sd / bound, 1.0, 0.037) << "component " << i;
    }
}
