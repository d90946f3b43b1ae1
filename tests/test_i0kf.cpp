// i0kf, alignment on a moving pad (issue 19): the hand-over attitude's error minus the static
// limit's error (the analytic solution of the true constant readings against the truth), on a
// still pad, under harmonic sway with a lever arm and under wind; the hand-over of the mean-
// attitude methods; the Monte Carlo prediction per method. The truths are independent of the
// method: the static limit from static_truth + analytic_alignment, the attitude at the last
// sample from the simulator's SwayMotion.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "envelope.hpp"
#include "sinsalign/core/ned.hpp"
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

// ---------------------------------------------------------------------------------------------
// Consistency of i0kf's covariance (issue 19): a campaign's sample spread of the hand-over
// attitude against the σ the filter reports in each run.

namespace {

/// The noisy seed without (3) at 180 s: white gyro and accelerometer noise, the design knowing
/// the densities (the TOML reader's rule: [kalman] from [random]).
Scenario noisy_short_seed(double arw_deg_rth, double vrw_mps_rth) {
    Scenario s = short_seed(180.0, false);
    s.random.gyro_arw_radprs = deg_rth_to_rad_rts(arw_deg_rth);
    s.random.accel_vrw_mpsprs = mps_rth_to_mps_rts(vrw_mps_rth);
    s.kalman.gyro_arw_radprs = s.random.gyro_arw_radprs;
    s.kalman.accel_vrw_mpsprs = s.random.accel_vrw_mpsprs;
    return s;
}

/// The χ² quantile with k degrees of freedom at the standard normal quantile z (Wilson–Hilferty,
/// better than 0.1 % for k >= 100).
double chi2_quantile(double k, double z) {
    const double a = 2.0 / (9.0 * k);
    return k * std::pow(1.0 - a + z * std::sqrt(a), 3);
}

struct Consistency {
    long runs = 0;
    Vec3 mean, sample_sigma, reported_sigma;  ///< heading, pitch, roll (rad): minus static limit
    double nees = 0.0;                        ///< mean over the runs of eᵀ P⁻¹ e (3 angles)
    /// The other outputs: drift north, drift up (ε̂₃, rad/s), bias Δâ_y0 (m/s²), each alone:
    /// sample σ and reported σ about the static limit, and the NEES of all six together.
    Vec3 rest_mean, rest_sample_sigma, rest_reported_sigma;
    double nees6 = 0.0;
};

/// Errors are the hand-over's minus the static limit's (the deterministic part: the seed's
/// methodical errors, not in σ), turned into NED (heading, pitch, roll) with the scenario's
/// Jacobian; P is each run's own covariance of α turned the same way.
Consistency consistency(const Scenario& s, long runs, std::uint64_t seed) {
    CampaignOptions o;
    o.runs = runs;
    o.seed = seed;
    o.method = "i0kf";
    o.predict = false;
    const Campaign c = run_campaign(s, o);
    const Eigen::Matrix3d j = euler_ned_jacobian(s.site(), s.alpha0_rad);
    Consistency r;
    r.runs = static_cast<long>(c.results.size());
    std::vector<Vec3> e, rest;
    Vec3 var = Vec3::Zero(), sum = Vec3::Zero(), rest_var = Vec3::Zero(), rest_sum = Vec3::Zero();
    Eigen::Matrix<double, 6, 6> t = Eigen::Matrix<double, 6, 6>::Identity();
    t.topLeftCorner<3, 3>() = j;
    for (const McRun& run : c.results) {
        EXPECT_TRUE(run.has_covariance);
        const Eigen::Matrix<double, 6, 1> e6 = t * (run.filter - run.analytic).matrix();
        const Eigen::Matrix<double, 6, 6> p6 = t * run.covariance * t.transpose();
        const Vec3 en = e6.head<3>();
        const Eigen::Matrix3d p = p6.topLeftCorner<3, 3>();
        r.nees += en.dot(p.ldlt().solve(en));
        r.nees6 += e6.dot(p6.ldlt().solve(e6));
        var += p.diagonal();
        sum += en;
        e.push_back(en);
        rest_var += p6.diagonal().tail<3>();
        rest_sum += e6.tail<3>();
        rest.push_back(e6.tail<3>());
    }
    const double n = static_cast<double>(r.runs);
    r.nees /= n;
    r.mean = sum / n;
    Vec3 ss = Vec3::Zero();
    for (const Vec3& x : e) ss += (x - r.mean).cwiseAbs2();
    r.sample_sigma = (ss / (n - 1.0)).cwiseSqrt();
    r.reported_sigma = (var / n).cwiseSqrt();
    r.nees6 /= n;
    r.rest_mean = rest_sum / n;
    Vec3 rs = Vec3::Zero();
    for (const Vec3& x : rest) rs += (x - r.rest_mean).cwiseAbs2();
    r.rest_sample_sigma = (rs / (n - 1.0)).cwiseSqrt();
    r.rest_reported_sigma = (rest_var / n).cwiseSqrt();
    return r;
}

/// (a) the mean NEES within the 99 % interval of χ²(3N)/N; (b) sample σ / reported σ per axis
/// within exp(±3/√(2N)) (a σ from N normal samples has a relative error of 1/√(2N): 3 of it,
/// 0.76–1.31 at 60 runs); (c) the mean error within 3 σ/√N of the static limit.
void expect_consistent(const Consistency& c, const char* what) {
    const double n = static_cast<double>(c.runs);
    const double lo = chi2_quantile(3.0 * n, -2.576) / n, hi = chi2_quantile(3.0 * n, 2.576) / n;
    const char* axis[3] = {"heading", "pitch", "roll"};
    std::printf("%s, %ld runs: NEES %.3f (99 %%: %.3f-%.3f)\n", what, c.runs, c.nees, lo, hi);
    EXPECT_GT(c.nees, lo) << what;
    EXPECT_LT(c.nees, hi) << what;
    const double band = std::exp(3.0 / std::sqrt(2.0 * n));
    for (int i = 0; i < 3; ++i) {
        const double ratio = c.sample_sigma[i] / c.reported_sigma[i];
        std::printf("  %s: sample %.4f', reported %.4f' (ratio %.3f), mean %+.4f' (%.2f σ/√N)\n",
                    axis[i], c.sample_sigma[i] / kRadPerArcmin, c.reported_sigma[i] / kRadPerArcmin,
                    ratio, c.mean[i] / kRadPerArcmin,
                    c.mean[i] / (c.reported_sigma[i] / std::sqrt(n)));
        EXPECT_GT(ratio, 1.0 / band) << what << " " << axis[i];
        EXPECT_LT(ratio, band) << what << " " << axis[i];
        EXPECT_LT(std::abs(c.mean[i]), 3.0 * c.reported_sigma[i] / std::sqrt(n))
            << what << " " << axis[i];
    }
    const char* rest[3] = {"drift north", "drift up", "bias y0"};
    std::printf("  all six: NEES %.3f (99 %%: %.3f-%.3f)\n", c.nees6,
                chi2_quantile(6.0 * n, -2.576) / n, chi2_quantile(6.0 * n, 2.576) / n);
    for (int i = 0; i < 3; ++i) {
        const double ratio = c.rest_sample_sigma[i] / c.rest_reported_sigma[i];
        std::printf("  %s: sample %.4g, reported %.4g (ratio %.3f), mean %.2f σ/√N\n", rest[i],
                    c.rest_sample_sigma[i], c.rest_reported_sigma[i], ratio,
                    c.rest_mean[i] / (c.rest_reported_sigma[i] / std::sqrt(n)));
        // never overconfident; the north drift matched, the up drift and the bias conservative
        // as measured (100 runs: 0.71-0.80 and 0.185: the bias's σ is 5.4 x its spread, open in
        // issue 19)
        EXPECT_LT(ratio, band) << what << " " << rest[i];
        EXPECT_GT(ratio, i == 0 ? 1.0 / band : (i == 1 ? 0.6 : 0.1)) << what << " " << rest[i];
        if (i == 2) EXPECT_LT(ratio, 0.3) << what << " bias y0: its σ was tightened; assert more";
        EXPECT_LT(std::abs(c.rest_mean[i]), 3.0 * c.rest_reported_sigma[i] / std::sqrt(n))
            << what << " " << rest[i];
    }
}

}  // namespace

// ARW 0.01 °/√h, VRW 0.002 m/s/√h, still pad, 180 s, the design's bound of (3) at the truth
// (none: 1e-6 m/s²). Measured (seed 19): NEES 2.60 for 60 runs; sample/reported σ 0.98 heading
// (17.2′), 0.89 pitch, 0.98 roll. Without the tilt ψ̂(T) in the hand-over's covariance (before
// issue 19's check) pitch and roll were 0.35 and 0.39 and the NEES 5.8.
TEST(I0KfConsistency, NoiseCampaignMatchesTheReportedCovariance) {
    Scenario s = noisy_short_seed(0.01, 0.002);
    s.i0kf.disturbance_accel_mps2 = 1e-6;
    expect_consistent(consistency(s, 100, 19), "still pad");
}

// The same on a swaying pad: 20″ RMS wind per axis (1 Hz, ζ 0.2), a 30″ harmonic at 2 Hz with
// coning phases and a lever arm of (0.4, 3, −0.5) m.
TEST(I0KfConsistency, SwayingPadCampaignMatchesTheReportedCovariance) {
    Scenario s = noisy_short_seed(0.01, 0.002);
    s.i0kf.disturbance_accel_mps2 = 1e-6;
    s.sway.random_rms_rad = Vec3::Constant(arcsec_to_rad(20.0));
    s.sway.random_frequency_hz = 1.0;
    s.sway.random_damping = 0.2;
    s.sway.amplitude_rad = Vec3::Constant(arcsec_to_rad(30.0));
    s.sway.frequency_hz = 2.0;
    s.sway.phase_rad = Vec3(0.0, 90.0, 216.0) * kRadPerDeg;
    s.sway.lever_arm_m = Vec3(0.4, 3.0, -0.5);
    RunOptions o;  // the pad does sway: the hand-over's truth is off the mean attitude
    o.method = "i0kf";
    o.seed = 19;
    const AlignmentRun r = simulate_alignment(s, o);
    EXPECT_GT(turn_angle_between(r.truth_hand_over_q_0_1, body_turn(s.alpha0_rad)),
              arcsec_to_rad(10.0));
    expect_consistent(consistency(s, 100, 19), "swaying pad");
}

// The default design bounds the seed's disturbance (3) (A = 2.934 m/s² at 0.25 Hz) whether or not
// the record has it: without (3) its σ is an upper bound, 2.4× the spread in heading and 2.4–2.8×
// in level at 180 s (60 runs: NEES 0.84), documented in docs/methods.md. Asserted as measured.
TEST(I0KfConsistency, DefaultDesignIsConservativeWithoutTheDisturbance) {
    const Consistency c = consistency(noisy_short_seed(0.01, 0.002), 60, 19);
    const double lo = chi2_quantile(3.0 * 60.0, -2.576) / 60.0;
    EXPECT_LT(c.nees, lo);
    for (int i = 0; i < 3; ++i) {
        const double ratio = c.sample_sigma[i] / c.reported_sigma[i];
        EXPECT_GT(ratio, 0.25) << i;
        EXPECT_LT(ratio, 0.6) << i;
    }
}
