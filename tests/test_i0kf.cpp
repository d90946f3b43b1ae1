// i0kf, alignment on a moving pad (issue 19): the hand-over attitude's error minus the static
// limit's error (the analytic solution of the true constant readings against the truth), on a
// still pad, under harmonic sway with a lever arm and under wind; the hand-over of the mean-
// attitude methods; the Monte Carlo prediction per method. The truths are independent of the
// method: the static limit from static_truth + analytic_alignment, the attitude at the last
// sample from the simulator's SwayMotion.
#include <gtest/gtest.h>

#include <cmath>

#include "envelope.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/estimator/methods/i0kf.hpp"
#include "sinsalign/estimator/methods/registry.hpp"
#include "sinsalign/sim/montecarlo.hpp"
#include "sinsalign/sim/simulation.hpp"

using namespace sinsalign;
using namespace sinsalign::units;

namespace {

struct Figures {
    Vec3 alpha_arcmin;  ///< hand-over error minus the static limit's error, α components
    Vec3 eps_degph;     ///< ε̂_3 minus the analytic ε̂_3 (x, y; z 0)
    double day0_mps2;   ///< Δâ_y0 minus the analytic
    double level() const {
        return std::max(std::abs(alpha_arcmin.x()), std::abs(alpha_arcmin.z()));
    }
};

Figures minus_static_limit(const Scenario& s, const AlignmentRun& r) {
    Vec3 e_h = body_angles(r.filter.hand_over.q_0_1) - body_angles(r.truth_hand_over_q_0_1);
    e_h.y() = wrap_pi(e_h.y());
    Vec3 e_s = r.analytic.beta_rad - s.alpha0_rad;
    e_s.y() = wrap_pi(e_s.y());
    Figures f;
    f.alpha_arcmin = (e_h - e_s) / kRadPerArcmin;
    f.eps_degph = (r.filter.eps3_radps - r.analytic.eps3_radps) / kRadpsPerDegph;
    f.day0_mps2 = r.filter.delta_ay0_mps2 - r.analytic.delta_ay0_mps2;
    return f;
}

Scenario short_seed(double duration_s, bool disturbance) {
    Scenario s = sinsalign::testing::seed_scenario();
    if (!disturbance) {
        s.accel.disturbance.setZero();
        s.gyro.disturbance.setZero();
    }
    s.timing.duration_s = duration_s;
    s.timing.average_from_s = 0.75 * duration_s;
    return s;
}

AlignmentRun run_i0kf(const Scenario& s) {
    RunOptions o;
    o.method = "i0kf";
    return simulate_alignment(s, o);
}

}  // namespace

TEST(I0Kf, RegisteredAndAtTheLastSample) {
    EXPECT_TRUE(is_method("i0kf"));
    const Scenario s = short_seed(180.0, false);
    const auto m = make_method("i0kf", s.config(), s.site());
    EXPECT_EQ(m->name(), "i0kf");
    EXPECT_TRUE(m->wants_increments());
    EXPECT_EQ(m->attitude_instant(), AttitudeInstant::last_sample);
}

// Without sway and without the disturbance (3) the parametrisation is the analytic solution's:
// the figures are those of the pinning itself (prototype: 0.0004′, 0.004′, 3e-6 °/h). Without
// the drift correction of the hand-over (ε̂ T) the azimuth here is 2.4′ off.
TEST(I0Kf, StillPadIsTheAnalyticLimit) {
    const Scenario s = short_seed(600.0, false);
    const Figures f = minus_static_limit(s, run_i0kf(s));
    EXPECT_LT(f.level(), 0.002) << f.alpha_arcmin.transpose();
    EXPECT_LT(std::abs(f.alpha_arcmin.y()), 0.02) << f.alpha_arcmin.transpose();
    EXPECT_LT(f.eps_degph.head<2>().cwiseAbs().maxCoeff(), 1e-4) << f.eps_degph.transpose();
    EXPECT_LT(std::abs(f.day0_mps2), 1e-6);
}

// The seed's disturbance (3): its gyro harmonic reads as a rotation the truth does not have;
// at the hand-over it is −(B/ω) cos(ωT + Φ) per body axis, B/ω = 2.87″ for the seed: the level
// target (0.05′) is met up to that rotation, the azimuth (0.2′) and drift (0.002 °/h) ones are.
TEST(I0Kf, SeedCaseAt180sWithinTheTargetsUpToTheGyroHarmonic) {
    const Scenario s = short_seed(180.0, true);
    const double w = 2.0 * kPi * s.disturbance_frequency_hz;
    const double fake_arcmin = s.gyro.disturbance.maxCoeff() / w / kRadPerArcmin;  // 0.048′
    const Figures f = minus_static_limit(s, run_i0kf(s));
    EXPECT_LT(f.level(), 0.01 + fake_arcmin * std::sqrt(2.0)) << f.alpha_arcmin.transpose();
    EXPECT_LT(std::abs(f.alpha_arcmin.y()), 0.2) << f.alpha_arcmin.transpose();
    EXPECT_LT(f.eps_degph.head<2>().cwiseAbs().maxCoeff(), 0.002) << f.eps_degph.transpose();
}

// The harmonic case (60″ at 2 Hz, phases 0, 90°, 216°, lever arm (0.4, 3, −0.5) m) with
// the seed's sensor errors: kalman and luenberger are tens of arcmin off in azimuth here.
TEST(I0Kf, HarmonicSwayWithLeverArmAtTheStaticLimit) {
    Scenario s = short_seed(180.0, false);
    s.sway.amplitude_rad = Vec3::Constant(arcsec_to_rad(60.0));
    s.sway.frequency_hz = 2.0;
    s.sway.phase_rad = Vec3(0.0, 90.0, 216.0) * kRadPerDeg;
    s.sway.lever_arm_m = Vec3(0.4, 3.0, -0.5);
    const AlignmentRun r = run_i0kf(s);
    const Figures f = minus_static_limit(s, r);
    EXPECT_LT(f.level(), 0.05) << f.alpha_arcmin.transpose();
    EXPECT_LT(std::abs(f.alpha_arcmin.y()), 0.2) << f.alpha_arcmin.transpose();
    EXPECT_LT(f.eps_degph.head<2>().cwiseAbs().maxCoeff(), 0.002) << f.eps_degph.transpose();
    // the hand-over is the swaying body's attitude, not the mean one
    EXPECT_GT(turn_angle_between(r.truth_hand_over_q_0_1, body_turn(s.alpha0_rad)),
              arcsec_to_rad(5.0));
}

// Wind sway (40″ RMS per axis, 1 Hz, ζ 0.2) with a lever arm: level and azimuth within the
// targets; the up drift within three times its information bound √(12 S_θ(0)/T³),
// S_θ(0) = 4ζσ²/ω_n (a vertical rotation of the body is an up drift for T ≫ 1/ω_n).
TEST(I0Kf, WindSwayHandOverWithinTheTargets) {
    Scenario s = short_seed(180.0, false);
    const double sigma = arcsec_to_rad(40.0), zeta = 0.2, wn = 2.0 * kPi * 1.0;
    s.sway.random_rms_rad = Vec3::Constant(sigma);
    s.sway.random_frequency_hz = 1.0;
    s.sway.random_damping = zeta;
    s.sway.lever_arm_m = Vec3(1.0, 2.0, -1.0);
    const Figures f = minus_static_limit(s, run_i0kf(s));
    const double t = s.timing.duration_s;
    const double bound_degph = std::sqrt(12.0 * 4.0 * zeta * sigma * sigma / wn / (t * t * t)) /
                               kRadpsPerDegph;  // 0.011 °/h
    EXPECT_LT(f.level(), 0.05) << f.alpha_arcmin.transpose();
    EXPECT_LT(std::abs(f.alpha_arcmin.y()), 0.2) << f.alpha_arcmin.transpose();
    EXPECT_LT(std::abs(f.eps_degph.x()), 0.002) << f.eps_degph.transpose();
    EXPECT_LT(std::abs(f.eps_degph.y()), 3.0 * bound_degph) << f.eps_degph.transpose();
}

// The hand-over of a mean-attitude method: on a still pad it is the mean attitude (up to the
// quantization of the last reading, one 0.1″ pulse per axis); under a harmonic sway the turn it
// applies (mean → last sample) is the body's true turn θ(T) (θ is zero-mean). The luenberger mean
// itself is ~10′ off here (the coning taken for Earth rate): not what this checks.
TEST(HandOver, MeanAttitudeMethodsAreTurnedOnToTheLastSample) {
    Scenario s = short_seed(600.0, false);
    sinsalign::testing::remove_sensor_errors(s);
    const AlignmentRun still = simulate_alignment(s);
    EXPECT_TRUE(still.filter.hand_over.propagated);
    EXPECT_EQ(still.filter.hand_over.estimate_instant, AttitudeInstant::record_mean);
    EXPECT_LT(turn_angle_between(still.filter.hand_over.q_0_1, still.filter.q_0_1),
              std::sqrt(3.0) * s.pulses.gyro_rad);
    s.sway.amplitude_rad = Vec3::Constant(arcsec_to_rad(100.0));
    s.sway.frequency_hz = 0.3;
    s.sway.phase_rad = Vec3(0.0, 90.0, 45.0) * kRadPerDeg;
    const AlignmentRun r = simulate_alignment(s);
    const Vec3 turn = rotation_vector(r.filter.q_0_1.conjugate() * r.filter.hand_over.q_0_1);
    const Vec3 truth =
        rotation_vector(body_turn(s.alpha0_rad).conjugate() * r.truth_hand_over_q_0_1);
    EXPECT_GT(truth.norm(), arcsec_to_rad(30.0));
    EXPECT_LT((turn - truth).norm(), 0.1 * truth.norm())
        << turn.transpose() / kRadPerArcsec << " vs " << truth.transpose() / kRadPerArcsec;
}

// Monte Carlo: each method its own prediction, and errors against the truth of its instant.
TEST(MonteCarlo, PredictionPerMethod) {
    Scenario s = short_seed(180.0, false);
    s.random.gyro_arw_radprs = deg_rth_to_rad_rts(0.01);
    s.kalman.gyro_arw_radprs = s.random.gyro_arw_radprs;  // the data sheet (the TOML reader's rule)
    const McPrediction l = predict_monte_carlo(s, "luenberger");
    EXPECT_EQ(l.source, McPredictionSource::chain_model);
    const McPrediction k = predict_monte_carlo(s, "kalman");
    EXPECT_EQ(k.source, McPredictionSource::covariance);
    EXPECT_EQ(k.method, "kalman");
    // the random part is the covariance the method reports: kalman's azimuth σ is the bound's
    // N_g/(Ω cos(φ+μ) √T) within 10 % for the record it sees (from its start on)
    const double seen_s = s.timing.duration_s - resolve_time_line(s.observer, s.timing).start_s;
    const double bound = s.random.gyro_arw_radprs / (s.site().omega_north() * std::sqrt(seen_s));
    EXPECT_NEAR(k.std_random[kErrAlphaY] / bound, 1.0, 0.1);
    // i0: its fit's noise model (test_ned_errors.cpp checks it against a campaign)
    const McPrediction n = predict_monte_carlo(s, "i0");
    EXPECT_EQ(n.source, McPredictionSource::noise_model);
    EXPECT_GT(n.std_random[kErrAlphaY], 0.0);
    EXPECT_EQ(n.std_random[kErrEps3X], 0.0);
}
