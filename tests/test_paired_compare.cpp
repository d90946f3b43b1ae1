// `compare --runs` (issue 24): every method on the same Monte Carlo runs. Checked: the runs are
// paired (the same drawn instrument for every method), the confidence interval of a σ against
// the chi-square table, a method against itself differs by exactly nothing, the command's
// spreads equal those of `montecarlo --method M` on the same seed, the averaging start moves
// with the record's length, and `sweep --zip` pairs its keys.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "io/paired_report.hpp"
#include "io/scenario_toml.hpp"
#include "support/cli.hpp"

using namespace sinsalign;
using namespace sinsalign::testing;
using nlohmann::json;

namespace {
const std::string kSource = SINSALIGN_SOURCE_DIR;
const std::string kMc = "'" + kSource + "/scenarios/seed_montecarlo.toml'";
}  // namespace

TEST(PairedCompare, IntervalOfASigmaIsTheChiSquareOne) {
    // n = 21: chi-square(20) quantiles 34.1696 (0.975) and 9.59083 (0.025)
    const auto ci = io::std_interval95(1.0, 21);
    EXPECT_NEAR(ci[0], std::sqrt(20.0 / 34.1696), 2e-3);
    EXPECT_NEAR(ci[1], std::sqrt(20.0 / 9.59083), 5e-3);
    const auto big = io::std_interval95(2.0, 1001);  // chi-square(1000): 1089.531, 914.257
    EXPECT_NEAR(big[0], 2.0 * std::sqrt(1000.0 / 1089.531), 2e-4);
    EXPECT_NEAR(big[1], 2.0 * std::sqrt(1000.0 / 914.257), 2e-4);
}

TEST(PairedCompare, RunsArePairedAndAMethodEqualsItself) {
    io::EditedPoint p;
    p.scenario = io::load_scenario(kSource + "/scenarios/seed_montecarlo.toml");
    p.scenario.timing.duration_s = 120.0;
    p.scenario.timing.average_from_s = 90.0;
    const io::PairedPoint r =
        io::run_paired_point(p, {"luenberger", "luenberger", "kalman"}, 6, 11, 1);
    ASSERT_EQ(r.methods.size(), 3u);
    for (std::size_t k = 0; k < 6; ++k) {
        const McRun& a = r.methods[0].campaign.results[k];
        const McRun& c = r.methods[2].campaign.results[k];
        EXPECT_EQ(a.stream_seed, c.stream_seed);
        EXPECT_EQ(a.values.gyro_drift_radps, c.values.gyro_drift_radps);  // one instrument
        EXPECT_EQ(a.values.accel_bias_mps2, c.values.accel_bias_mps2);
    }
    // the second luenberger against the first (or the other way round): exactly zero
    for (const io::PairedDifference& d : r.differences)
        if (d.method == "luenberger" && d.versus == "luenberger") {
            EXPECT_EQ(d.rms_difference, 0.0);
            EXPECT_EQ(d.rms_ci95[0], 0.0);
            EXPECT_EQ(d.rms_ci95[1], 0.0);
            EXPECT_EQ(d.mean_difference, 0.0);
        }
    EXPECT_TRUE(r.methods[0].predicted);
    EXPECT_EQ(r.methods[0].prediction_source, "chain model");
    EXPECT_TRUE(r.methods[2].predicted);  // kalman: its covariance on the nominal scenario
    EXPECT_EQ(r.methods[2].prediction_source, "method covariance");
}

TEST(PairedCompare, CommandAgreesWithMontecarloAndMovesTheAveraging) {
    TempDir tmp;
    const std::string cj = tmp / "compare.json", mj = tmp / "mc.json";
    const CliRun c = run_cli("compare " + kMc + " --runs 5 --seed 2 --threads 2 -q --json '" + cj +
                                 "' --set timing.duration_s=300,600",
                             tmp);
    ASSERT_EQ(c.status, 0) << c.err;
    const json j = json::parse(read_text(cj));
    ASSERT_EQ(j["points"].size(), 2u);
    EXPECT_EQ(j["points"][0]["moved"]["timing.average_from_s"], 225.0);  // 450/600 of 300 s
    EXPECT_EQ(j["points"][1]["average_from_s"], 450.0);
    EXPECT_TRUE(j["paired"].get<bool>());
    const CliRun m = run_cli("montecarlo " + kMc +
                                 " --runs 5 --seed 2 --threads 2 --method "
                                 "kalman -q --json '" +
                                 mj + "'",
                             tmp);
    ASSERT_EQ(m.status, 0) << m.err;
    const json mc = json::parse(read_text(mj));
    const auto& k = j["points"][1]["methods"]["kalman"];
    EXPECT_EQ(k["heading_arcmin"]["std"], mc["errors_ned"]["heading_arcmin"]["std"]);
    EXPECT_EQ(k["errors"]["alpha_y_arcmin"]["std"], mc["errors"]["alpha_y_arcmin"]["std"]);
    // (json's const operator[] on a missing key is an assertion: ask with contains() first)
    ASSERT_TRUE(k.contains("heading_arcmin") && k["heading_arcmin"].contains("predicted_std"));
    // kalman's own prediction (its covariance on the nominal scenario), as montecarlo gives it:
    // the seed's α -> NED map is a signed permutation, heading = α_y
    EXPECT_EQ(k["prediction_source"], "method covariance");
    const double want = mc["predicted_std"]["alpha_y_arcmin"].get<double>();
    EXPECT_NEAR(k["heading_arcmin"]["predicted_std"].get<double>(), want, 1e-9 * want);
    // i0's own: its fit's noise model (the campaign's scenario has no random errors: σ 0)
    EXPECT_EQ(j["points"][1]["methods"]["i0"]["prediction_source"], "method noise model");
    EXPECT_FALSE(j["points"][1]["methods"]["i0"]["heading_arcmin"]["predicted_std"].is_null());
    EXPECT_FALSE(
        j["points"][1]["methods"]["luenberger"]["heading_arcmin"]["predicted_std"].is_null());
    // a refusal: --set without --runs
    EXPECT_EQ(run_cli("compare " + kMc + " --set timing.duration_s=300", tmp).status, 2);
}

TEST(PairedCompare, SweepZipPairsTheKeys) {
    TempDir tmp;
    const std::string out = tmp / "sweep.json";
    const CliRun r = run_cli("sweep '" + kSource +
                                 "/scenarios/seed.toml' --zip --set "
                                 "timing.duration_s=300,600 --set timing.average_from_s=200,500 -q "
                                 "--json '" +
                                 out + "'",
                             tmp);
    ASSERT_EQ(r.status, 0) << r.err;
    const json j = json::parse(read_text(out));
    ASSERT_EQ(j["points_total"], 2);
    EXPECT_EQ(j["points"][1]["set"]["timing.duration_s"], 600.0);
    EXPECT_EQ(j["points"][1]["set"]["timing.average_from_s"], 500.0);
    EXPECT_FALSE(j["points"][0].contains("moved"));  // given, not moved
    const CliRun bad = run_cli("sweep '" + kSource +
                                   "/scenarios/seed.toml' --zip --set "
                                   "timing.duration_s=300,600 --set site.latitude_deg=10",
                               tmp);
    EXPECT_EQ(bad.status, 2);
    EXPECT_NE(bad.err.find("expected as many values in every --set"), std::string::npos);
}
