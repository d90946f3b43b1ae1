// Errors in engineers' terms (issue 24): heading, pitch, roll of the body in NED, estimate minus
// truth. The independent truth: with S_α = Y(α_y) ∘ Z(α_z) ∘ X(α_x) on the launch frame at
// azimuth N, the NED angles are exactly yaw = N − α_y, pitch = α_z, roll = α_x − 90°
// (docs/cli.md, "Attitude in NED"), so the errors are (−δα_y, δα_z, δα_x).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "io/montecarlo_report.hpp"
#include "io/report.hpp"
#include "io/scenario_toml.hpp"
#include "sinsalign/core/ned.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/estimator/information_bound.hpp"
#include "sinsalign/sim/simulation.hpp"
#include "support/cli.hpp"

using namespace sinsalign;
using namespace sinsalign::testing;

namespace {
const std::string kSource = SINSALIGN_SOURCE_DIR;

/// The seed's case without its harmonic disturbance (3), with white gyro noise arw_deg_rth and
/// accelerometer noise of 0.002 m/s/sqrt(h): a record whose noise the Allan fit can see.
Scenario noisy_seed(double arw_deg_rth) {
    Scenario s = io::load_scenario(kSource + "/scenarios/seed.toml");
    s.accel.disturbance.setZero();
    s.gyro.disturbance.setZero();
    s.random.gyro_arw_radprs = units::deg_rth_to_rad_rts(arw_deg_rth);
    s.random.accel_vrw_mpsprs = units::mps_rth_to_mps_rts(0.002);
    return s;
}
}  // namespace

TEST(NedErrors, DifferenceIsWrapped) {
    const Quat a = q_ned_body_from_euler(Vec3(units::deg_to_rad(179.5), 0.1, 0.2));
    const Quat b = q_ned_body_from_euler(Vec3(units::deg_to_rad(-179.5), 0.1, 0.2));
    const Vec3 d = euler_ned_difference_rad(a, b);
    EXPECT_NEAR(units::rad_to_deg(d[0]), -1.0, 1e-9);
    EXPECT_NEAR(d[1], 0.0, 1e-12);
    EXPECT_NEAR(d[2], 0.0, 1e-12);
}

TEST(NedErrors, JacobianIsThePermutationOfTheLaunchAngles) {
    const Scenario s = io::load_scenario(kSource + "/scenarios/seed.toml");
    const Eigen::Matrix3d j = euler_ned_jacobian(s.site(), s.alpha0_rad);
    Eigen::Matrix3d want;
    want << 0, -1, 0, 0, 0, 1, 1, 0, 0;  // yaw = N − α_y, pitch = α_z, roll = α_x − 90°
    EXPECT_LT((j - want).cwiseAbs().maxCoeff(), 1e-8) << j;
}

TEST(NedErrors, AlignJsonGivesTheNegatedAzimuthError) {
    const Scenario s = io::load_scenario(kSource + "/scenarios/seed.toml");
    const AlignmentRun run = simulate_alignment(s, {});
    const auto j = io::alignment_json(s, run, true);
    EXPECT_EQ(j["method"], "luenberger");
    for (const char* part : {"filter", "analytic"}) {
        const auto& e = j[part]["minus_truth"]["euler_ned_arcmin"];
        const Vec3 est =
            std::string(part) == "filter" ? run.filter.alpha_rad : run.analytic.beta_rad;
        const Vec3 d = (est - s.alpha0_rad) / units::kRadPerArcmin;
        EXPECT_NEAR(e["yaw"].get<double>(), -d.y(), 1e-6) << part;
        EXPECT_NEAR(e["pitch"].get<double>(), d.z(), 1e-6) << part;
        EXPECT_NEAR(e["roll"].get<double>(), d.x(), 1e-6) << part;
    }
    EXPECT_NEAR(j["filter"]["minus_truth"]["euler_ned_arcmin"]["yaw"].get<double>(), -39.828,
                1e-3);  // the seed's methodical azimuth error, in NED's sign
}

TEST(NedErrors, HandOverErrorIsInNedTermsToo) {
    // hand-over minus truth at the same instant: the α difference permuted as above, for every
    // method (the mean-attitude ones turned on to the last sample, i0 and i0kf their estimate)
    const Scenario s = io::load_scenario(kSource + "/scenarios/seed.toml");
    for (const char* method : {"luenberger", "i0"}) {
        RunOptions o;
        o.method = method;
        const AlignmentRun run = simulate_alignment(s, o);
        const auto j = io::alignment_json(s, run, true);
        const auto& mt = j["filter"]["hand_over"]["minus_truth"];
        const auto& a = mt["alpha_arcmin"];
        const auto& e = mt["euler_ned_arcmin"];
        EXPECT_NEAR(e["yaw"].get<double>(), -a[1].get<double>(), 1e-6) << method;
        EXPECT_NEAR(e["pitch"].get<double>(), a[2].get<double>(), 1e-6) << method;
        EXPECT_NEAR(e["roll"].get<double>(), a[0].get<double>(), 1e-6) << method;
        EXPECT_GT(std::abs(e["yaw"].get<double>()), 1e-3) << method;  // a real error, not 0
    }
}

TEST(NedErrors, MonteCarloRunsCarryTheirOwnTruth) {
    const Scenario s = io::load_scenario(kSource + "/scenarios/seed_montecarlo.toml");
    CampaignOptions o;
    o.runs = 8;
    o.seed = 3;
    o.threads = 1;
    o.predict = false;
    const Campaign c = run_campaign(s, o);
    const Site site = s.site();
    for (const McRun& r : c.results) {
        const Vec3 d = io::mc_ned_errors(site, r, false);
        EXPECT_NEAR(d[0], -r.filter[kErrAlphaY], 1e-9);
        EXPECT_NEAR(d[1], r.filter[kErrAlphaZ], 1e-9);
        EXPECT_NEAR(d[2], r.filter[kErrAlphaX], 1e-9);
    }
    const auto st = io::ned_error_statistics(site, c.results, false);
    EXPECT_NEAR(st[0].std, c.filter_stats[kErrAlphaY].std, 1e-9);
    EXPECT_NEAR(st[0].mean, -c.filter_stats[kErrAlphaY].mean, 1e-9);
}

TEST(NedErrors, FilterSigmaIsTheMethodsCovarianceInNedAngles) {
    // the seed's launch frame makes NED's angles a permutation of α (the test above): yaw = N −
    // α_y, pitch = α_z, roll = α_x − 90°, so their 1σ are those of α_y, α_z, α_x
    Scenario s = io::load_scenario(kSource + "/scenarios/seed.toml");
    for (const char* method : {"kalman", "i0kf", "luenberger"}) {
        RunOptions o;
        o.method = method;
        const AlignmentRun run = simulate_alignment(s, o);
        const auto j = io::alignment_json(s, run, true);
        if (!run.filter.has_covariance) {
            EXPECT_FALSE(j["filter"].contains("sigma")) << method;
            continue;
        }
        const auto& sg = j["filter"]["sigma"];
        const Eigen::Matrix<double, 6, 6>& p = run.filter.covariance;
        const double arcmin = units::kRadPerArcmin;
        EXPECT_NEAR(sg["euler_ned_arcmin"]["yaw"].get<double>(), std::sqrt(p(1, 1)) / arcmin, 1e-6)
            << method;
        EXPECT_NEAR(sg["euler_ned_arcmin"]["pitch"].get<double>(), std::sqrt(p(2, 2)) / arcmin,
                    1e-6)
            << method;
        EXPECT_NEAR(sg["euler_ned_arcmin"]["roll"].get<double>(), std::sqrt(p(0, 0)) / arcmin, 1e-6)
            << method;
        EXPECT_GT(sg["euler_ned_arcmin"]["yaw"].get<double>(), 0.0) << method;
        EXPECT_GT(sg["delta_ay0_mps2"].get<double>(), 0.0) << method;
    }
}

TEST(NedErrors, ObserversSigmaFromTheRecordsNoiseMatchesTheChainModelsPrediction) {
    // The seed without its harmonic disturbance (3), with white gyro and accelerometer noise:
    // the observers' σ of heading from the noise measured on one record (Allan fit + chain
    // model, Aligner::measure_noise) against the prediction from the true noise densities
    // (predict_monte_carlo, itself checked against Monte Carlo spreads in test_montecarlo.cpp:
    // 400 runs of this case give 4.90', the prediction 5.07'). One record's ARW is known to a
    // few per cent, so each run is within 8 %.
    Scenario s = noisy_seed(0.003);
    const double want = predict_monte_carlo(s).std_random[kErrAlphaY] / units::kRadPerArcmin;
    EXPECT_NEAR(want, 5.07, 0.01);
    for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
        RunOptions o;
        o.seed = seed;
        o.measure_noise = true;
        const AlignmentRun run = simulate_alignment(s, o);
        ASSERT_TRUE(run.filter.has_noise_covariance) << run.filter.noise_sigma_note;
        const auto j = io::alignment_json(s, run, true);
        const double yaw = j["filter"]["sigma"]["euler_ned_arcmin"]["yaw"].get<double>();
        EXPECT_NEAR(yaw / want, 1.0, 0.08) << "seed " << seed;
        for (std::size_t c = 0; c < 3; ++c)  // the gyros' ARW itself, 0.003 deg/sqrt(h)
            EXPECT_NEAR(run.filter.noise[c].white / s.random.gyro_arw_radprs, 1.0, 0.08);
    }
    // the seed itself: its disturbance (3) rules the gyros' Allan deviation: no sigma, and why
    RunOptions o;
    o.measure_noise = true;
    const AlignmentRun seed =
        simulate_alignment(io::load_scenario(kSource + "/scenarios/seed.toml"), o);
    EXPECT_FALSE(seed.filter.has_noise_covariance);
    EXPECT_NE(seed.filter.noise_sigma_note.find("gyro x do not fit"), std::string::npos)
        << seed.filter.noise_sigma_note;
}

TEST(NedErrors, I0SigmaFromItsFitsNoiseModelMatchesTheMonteCarloSpread) {
    // i0's σ (i0_noise_covariance: the fit of the velocity track linearised, the gyros' angle
    // error integrated to the end) with the true densities against the sample spread of a
    // campaign of the noisy seed. n runs estimate a σ to 1/√(2n) (7.1 % at 100); the bound is 3
    // of that. At 600 s the heading, 2.86′, is 1.3 times the information bound's 2.19′ and
    // pitch and roll (0.04′, 0.06′) 50 times: the end attitude carries the gyros' integrated
    // noise (400 runs, seed 7: 2.95′, 0.040′, 0.063′, docs/methods.md). The campaign here is of
    // a 300 s record (half the time; the model is the same for any length).
    Scenario s = noisy_seed(0.003);
    EXPECT_NEAR(predict_monte_carlo(s, "i0").std_random[kErrAlphaY] / units::kRadPerArcmin, 2.86,
                0.01);
    s.timing.duration_s = 300.0;
    s.timing.average_from_s = 225.0;
    const McPrediction p = predict_monte_carlo(s, "i0");
    ASSERT_EQ(p.source, McPredictionSource::noise_model);
    CampaignOptions o;
    o.runs = 100;
    o.seed = 24;
    o.method = "i0";
    o.predict = false;
    const Campaign c = run_campaign(s, o);
    const double tolerance = 3.0 / std::sqrt(2.0 * static_cast<double>(o.runs));
    for (int e : {kErrAlphaX, kErrAlphaY, kErrAlphaZ, kErrDeltaAy0}) {
        const double sample = c.filter_stats[static_cast<std::size_t>(e)].std;
        std::printf("%s (SI): sample %.4g, predicted %.4g\n", io::kMcErrorNames[e], sample,
                    p.std_random[e]);
        EXPECT_NEAR(sample / p.std_random[e], 1.0, tolerance)
            << io::kMcErrorNames[e] << ": sample " << sample << ", predicted " << p.std_random[e];
    }
    EXPECT_EQ(p.std_random[kErrEps3X], 0.0);  // ε̂_3 = 0: no drift estimate, no σ of it
}

TEST(NedErrors, I0JsonCarriesTheSigmaOfHeadingPitchRollFromTheRecordsNoise) {
    // One record's measured noise (Aligner::measure_noise) through i0's model: within 10 % of
    // the prediction from the true densities (a record's ARW is known to a few per cent).
    const Scenario s = noisy_seed(0.003);
    const McPrediction p = predict_monte_carlo(s, "i0");
    RunOptions o;
    o.method = "i0";
    o.seed = 3;
    o.measure_noise = true;
    const AlignmentRun run = simulate_alignment(s, o);
    ASSERT_TRUE(run.filter.has_noise_covariance) << run.filter.noise_sigma_note;
    EXPECT_FALSE(run.filter.has_covariance);
    const auto j = io::alignment_json(s, run, true);
    ASSERT_TRUE(j["filter"].contains("sigma"));
    const auto& sg = j["filter"]["sigma"];
    const Eigen::Matrix3d ned = euler_ned_jacobian(s.site(), s.alpha0_rad);
    const char* names[3] = {"yaw", "pitch", "roll"};
    for (int i = 0; i < 3; ++i) {
        double want = 0.0;  // the NED angle's σ from the α σ (a signed permutation here)
        for (int k = 0; k < 3; ++k) want += std::pow(ned(i, k) * p.std_random[k], 2);
        want = std::sqrt(want) / units::kRadPerArcmin;
        EXPECT_NEAR(sg["euler_ned_arcmin"][names[i]].get<double>() / want, 1.0, 0.1) << names[i];
    }
    EXPECT_GT(sg["delta_ay0_mps2"].get<double>(), 0.0);
    EXPECT_FALSE(sg.contains("eps3_degph"));  // i0 estimates no drift
    EXPECT_NE(sg["from"].get<std::string>().find("i0 fit's noise model"), std::string::npos);
    // the seed itself (its disturbance (3) rules the gyros' Allan deviation): none, and why
    const AlignmentRun seed =
        simulate_alignment(io::load_scenario(kSource + "/scenarios/seed.toml"), o);
    EXPECT_FALSE(seed.filter.has_noise_covariance);
    EXPECT_NE(seed.filter.noise_sigma_note.find("do not fit"), std::string::npos);
}

TEST(NedErrors, AKalmanDesignThatUnderstatesTheRecordsNoiseGetsTheBoundAndANote) {
    // White gyro noise of 0.03 deg/sqrt(h) in the readings. A design that knows it keeps its own
    // covariance; one that assumes 100 times less (a data sheet of another IMU, or the floor of
    // an unset [kalman]) would claim a heading sigma far below what the record allows: its
    // sigma is raised to the information bound of the measured noise, and the note says why.
    Scenario s = noisy_seed(0.03);
    s.kalman.gyro_arw_radprs = s.random.gyro_arw_radprs;
    s.kalman.accel_vrw_mpsprs = s.random.accel_vrw_mpsprs;
    RunOptions o;
    o.method = "kalman";
    o.seed = 5;
    o.measure_noise = true;
    const AlignmentRun right = simulate_alignment(s, o);
    EXPECT_TRUE(right.filter.noise_sigma_note.empty()) << right.filter.noise_sigma_note;
    const double bound_yaw = information_bound(s.site(), s.random.gyro_arw_radprs,
                                               s.random.accel_vrw_mpsprs, s.timing.duration_s)
                                 .azimuth_rad;
    const double right_yaw = std::sqrt(right.filter.covariance(1, 1));
    EXPECT_GT(right_yaw, 0.9 * bound_yaw);
    s.kalman.gyro_arw_radprs /= 100.0;
    const AlignmentRun wrong = simulate_alignment(s, o);
    EXPECT_NE(wrong.filter.noise_sigma_note.find("its covariance is optimistic"),
              std::string::npos);
    const double wrong_yaw = std::sqrt(wrong.filter.covariance(1, 1));
    EXPECT_GT(wrong_yaw, 0.9 * bound_yaw);  // at least the bound of the measured noise
    EXPECT_LT(wrong_yaw, 1.2 * bound_yaw);
    const auto j = io::alignment_json(s, wrong, true);
    EXPECT_TRUE(j["filter"].contains("sigma_note"));
}
