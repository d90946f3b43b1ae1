// The real log tests/data/lasergyro.imu (tests/data/lasergyro.NOTICE.md; issue 20): a
// navigation-grade ring-laser-gyro IMU on a parked vehicle, 100 Hz, 1847 s, in the PSINS
// toolbox's format. The tool's attitude of a static stretch is checked against an independent
// solution written here (a double-vector fit of the stretch's mean specific force and rate, from
// the file's counts read by this test's own few lines), not against the tool's own output; the
// windows, the mountings, the site's height, the time base and the units are checked on it.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.hpp"
#include "support/temp_dir.hpp"
#include "support/text.hpp"

namespace {

using sinsalign::testing::CliRun;
using sinsalign::testing::read_text;
using sinsalign::testing::run_cli;
using sinsalign::testing::source_file;
using sinsalign::testing::TempDir;

constexpr double kPi = 3.14159265358979323846;
constexpr double kArcminPerRad = 180.0 * 60.0 / kPi;

/// The log's rows: the k-th data row (k = 1, 2, ...) ends at t0 + k * interval; 6 counts each.
struct Log {
    double t0_s = 0.0, interval_s = 0.0, g_mps2 = 0.0, latitude_deg = 0.0;
    std::array<double, 6> scales{};
    std::vector<std::array<int, 6>> rows;
};

const Log& real_log() {
    static const Log log = [] {
        Log l;
        std::ifstream in(source_file("tests/data/lasergyro.imu"));
        std::string line;
        int header = 0;
        while (std::getline(in, line)) {
            if (line.empty() || line[0] == '%') continue;
            std::istringstream ss(line);
            if (header == 0) {
                ++header;  // attitude and velocity: not used
            } else if (header == 1) {
                double lon = 0.0, h = 0.0, ms = 0.0;
                ss >> l.latitude_deg >> lon >> h >> l.t0_s >> ms >> l.g_mps2;
                l.interval_s = ms * 1e-3;
                ++header;
            } else if (header == 2) {
                for (double& x : l.scales) ss >> x;
                ++header;
            } else {
                std::array<int, 6> r{};
                for (int& x : r) ss >> x;
                l.rows.push_back(r);
            }
        }
        return l;
    }();
    return log;
}

/// The double-vector (TRIAD) attitude of the IMU axes over the rows whose time stamps lie in
/// [from_s, to_s]: up is along the mean specific force, west along f x omega; NED.
Eigen::Matrix3d triad_ned_imu(double from_s, double to_s) {
    const Log& l = real_log();
    Eigen::Vector3d sum_g = Eigen::Vector3d::Zero(), sum_a = Eigen::Vector3d::Zero();
    long n = 0;
    for (std::size_t k = 0; k < l.rows.size(); ++k) {
        const double t = l.t0_s + static_cast<double>(k + 1) * l.interval_s;
        if (t < from_s - 1e-6 || t > to_s + 1e-6) continue;
        for (int i = 0; i < 3; ++i) {
            sum_g[i] += l.rows[k][i];
            sum_a[i] += l.rows[k][3 + i];
        }
        ++n;
    }
    EXPECT_GT(n, 1000);
    const double arcsec = kPi / (180.0 * 3600.0);
    Eigen::Vector3d w, f;  // the means (the durations cancel in the directions)
    for (int i = 0; i < 3; ++i) {
        w[i] = sum_g[i] * l.scales[i] * arcsec;
        f[i] = sum_a[i] * l.scales[3 + i] * 1e-6 * l.g_mps2;
    }
    const double phi = l.latitude_deg * kPi / 180.0;
    const Eigen::Vector3d up_ned(0.0, 0.0, -1.0), earth_ned(std::cos(phi), 0.0, -std::sin(phi));
    const auto frame = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
        Eigen::Matrix3d m;
        m.col(0) = a.normalized();
        m.col(1) = a.cross(b).normalized();
        m.col(2) = m.col(0).cross(m.col(1));
        return m;
    };
    return frame(up_ned, earth_ned) * frame(f, w).transpose();
}

Eigen::Matrix3d from_q(const nlohmann::json& q) {
    return Eigen::Quaterniond(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(),
                              q[3].get<double>())
        .toRotationMatrix();
}

double angle_arcmin(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
    return Eigen::AngleAxisd(a.transpose() * b).angle() * kArcminPerRad;
}

std::string quoted(const std::string& p) { return "'" + p + "'"; }

/// The configuration of the log (scenarios/lasergyro_config.toml) with its [imu] axes replaced.
std::string config_with_axes(const std::string& axes) {
    std::string t = read_text(source_file("scenarios/lasergyro_config.toml"));
    return sinsalign::testing::replace(t, "axes = [\"x\", \"z\", \"-y\"]", "axes = " + axes);
}

CliRun align(const TempDir& tmp, const std::string& config_path, const std::string& extra) {
    return run_cli("align " + quoted(config_path) + " --data " +
                       quoted(source_file("tests/data/lasergyro.imu")) +
                       " --data-format psins -q --json " + quoted(tmp / "out.json") + " " + extra,
                   tmp);
}

nlohmann::json out_json(const TempDir& tmp) {
    return nlohmann::json::parse(read_text(tmp / "out.json"));
}

const std::string kConfig = source_file("scenarios/lasergyro_config.toml");

}  // namespace

TEST(Lasergyro, StaticStretchesMatchTheIndependentSolution) {
    TempDir tmp;
    // S1 and S2 (docs/raw_log.md: the log's static stretches), each as given and checked on the
    // rows the tool reports it used
    for (const auto& [from, to] : {std::pair{544.0, 986.0}, std::pair{1018.0, 1524.0}}) {
        const CliRun r =
            align(tmp, kConfig, "--from " + std::to_string(from) + " --to " + std::to_string(to));
        ASSERT_EQ(r.status, 0) << r.err;
        const auto j = out_json(tmp);
        EXPECT_EQ(j["log_window"]["chosen"], "given");
        const double a = j["log_window"]["from_s"], b = j["log_window"]["to_s"];
        EXPECT_NEAR(a, from, 0.011);
        EXPECT_NEAR(b, to, 0.011);
        const Eigen::Matrix3d triad = triad_ned_imu(a, b);
        EXPECT_LT(angle_arcmin(from_q(j["analytic"]["q_ned_imu"]), triad), 0.05) << from;
        // the vehicle's heading is about 90.4-90.7 deg (the IMU's y forward, to the east)
        const double yaw = j["analytic"]["euler_ned_imu_deg"]["yaw"];
        EXPECT_NEAR(yaw, -179.4, 0.5) << "the IMU's x axis points south";
        // with the site's height the vertical accelerometer error is not the free-air term
        EXPECT_LT(std::abs(j["analytic"]["delta_ay0_mps2"].get<double>()), 3e-4);
    }
}

TEST(Lasergyro, AutoWindowIsALongStaticStretch) {
    TempDir tmp;
    const CliRun r = align(tmp, kConfig, "--window auto");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = out_json(tmp);
    EXPECT_EQ(j["log_window"]["chosen"], "auto");
    const double a = j["log_window"]["from_s"], b = j["log_window"]["to_s"];
    EXPECT_GE(b - a, 300.0);
    // inside S2 (1018-1524 s), the longest stretch free of the vehicle's turns
    EXPECT_GE(a, 1018.0);
    EXPECT_LE(b, 1524.0);
    EXPECT_EQ(j["log_window"]["rows"].get<long>(), std::lround((b - a) / 0.01) + 1);
    EXPECT_LT(angle_arcmin(from_q(j["analytic"]["q_ned_imu"]), triad_ned_imu(a, b)), 0.05);
    // the record's length set the timing: whole steps of T = 0.05 s
    EXPECT_NEAR(j["log_window"]["rows"].get<double>() * 0.01, b - a + 0.01, 1e-6);
}

TEST(Lasergyro, TheWholeLogIsRefusedUnlessForced) {
    TempDir tmp;
    const CliRun r = align(tmp, kConfig, "");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("--window auto"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(tmp / "out.json"));
    const CliRun forced = align(tmp, kConfig, "--force");
    EXPECT_EQ(forced.status, 0) << forced.err;
    EXPECT_NE(forced.err.find("aligned anyway (--force)"), std::string::npos);
    EXPECT_EQ(out_json(tmp)["log_window"]["chosen"], "whole");
}

TEST(Lasergyro, EveryMountingGivesTheSameImuAttitudeOrARefusalThatNamesOne) {
    TempDir tmp;
    const Eigen::Matrix3d triad = triad_ned_imu(544.0, 986.0);
    const char* names[3] = {"x", "y", "z"};
    int aligned = 0, refused = 0;
    for (int p = 0; p < 6; ++p) {
        std::array<int, 3> perm{0, 1, 2};
        for (int k = 0; k < p; ++k) std::next_permutation(perm.begin(), perm.end());
        for (int signs = 0; signs < 8; ++signs) {
            Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
            std::string axes = "[";
            for (int i = 0; i < 3; ++i) {
                const int s = (signs >> i) & 1 ? -1 : 1;
                m(i, perm[i]) = s;
                axes +=
                    std::string(i ? ", " : "") + "\"" + (s < 0 ? "-" : "") + names[perm[i]] + "\"";
            }
            axes += "]";
            if (m.determinant() < 0.0) continue;  // a reflection: refused by the reader
            const std::string cfg = tmp / "mounting.toml";
            std::ofstream(cfg) << config_with_axes(axes);
            const CliRun r = align(tmp, cfg, "--from 544 --to 986");
            if (r.status == 0) {
                ++aligned;
                const auto j = out_json(tmp);
                EXPECT_LT(angle_arcmin(from_q(j["analytic"]["q_ned_imu"]), triad), 0.05) << axes;
                for (const char* part : {"filter", "analytic"})
                    EXPECT_LT(angle_arcmin(from_q(j[part]["q_ned_imu"]), triad), 60.0)
                        << axes << " " << part;
            } else {
                ++refused;
                EXPECT_EQ(r.status, 2) << axes << r.err;
                EXPECT_NE(r.err.find("[imu] axes = ["), std::string::npos) << axes << r.err;
                EXPECT_NE(r.err.find("deg from up"), std::string::npos) << axes << r.err;
            }
            std::filesystem::remove(tmp / "out.json");
        }
    }
    EXPECT_EQ(aligned + refused, 24);
    // y1 up (tilts within 85 deg): the 4 mappings with IMU z on +y1; the other 20 refused (8 with
    // y1 down gave an attitude 180 deg off with exit 0 before, 12 with y1 horizontal gimbal lock)
    EXPECT_EQ(aligned, 4);
}

namespace {
/// The stretch S1 of the log as imu-text rows (time dtheta dv, IMU axes), the time stamps scaled
/// by `clock` and the gyro columns by `gyro_unit`.
std::string imu_text_of_s1(double clock, double gyro_unit) {
    const Log& l = real_log();
    const double arcsec = kPi / (180.0 * 3600.0);
    std::ostringstream os;
    os.precision(12);
    os << "# time dtheta_x dtheta_y dtheta_z dv_x dv_y dv_z\n";
    for (std::size_t k = 0; k < l.rows.size(); ++k) {
        const double t = l.t0_s + static_cast<double>(k + 1) * l.interval_s;
        if (t < 544.0 || t > 986.0) continue;
        os << t * clock;
        for (int i = 0; i < 3; ++i) os << ' ' << l.rows[k][i] * l.scales[i] * arcsec * gyro_unit;
        for (int i = 0; i < 3; ++i)
            os << ' ' << l.rows[k][3 + i] * l.scales[3 + i] * 1e-6 * l.g_mps2;
        os << '\n';
    }
    return os.str();
}
}  // namespace

TEST(Lasergyro, ATimeBaseOffAndAGyroInDegreesAreRefused) {
    TempDir tmp;
    const auto run = [&](double clock, double unit) {
        std::ofstream(tmp / "s1.txt") << imu_text_of_s1(clock, unit);
        return run_cli("align " + quoted(kConfig) + " --data " + quoted(tmp / "s1.txt") +
                           " --data-format imu-text -q --json " + quoted(tmp / "out.json"),
                       tmp);
    };
    const CliRun clean = run(1.0, 1.0);
    ASSERT_EQ(clean.status, 0) << clean.err;
    const auto j = out_json(tmp);
    EXPECT_LT(angle_arcmin(from_q(j["analytic"]["q_ned_imu"]),
                           triad_ned_imu(j["log_window"]["from_s"], j["log_window"]["to_s"])),
              0.05);
    std::filesystem::remove(tmp / "out.json");
    const CliRun slow = run(1.005, 1.0);  // 0.5 % off
    EXPECT_EQ(slow.status, 2);
    EXPECT_NE(slow.err.find("time stamps step by"), std::string::npos) << slow.err;
    const CliRun degrees = run(1.0, 180.0 / kPi);
    EXPECT_EQ(degrees.status, 2);
    EXPECT_NE(degrees.err.find("Earth rate"), std::string::npos) << degrees.err;
    EXPECT_FALSE(std::filesystem::exists(tmp / "out.json"));
}

TEST(Lasergyro, ASeaLevelGeocentricSiteIsRefusedForALogAt380m) {
    TempDir tmp;
    std::string t = read_text(kConfig);
    t = sinsalign::testing::replace(t, "geodetic_latitude_deg = 34.246048",
                                    "latitude_deg = 34.068080661710525");
    t = sinsalign::testing::replace(t, "height_m = 380.0", "");
    std::ofstream(tmp / "sea.toml") << t;
    const CliRun r = align(tmp, tmp / "sea.toml", "--window auto");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("height_m = 380"), std::string::npos) << r.err;
}

TEST(Lasergyro, CompareRunsEveryMethodOnTheLog) {
    TempDir tmp;
    const CliRun r =
        run_cli("compare " + quoted(kConfig) + " --data " +
                    quoted(source_file("tests/data/lasergyro.imu")) +
                    " --data-format psins --window auto -q --json " + quoted(tmp / "out.json"),
                tmp);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = out_json(tmp);
    const Eigen::Matrix3d triad = triad_ned_imu(j["log_window"]["from_s"].get<double>(),
                                                j["log_window"]["to_s"].get<double>());
    EXPECT_LT(angle_arcmin(from_q(j["analytic"]["q_ned_imu"]), triad), 0.05);
    for (const char* m : {"luenberger", "kalman", "i0", "i0kf"}) {
        ASSERT_TRUE(j["methods"].contains(m)) << m;
        // inside the heading noise of a 490 s record of this IMU (sigma about 8-14 arcmin)
        EXPECT_LT(angle_arcmin(from_q(j["methods"][m]["q_ned_imu"]), triad), 60.0) << m;
    }
}

TEST(Lasergyro, ALogOfTheEnvelopesSteepestTiltsIsNotTakenForAWrongMounting) {
    // |alpha_x| = |alpha_z| = 79 deg (inside the envelope's 80): y1 is 88 deg from up, yet the
    // seed's (17) holds; the mounting check judges the tilts of (17), not the angle from up
    TempDir tmp;
    std::string s = sinsalign::testing::short_seed();
    s = sinsalign::testing::replace(s, "alpha0_arcmin = [360.0, 540.0, 2820.0]",
                                    "alpha0_arcmin = [4740.0, 540.0, -4740.0]");
    std::ofstream(tmp / "steep.toml") << s;
    ASSERT_EQ(
        run_cli("simulate " + quoted(tmp / "steep.toml") + " --raw " + quoted(tmp / "steep.csv"),
                tmp)
            .status,
        0);
    const CliRun r =
        run_cli("align " + quoted(tmp / "steep.toml") + " --data " + quoted(tmp / "steep.csv") +
                    " -q --json " + quoted(tmp / "out.json"),
                tmp);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = out_json(tmp);
    // the level of the analytic solution is off by its methodical error alone, as (20)
    // predicts it from the accelerometer errors (2.15' and 0.21' at these tilts)
    for (int i : {0, 2}) {
        const double truth = i == 0 ? 4740.0 : -4740.0;
        EXPECT_NEAR(truth - j["analytic"]["beta_arcmin"][i].get<double>(),
                    j["analytic"]["method_error"]["alpha_formula_arcmin"][i].get<double>(), 0.01)
            << i;
    }
}

namespace {

/// The real log in its own format with each data row passed through edit(row index, counts):
/// the comment and header lines verbatim.
template <class Edit>
std::string psins_log_edited(Edit edit) {
    std::ifstream in(source_file("tests/data/lasergyro.imu"));
    std::ostringstream out;
    std::string line;
    int header = 0;
    std::size_t k = 0;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '%' || header < 3) {
            if (!line.empty() && line[0] != '%') ++header;
            out << line << '\n';
            continue;
        }
        std::istringstream ss(line);
        std::array<long long, 6> r{};
        for (auto& x : r) ss >> x;
        edit(k++, r);
        for (int i = 0; i < 6; ++i) out << (i ? " " : "") << r[static_cast<std::size_t>(i)];
        out << '\n';
    }
    return out.str();
}

}  // namespace

// Issue 21: a horizontal channel scaled by 2 or 10 (its counts doubled) moved the level by 25'
// to 191' with exit 0: |f| changes by 1e-4 g, the Earth rate's direction by less than the gyro
// noise resolves. Its readings are then all even (multiples of 10): the triad's other channels
// read single pulses, so the scale is refused with the channel named.
TEST(Lasergyro, AChannelScaledAgainstItsTriadIsRefusedByItsQuantization) {
    TempDir tmp;
    for (const auto& [column, k] :
         {std::pair{3, 2LL}, std::pair{4, 2LL}, std::pair{3, 10LL}, std::pair{1, 2LL}}) {
        std::ofstream(tmp / "scaled.imu")
            << psins_log_edited([&](std::size_t, std::array<long long, 6>& r) {
                   r[static_cast<std::size_t>(column)] *= k;
               });
        const CliRun r =
            run_cli("align " + quoted(kConfig) + " --data " + quoted(tmp / "scaled.imu") +
                        " --data-format psins --window auto -q --json " + quoted(tmp / "out.json"),
                    tmp);
        EXPECT_EQ(r.status, 2) << column << " x" << k << ": " << r.err;
        EXPECT_NE(r.err.find("whole multiple of " + std::to_string(k) + " pulses"),
                  std::string::npos)
            << r.err;
        EXPECT_NE(r.err.find(column < 3 ? "gyro" : "accelerometer"), std::string::npos) << r.err;
        EXPECT_FALSE(std::filesystem::exists(tmp / "out.json"));
    }
    // all three accelerometers doubled: a coarser quantization than the pulse weight says, and
    // |f| twice g: refused by gravity, not taken for one scaled channel
    std::ofstream(tmp / "all.imu")
        << psins_log_edited([](std::size_t, std::array<long long, 6>& r) {
               for (int i = 3; i < 6; ++i) r[static_cast<std::size_t>(i)] *= 2;
           });
    const CliRun all = run_cli("align " + quoted(kConfig) + " --data " + quoted(tmp / "all.imu") +
                                   " --data-format psins --window auto -q",
                               tmp);
    EXPECT_EQ(all.status, 2);
    EXPECT_EQ(all.err.find("whole multiple"), std::string::npos) << all.err;
    EXPECT_NE(all.err.find("mean specific force"), std::string::npos) << all.err;
}

// Issue 21: the record's last, open motion window (up to 10 s) was never compared with the one
// before it: a spike row there (1.2 m/s in one 10 ms row of a horizontal accelerometer) moved
// the roll by 0.035' (8 sigma of the record's noise) with exit 0. A tail of half a window or more
// is judged now.
TEST(Lasergyro, ASpikeInTheRecordsLastSecondsIsRefused) {
    TempDir tmp;
    const std::string window = " --from 1030.01 --to 1520";
    const auto run = [&](const std::string& log) {
        return run_cli("align " + quoted(kConfig) + " --data " + quoted(log) +
                           " --data-format psins -q" + window,
                       tmp);
    };
    const CliRun clean = run(source_file("tests/data/lasergyro.imu"));
    ASSERT_EQ(clean.status, 0) << clean.err;
    for (const std::size_t row : {151284u, 151784u}) {  // 7.2 s and 2.2 s before the end,
        // in the open window of 999 rows
        std::ofstream(tmp / "spike.imu")
            << psins_log_edited([&](std::size_t k, std::array<long long, 6>& r) {
                   if (k == row) r[4] = r[4] * 1000 + 1000;
               });
        const CliRun r = run(tmp / "spike.imu");
        EXPECT_EQ(r.status, 2) << row << ": " << r.err;
        EXPECT_NE(r.err.find("the specific force turns by"), std::string::npos) << r.err;
    }
}

// Issue 21: a spike row in the log's longest static stretch (gyro x1 100″ in one 10 ms row)
// broke it, and --window auto aligned another stretch, 3.6' off in pitch, with exit 0. A single
// corrupt tick is refused with its time and channel; the clean log passes (its worst isolated
// tick is 8.4 x the typical change, the threshold 50 x).
TEST(Lasergyro, AGlitchRowIsRefusedByTheAutoWindowNotWalkedAround) {
    TempDir tmp;
    std::ofstream(tmp / "glitch.imu")
        << psins_log_edited([](std::size_t k, std::array<long long, 6>& r) {
               if (k == 140478) r[0] = r[0] * 1000 + 1000;
           });
    const CliRun r = align(tmp, kConfig, "--window auto");
    ASSERT_EQ(r.status, 0) << r.err;  // the clean log
    const CliRun g = run_cli("align " + quoted(kConfig) + " --data " + quoted(tmp / "glitch.imu") +
                                 " --data-format psins --window auto -q",
                             tmp);
    EXPECT_EQ(g.status, 2);
    EXPECT_NE(g.err.find("a glitch at log time 1404.790 s"), std::string::npos) << g.err;
    EXPECT_NE(g.err.find("gyro x1"), std::string::npos) << g.err;
    const CliRun noise = run_cli("noise " + quoted(tmp / "glitch.imu") + " --config " +
                                     quoted(kConfig) + " --window auto -q",
                                 tmp);
    EXPECT_EQ(noise.status, 2) << noise.err;
    EXPECT_NE(noise.err.find("a glitch at log time"), std::string::npos) << noise.err;
    const CliRun forced =
        run_cli("align " + quoted(kConfig) + " --data " + quoted(tmp / "glitch.imu") +
                    " --data-format psins --window auto -q --force",
                tmp);
    EXPECT_EQ(forced.status, 0) << forced.err;
}
