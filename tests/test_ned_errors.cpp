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
    // i0 has no sigma of its own and none from the noise
    o.method = "i0";
    o.seed = 1;
    const AlignmentRun i0 = simulate_alignment(s, o);
    EXPECT_FALSE(i0.filter.has_noise_covariance);
    EXPECT_FALSE(i0.filter.has_covariance);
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
