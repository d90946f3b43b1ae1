// The launcher's physical sway through the whole alignment (issue 12): the seed's observers land
// on the analytic solution of the readings' actual means (static errors plus the rectified coning
// and lever-arm terms), and on the static limit where those terms are small or where the
// compensated chain (filters.compensate_sway) removes them.
#include <gtest/gtest.h>

#include <cmath>

#include "envelope.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/sim/simulation.hpp"
#include "sinsalign/sim/sway.hpp"

using namespace sinsalign;
using namespace sinsalign::units;

namespace {

struct Diff {
    double level_arcmin, azimuth_arcmin, drift_degph, vertical_mps2;
};

/// Signed-free worst components of estimate − reference.
Diff minus(const AlignmentEstimate& f, const AnalyticSolution& a) {
    const Vec3 da = (f.alpha_rad - a.beta_rad) / kRadPerArcmin;
    const Vec3 de = (f.eps3_radps - a.eps3_radps) / kRadpsPerDegph;
    return {std::max(std::abs(da.x()), std::abs(da.z())),
            std::abs(wrap_pi(f.alpha_rad.y() - a.beta_rad.y()) / kRadPerArcmin),
            std::max(std::abs(de.x()), std::abs(de.y())),
            std::abs(f.delta_ay0_mps2 - a.delta_ay0_mps2)};
}

/// The analytic solution (14)-(27) of the readings' actual means: the static readings plus the
/// sway's rectified terms (sway.hpp), read through the scale errors.
AnalyticSolution analytic_of_actual_means(const Scenario& s, const StaticTruth& t) {
    const Vec3 w = (t.omega_1s + sway_mean_rate(s.sway, t.omega_1n))
                       .cwiseQuotient(Vec3::Ones() + s.gyro.scale_error);
    const Vec3 a = (t.a_1s + lever_arm_mean_force(s.sway, t.a_1n, t.omega_1n))
                       .cwiseQuotient(Vec3::Ones() + s.accel.scale_error);
    return analytic_alignment(s.site(), a, w);
}

Scenario sway_only(Rng& rng) {
    Scenario s = sinsalign::testing::envelope_scenario(rng);
    s.accel.disturbance.setZero();
    s.gyro.disturbance.setZero();
    for (int i = 0; i < 3; ++i) {
        s.sway.amplitude_rad[i] = arcsec_to_rad(rng.uniform(20.0, 120.0));
        s.sway.phase_rad[i] = rng.uniform(-kPi, kPi);
        s.sway.lever_arm_m[i] = rng.uniform(-5.0, 5.0) / std::sqrt(3.0);
    }
    s.sway.frequency_hz = std::exp(rng.uniform(std::log(0.2), std::log(5.0)));
    return s;
}

void expect_within(const Diff& d, const char* what) {
    EXPECT_LT(d.level_arcmin, 0.05) << what;
    EXPECT_LT(d.azimuth_arcmin, 0.2) << what;
    EXPECT_LT(d.drift_degph, 0.002) << what;
    EXPECT_LT(d.vertical_mps2, 2e-5) << what;
}

}  // namespace

TEST(SwayAlignment, ObserversLandOnTheAnalyticSolutionOfTheActualMeans) {
    Rng rng(2026);
    for (int k = 0; k < 6; ++k) {
        const Scenario s = sway_only(rng);
        SCOPED_TRACE("case " + std::to_string(k) + ", f = " + std::to_string(s.sway.frequency_hz));
        const AlignmentRun r = simulate_alignment(s);
        const AnalyticSolution actual = analytic_of_actual_means(s, r.truth);
        expect_within(minus(r.filter, actual), "against the actual means");
    }
}

TEST(SwayAlignment, RectifiedTermsAreWhatMovesTheEstimate) {
    // 60″ at 2 Hz with 90° between x and z: the coning about y is 0.11 °/h, far past the drift
    // target, so the static limit is missed and the actual-means limit is hit.
    Scenario s = sinsalign::testing::seed_scenario();
    s.accel.disturbance.setZero();
    s.gyro.disturbance.setZero();
    s.sway.amplitude_rad = Vec3::Constant(arcsec_to_rad(60.0));
    s.sway.frequency_hz = 2.0;
    s.sway.phase_rad = Vec3(0.0, 0.0, deg_to_rad(90.0));
    s.sway.lever_arm_m = Vec3(0.5, 3.0, 0.5);
    const AlignmentRun r = simulate_alignment(s);
    const Diff stat = minus(r.filter, r.analytic);
    EXPECT_GT(stat.drift_degph + stat.azimuth_arcmin / 100.0, 0.002) << "the sway must show";
    expect_within(minus(r.filter, analytic_of_actual_means(s, r.truth)), "actual means");
}

TEST(SwayAlignment, InPhaseSwayStaysOnTheStaticLimit) {
    // In phase there is no coning; at 60″, 1.1 Hz and 2 m the lever-arm term is below target.
    Rng rng(7);
    for (int k = 0; k < 3; ++k) {
        Scenario s = sinsalign::testing::envelope_scenario(rng);
        s.accel.disturbance.setZero();
        s.gyro.disturbance.setZero();
        const double phase = rng.uniform(-kPi, kPi);
        s.sway.amplitude_rad = Vec3::Constant(arcsec_to_rad(60.0));
        s.sway.phase_rad = Vec3::Constant(phase);
        s.sway.frequency_hz = 1.1;
        s.sway.lever_arm_m = Vec3(0.0, 2.0, 0.0);
        const AlignmentRun r = simulate_alignment(s);
        expect_within(minus(r.filter, r.analytic), "static limit");
    }
}

TEST(SwayAlignment, CompensatedChainReachesTheStaticLimit) {
    // Phase-shifted 60″ at 2 Hz with a 3 m lever arm: uncompensated it misses the static limit
    // (test above); with the compensated chain it reaches it.
    Scenario s = sinsalign::testing::seed_scenario();
    s.accel.disturbance.setZero();
    s.gyro.disturbance.setZero();
    s.sway.amplitude_rad = Vec3::Constant(arcsec_to_rad(60.0));
    s.sway.frequency_hz = 2.0;
    s.sway.phase_rad = Vec3(0.0, deg_to_rad(90.0), deg_to_rad(216.0));
    s.sway.lever_arm_m = Vec3(0.0, 3.0, 0.0);
    const AlignmentRun plain = simulate_alignment(s);
    const Diff d_plain = minus(plain.filter, plain.analytic);
    EXPECT_GT(d_plain.drift_degph, 0.002) << "without compensation the coning shows";
    s.compensate_sway = true;
    const AlignmentRun r = simulate_alignment(s);
    expect_within(minus(r.filter, r.analytic), "compensated");
}

TEST(SwayAlignment, RandomWindSwayIsALimitOfTheRecordItself) {
    // Random sway (a second-order response to white wind) has power down to DC: the body really
    // turns within the averaging window, and that turn is indistinguishable from an Earth-rate or
    // drift error (docs/sway.md). The errors grow linearly with the RMS, compensated or not.
    // The azimuth error is a random variable of the sway's realization: over 12 seeds at 20″
    // (1.5 Hz, ζ = 0.05, 2 m, uncompensated) its RMS is 0.09′ (per-tick samples, before issue 23)
    // and 0.12′ (samples every 6 ticks) per arcsec of RMS, single seeds up to 0.22′. So the bound
    // is on the RMS over 6 seeds, per chain (one seed alone passed 0.1′ by luck: seeds 2, 5, 6 of
    // the per-tick sampling did not).
    for (double rms_arcsec : {3.0, 20.0}) {
        for (int comp = 0; comp < 2; ++comp) {
            double sum_sq = 0.0;
            const int seeds = 6;
            for (int seed = 1; seed <= seeds; ++seed) {
                Scenario s = sinsalign::testing::seed_scenario();
                s.accel.disturbance.setZero();
                s.gyro.disturbance.setZero();
                s.sway.random_rms_rad = Vec3::Constant(arcsec_to_rad(rms_arcsec));
                s.sway.random_frequency_hz = 1.5;
                s.sway.random_damping = 0.05;
                s.sway.lever_arm_m = Vec3(0.0, 2.0, 0.0);
                s.compensate_sway = comp == 1;
                RunOptions o;
                o.seed = static_cast<std::uint64_t>(seed);
                const AlignmentRun r = simulate_alignment(s, o);
                const Diff d = minus(r.filter, r.analytic);
                sum_sq += d.azimuth_arcmin * d.azimuth_arcmin;
                EXPECT_LT(d.level_arcmin, 0.002 * rms_arcsec) << "rms " << rms_arcsec;
            }
            EXPECT_LT(std::sqrt(sum_sq / seeds), 0.15 * rms_arcsec)
                << "rms " << rms_arcsec << " compensated " << comp;
        }
    }
}

TEST(SwayAlignment, SeedCaseIsUntouchedBySwayCode) {
    // The seed's case has no [sway]: the simulator builds no sway motion, and compensation off.
    const Scenario s = sinsalign::testing::seed_scenario();
    EXPECT_FALSE(s.sway.any());
    EXPECT_FALSE(s.compensate_sway);
}
