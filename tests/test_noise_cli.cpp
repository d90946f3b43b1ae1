// `sinsalign noise LOG` and `init --noise-from LOG` (issue 24): on logs written by `simulate
// --raw` from a static scenario with known random errors, the JSON's keys against the truth of
// the scenario, the counts and increments formats against each other, the refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.hpp"

using namespace sinsalign::testing;
using nlohmann::json;

namespace {

// A static scenario (no disturbance) of 30 min at 100 Hz: white noise 0.1 °/√h, 0.03 m/s/√h,
// Gauss-Markov 3 °/h and 3e-4 m/s² with τ = 10 s (180 τ), fine pulse weights.
const char* kStatic = R"([site]
latitude_deg = 45.0
azimuth_deg = 30.0
[body]
alpha0_deg = [2.0, 10.0, 47.0]
[accel]
bias_mps2 = [1e-3, 1e-3, 1e-3]
scale_error = [1e-4, 1e-4, 1e-4]
quantum_mps = 1e-7
disturbance_mps2 = [0.0, 0.0, 0.0]
vrw_mps_rth = 0.03
bias_instability_mps2 = 3e-4
bias_correlation_s = 10.0
[gyro]
drift_degph = [0.05, 0.05, 0.05]
scale_error = [1e-4, 1e-4, 1e-4]
quantum_arcsec = 1e-4
disturbance_degph = [0.0, 0.0, 0.0]
arw_deg_rth = 0.1
bias_instability_degph = 3.0
bias_correlation_s = 10.0
[disturbance]
frequency_hz = 0.25
phase_deg = [0.0, 0.0, 0.0]
[timing]
t1_s = 0.01
t_s = 0.05
duration_s = 1800.0
average_from_s = 1350.0
)";

struct Logs {
    TempDir tmp;
    std::string toml, counts, increments;
    Logs() {
        toml = tmp / "static.toml";
        std::ofstream(toml) << kStatic;
        counts = tmp / "static_counts.csv";
        increments = tmp / "static_inc.csv";
        EXPECT_EQ(run_cli("simulate '" + toml + "' --seed 4 --raw '" + counts + "'", tmp).status,
                  0);
        EXPECT_EQ(run_cli("simulate '" + toml + "' --seed 4 --raw '" + increments +
                              "' --raw-format increments",
                          tmp)
                      .status,
                  0);
    }
    json noise(const std::string& log, const std::string& extra = "") {
        const std::string out = tmp / "noise.json";
        const CliRun r = run_cli("noise '" + log + "' -q --json '" + out + "' " + extra, tmp);
        EXPECT_EQ(r.status, 0) << r.err;
        return json::parse(read_text(out));
    }
};

}  // namespace

TEST(NoiseCli, RecoversTheScenariosNoiseInItsUnits) {
    Logs l;
    const json j = l.noise(l.increments);
    EXPECT_EQ(j["command"], "noise");
    EXPECT_EQ(j["ticks"], 180000);
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(j["gyro"]["arw_deg_rth"][i].get<double>(), 0.1, 0.005) << i;
        EXPECT_NEAR(j["accel"]["vrw_mps_rth"][i].get<double>(), 0.03, 0.0015) << i;
        EXPECT_NEAR(j["gyro"]["bias_instability_degph"][i].get<double>(), 3.0, 0.6) << i;
        EXPECT_NEAR(j["accel"]["bias_instability_mps2"][i].get<double>(), 3e-4, 0.6e-4) << i;
        EXPECT_GT(j["gyro"]["arw_sigma_deg_rth"][i].get<double>(), 0.0);
    }
    EXPECT_EQ(j["gyro"]["curves"]["tau_s"].size(), j["gyro"]["curves"]["adev"]["x"].size());
    EXPECT_NEAR(j["gyro"]["pulse_weight_arcsec"][0].get<double>(), 1e-4, 1e-12);
    EXPECT_EQ(j["pulse_weight_source"], "metadata");
    EXPECT_TRUE(j["warnings"].empty());
    // the [kalman] assumptions: the largest axis of each triad
    double arw = 0;
    for (int i = 0; i < 3; ++i) arw = std::max(arw, j["gyro"]["arw_deg_rth"][i].get<double>());
    EXPECT_EQ(j["kalman"]["gyro_arw_deg_rth"].get<double>(), arw);
}

TEST(NoiseCli, CountsAndIncrementsGiveTheSameNumbers) {
    Logs l;
    const json a = l.noise(l.counts), b = l.noise(l.increments);
    EXPECT_EQ(a["format"], "counts");
    EXPECT_EQ(a["gyro"].dump(), b["gyro"].dump());
    EXPECT_EQ(a["accel"].dump(), b["accel"].dump());
}

TEST(NoiseCli, AWindowIsTheSameAsTheRecordCutThere) {
    Logs l;
    const json w = l.noise(l.increments, "--from 600 --to 1200");
    EXPECT_EQ(w["ticks"], 60000);
    EXPECT_EQ(w["window"]["from_s"], 600.0);
    EXPECT_EQ(w["window"]["to_s"], 1200.0);
    // a shorter record: larger σ of the white noise
    const json f = l.noise(l.increments);
    EXPECT_GT(w["gyro"]["arw_sigma_deg_rth"][0].get<double>(),
              f["gyro"]["arw_sigma_deg_rth"][0].get<double>());
}

TEST(NoiseCli, RefusesWhatItCannotMeasure) {
    Logs l;
    const CliRun beyond = run_cli("noise '" + l.increments + "' --to 2000", l.tmp);
    EXPECT_EQ(beyond.status, 2);
    EXPECT_NE(beyond.err.find("--to 2000 s is beyond the record's end at 1800 s"),
              std::string::npos)
        << beyond.err;
    EXPECT_EQ(run_cli("noise '" + l.increments + "' --from 100 --to 50", l.tmp).status, 2);
    // an imu-text log has no period of its own
    const std::string txt = l.tmp / "rows.txt";
    std::ofstream(txt) << "0.01 0 0 0 0 0 9.8\n0.02 0 0 0 0 0 9.8\n";
    const CliRun no_t1 = run_cli("noise '" + txt + "' --data-format imu-text", l.tmp);
    EXPECT_EQ(no_t1.status, 2);
    EXPECT_NE(no_t1.err.find("the sampling period is unknown"), std::string::npos) << no_t1.err;
    EXPECT_EQ(l.tmp.entries().size(), 4u) << "no output written";  // the scenario, two logs, txt
}

TEST(NoiseCli, WindowAutoFindsTheStaticStretch) {
    // the first 300 s of the record sway about x (added to the gyro x increments): a
    // whole-record fit sees the motion; --window auto takes the static rest, as
    // align --window auto would, and finds the scenario's ARW there
    Logs l;
    std::istringstream in(read_text(l.increments));
    std::ostringstream out;
    std::string line;
    int data = -1;  // -1: before the header
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#' || data < 0) {
            if (!line.empty() && line[0] != '#') data = 0;
            out << line << '\n';
            continue;
        }
        ++data;
        if (data <= 30000) {  // 300 s at 100 Hz
            std::vector<std::string> f;
            std::stringstream ls(line);
            for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
            char v[64];
            // a sway of 2 deg/s amplitude at 0.5 Hz: 0.64 deg of turn
            const double rate = 2.0 * 0.01745329 * std::sin(3.14159265 * data * 0.01);
            std::snprintf(v, sizeof v, "%.17g", std::stod(f[1]) + rate * 0.01);
            f[1] = v;
            line = f[0];
            for (std::size_t i = 1; i < f.size(); ++i) line += "," + f[i];
        }
        out << line << '\n';
    }
    const std::string moved = l.tmp / "moved_inc.csv";
    std::ofstream(moved) << out.str();
    const json whole = l.noise(moved);
    EXPECT_FALSE(whole["warnings"].empty());  // the turn spoils the whole-record fit
    const json w = l.noise(moved, "--window auto --config '" + l.toml + "'");
    EXPECT_EQ(w["window"]["chosen"], "auto");
    EXPECT_GE(w["window"]["from_s"].get<double>(), 300.0);
    EXPECT_LE(w["window"]["from_s"].get<double>(), 310.0);
    EXPECT_NEAR(w["window"]["to_s"].get<double>(), 1800.0, 0.01);
    for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(w["gyro"]["arw_deg_rth"][i].get<double>(), 0.1, 0.006) << i;
    EXPECT_TRUE(w["warnings"].empty()) << w["warnings"].dump();
    // without the site the static checks have nothing to compare with
    const CliRun no_config = run_cli("noise '" + moved + "' --window auto", l.tmp);
    EXPECT_EQ(no_config.status, 2);
    EXPECT_NE(no_config.err.find("--window auto needs --config FILE"), std::string::npos)
        << no_config.err;
}

TEST(NoiseCli, InitWritesTheKalmanTableOfTheRecord) {
    Logs l;
    const std::string cfg = l.tmp / "cfg.toml";
    const CliRun r =
        run_cli("init --real-log --noise-from '" + l.increments + "' '" + cfg + "'", l.tmp);
    ASSERT_EQ(r.status, 0) << r.err;
    const std::string text = read_text(cfg);
    EXPECT_NE(text.find("[kalman]"), std::string::npos);
    EXPECT_EQ(run_cli("check '" + cfg + "'", l.tmp).status, 0);
    const json j = l.noise(l.increments);
    char want[64];
    std::snprintf(want, sizeof want, "gyro_arw_deg_rth = %.9g\n",
                  j["kalman"]["gyro_arw_deg_rth"].get<double>());
    EXPECT_NE(text.find(want), std::string::npos) << text;
    // an existing file is not overwritten without --force
    const CliRun again = run_cli("init --real-log '" + cfg + "'", l.tmp);
    EXPECT_EQ(again.status, 2);
    EXPECT_NE(again.err.find("refusing to overwrite"), std::string::npos);
    EXPECT_EQ(read_text(cfg), text);
    EXPECT_EQ(run_cli("init --real-log --force '" + cfg + "'", l.tmp).status, 0);
    EXPECT_EQ(read_text(cfg).find("[kalman]"), std::string::npos);
}

TEST(InitPresets, TheSetUpIsTheOneAskedFor) {
    TempDir tmp;
    const std::string pad = tmp / "pad.toml", res = tmp / "static.json";
    ASSERT_EQ(run_cli("init --imu tactical --latitude 28.5 --azimuth 90 --elevation 60 "
                      "--duration 300 '" +
                          pad + "'",
                      tmp)
                  .status,
              0);
    ASSERT_EQ(run_cli("align '" + pad + "' --static -q --json '" + res + "'", tmp).status, 0);
    const json j = json::parse(read_text(res));
    // the geodetic latitude back from the geocentric one: φ + μ, μ = 0.5 e² sin 2φ
    const double phi = j["site"]["latitude_deg"].get<double>() * M_PI / 180.0;
    EXPECT_NEAR((phi + 0.5 * 0.0066937 * std::sin(2.0 * phi)) * 180.0 / M_PI, 28.5, 1e-9);
    EXPECT_NEAR(j["truth"]["rocket_axis_deg"]["elevation"].get<double>(), 60.0, 1e-9);
    EXPECT_NEAR(j["truth"]["rocket_axis_deg"]["azimuth"].get<double>(), 90.0, 1e-9);
    const std::string text = read_text(pad);
    EXPECT_NE(text.find("arw_deg_rth = 0.1"), std::string::npos);
    EXPECT_NE(text.find("gyro_drift_sigma_degph = [1.0, 1.0, 1.0]"), std::string::npos);
    EXPECT_NE(text.find("duration_s = 300.0"), std::string::npos);
    EXPECT_NE(text.find("average_from_s = 225.0"), std::string::npos);
    const CliRun c = run_cli("check '" + pad + "'", tmp);
    EXPECT_EQ(c.status, 0) << c.err;
    // heading limit of a 1 °/h east drift spread at 28.5°: 1/(15.041 cos 28.5°) rad = 260.1′
    EXPECT_NE(c.out.find("heading 260.0"), std::string::npos) << c.out;
    for (const char* g : {"navigation", "industrial", "consumer"}) {
        const std::string f = tmp / (std::string(g) + ".toml");
        EXPECT_EQ(run_cli(std::string("init --imu ") + g + " '" + f + "'", tmp).status, 0) << g;
        EXPECT_EQ(run_cli("check '" + f + "'", tmp).status, 0) << g;
    }
    const CliRun low =
        run_cli("init --imu tactical --elevation 5 '" + (tmp / "low.toml") + "'", tmp);
    EXPECT_EQ(low.status, 2);
    EXPECT_NE(low.err.find("--elevation 5.0: must be in (10, 90] deg"), std::string::npos)
        << low.err;
}
