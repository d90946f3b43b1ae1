// Real logs (issue 13, docs/raw_log.md, docs/scenario.md): a configuration without truth aligns a
// log; a log's metadata and physics are checked against the site (a log of 45° aligned with a
// file saying 62° is refused, naming the latitude); motion during the record is flagged with its
// time; a foreign IMU's text log (other axes, GPS time, jitter, 200 Hz) gives the native log's
// estimate.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "envelope.hpp"
#include "io/log_checks.hpp"
#include "io/report.hpp"
#include "io/scenario_toml.hpp"
#include "io/sensor_log.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/estimator/log_checks.hpp"
#include "support/cli.hpp"
#include "support/temp_dir.hpp"

using namespace sinsalign;
using namespace sinsalign::units;
using io::LogFormat;
using namespace sinsalign::testing;  // tests/support
namespace fs = std::filesystem;

namespace {

std::string source(const std::string& rel) { return std::string(SINSALIGN_SOURCE_DIR) + "/" + rel; }

void write_text(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
    const auto p = s.find(from);
    EXPECT_NE(p, std::string::npos) << from;
    if (p != std::string::npos) s.replace(p, from.size(), to);
    return s;
}

/// Drops every line that starts with `prefix`.
std::string drop_lines(const std::string& text, const std::string& prefix) {
    std::istringstream in(text);
    std::string out, l;
    while (std::getline(in, l))
        if (l.rfind(prefix, 0) != 0) out += l + "\n";
    return out;
}

std::string shortest(double v) {
    char buf[32];
    return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

/// Every data row of a log with its columns a and b (1-based after t_s: 1-3 gyros, 4-6
/// accelerometers) swapped, or column a negated when b == 0.
std::string remap_columns(const std::string& text, int a, int b) {
    std::istringstream in(text);
    std::ostringstream out;
    std::string line;
    while (std::getline(in, line)) {
        if (!line.empty() && line[0] != '#' && line[0] != 't') {
            std::vector<std::string> f;
            std::stringstream ss(line);
            for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
            const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
            if (b > 0)
                std::swap(f[ua], f[ub]);
            else
                f[ua] = shortest(-std::stod(f[ua]));
            line = f[0];
            for (std::size_t i = 1; i < f.size(); ++i) line += "," + f[i];
        }
        out << line << '\n';
    }
    return out.str();
}

/// What `align --data` says when it refuses `path` aligned with `config`; a failure naming
/// `aligned` (and an empty message) when it aligns it.
std::string refusal_of(const Scenario& config, const std::string& path,
                       const std::string& aligned) {
    try {
        io::align_from_log(config, path, LogFormat::automatic);
    } catch (const io::InputError& e) {
        return e.what();
    }
    ADD_FAILURE() << aligned;
    return "";
}

/// The seed's case cut to `duration` s (the window (42) the last quarter).
Scenario seed_of(double duration) {
    Scenario s = io::load_scenario(source("scenarios/seed.toml"));
    s.timing.duration_s = duration;
    s.timing.average_from_s = 0.75 * duration;
    return s;
}

struct Row {
    double t;
    Array6 inc;
};

/// The rows of an increments log (the header and comments skipped).
std::vector<Row> read_increments(const std::string& path, const Scenario& s) {
    io::LogSpec spec;
    spec.format = LogFormat::increments;
    spec.t1_s = s.timing.sample_period_s;
    io::LogTicks r(path, spec);
    std::vector<Row> rows;
    rows.reserve(static_cast<std::size_t>(s.timing.ticks_t1()));
    io::LogTick t;
    while (r.next(t)) rows.push_back({t.time_s, t.increment});
    return rows;
}

/// Writes rows as an increments log (the native format) with the writer's metadata of `s`.
void write_increments(const std::string& path, const Scenario& s, const std::vector<Row>& rows) {
    std::ostringstream head;
    { io::LogWriter w(head, LogFormat::increments, s, "test"); }
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << head.str();
    for (const Row& r : rows) {
        out << shortest(r.t);
        for (int i = 0; i < 6; ++i) out << ',' << shortest(r.inc[i]);
        out << '\n';
    }
}

/// The imu-text form of native rows: IMU axes by `m` (body i = sign_i imu[axis_i]), GPS time
/// from t0 with a deterministic jitter of up to `jitter` T1, separated by `sep`.
void write_imu_text(const std::string& path, const std::vector<Row>& rows, const ImuAxes& m,
                    double t1, double t0, double jitter, bool rates, const char* sep = " ") {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << "# a foreign IMU: time dtheta_xyz dv_xyz, IMU axes\n";
    std::uint64_t x = 88172645463325252ULL;
    long n = 0;
    for (const Row& r : rows) {
        ++n;
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        const double u = static_cast<double>(x >> 11) / 9007199254740992.0 - 0.5;  // [-0.5, 0.5)
        const double t = t0 + static_cast<double>(n) * t1 + 2.0 * jitter * u * t1;
        double imu[6];
        for (int i = 0; i < 3; ++i) {
            const auto k = static_cast<std::size_t>(i);
            imu[m.axis[k]] = m.sign[k] * r.inc[i];
            imu[3 + m.axis[k]] = m.sign[k] * r.inc[3 + i];
        }
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.6f", t);
        out << buf;
        for (double v : imu) out << sep << shortest(rates ? v / t1 : v);
        out << '\n';
    }
}

ImuAxes foreign_axes() {  // body x1 = -imu y, y1 = imu x, z1 = imu z
    ImuAxes m;
    m.axis = {1, 0, 2};
    m.sign = {-1, 1, 1};
    m.present = true;
    return m;
}

double arcmin(double rad) { return rad / kRadPerArcmin; }

// --- the command line ---------------------------------------------------------------------------

}  // namespace

// --- 1. a configuration without truth ----------------------------------------------------------

TEST(Configuration, TruthKeysAreAllOrNothing) {
    const std::string config = read_text(source("scenarios/real_log_config.toml"));
    const Scenario c = io::parse_scenario(config, "c.toml");
    EXPECT_FALSE(c.has_truth);
    EXPECT_TRUE(io::load_scenario(source("scenarios/seed.toml")).has_truth);
    // some truth keys: refused, naming the missing ones
    try {
        io::parse_scenario(config + "\n[body]\nalpha0_deg = [6, 9, 47]\n", "c.toml");
        ADD_FAILURE() << "accepted a partial truth";
    } catch (const io::InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("missing key 'accel.bias_mps2'"), std::string::npos) << m;
        EXPECT_NE(m.find("missing table [disturbance]"), std::string::npos) << m;
        EXPECT_NE(m.find("the truth keys are all or nothing"), std::string::npos) << m;
        EXPECT_NE(m.find("gyro.drift_degph"), std::string::npos) << m;
    }
    // a seed without its gyro drift
    const std::string seed = read_text(source("scenarios/seed.toml"));
    try {
        io::parse_scenario(replace(seed, "drift_degph = [0.134, 0.134, 0.134]", ""), "s.toml");
        ADD_FAILURE() << "accepted a seed without drifts";
    } catch (const io::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("missing: gyro.drift_degph"), std::string::npos)
            << e.what();
    }
    // [sway] is truth too
    EXPECT_THROW(io::parse_scenario(config + "\n[sway]\nfrequency_hz = 1\n", "c.toml"),
                 io::InputError);
}

TEST(Configuration, AlphaInDegreesOrArcminExactlyOne) {
    const std::string seed = read_text(source("scenarios/seed.toml"));
    const std::string line = "alpha0_arcmin = [360.0, 540.0, 2820.0]";
    const Scenario a = io::parse_scenario(seed, "s.toml");
    const Scenario d = io::parse_scenario(replace(seed, line, "alpha0_deg = [6, 9, 47]"), "s.toml");
    EXPECT_LT((a.alpha0_rad - d.alpha0_rad).norm(), 1e-15);
    try {
        io::parse_scenario(replace(seed, line, line + "\nalpha0_deg = [6, 9, 47]"), "s.toml");
        ADD_FAILURE();
    } catch (const io::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("give exactly one of them"), std::string::npos)
            << e.what();
    }
    try {
        io::parse_scenario(replace(seed, line, ""), "s.toml");
        ADD_FAILURE();
    } catch (const io::InputError& e) {
        EXPECT_NE(
            std::string(e.what()).find("missing key 'body.alpha0_arcmin' or 'body.alpha0_deg'"),
            std::string::npos)
            << e.what();
    }
    try {  // the envelope in the file's unit
        io::parse_scenario(replace(seed, line, "alpha0_deg = [6, 9, 85]"), "s.toml");
        ADD_FAILURE();
    } catch (const io::InputError& e) {
        EXPECT_NE(std::string(e.what()).find("body.alpha0_deg[2] = 85 deg = 5100 arcmin"),
                  std::string::npos)
            << e.what();
    }
}

TEST(Configuration, AlignsALogWithoutTruth) {
    TempDir tmp;
    const Scenario seed = seed_of(120.0);
    const std::string log = tmp.path("seed.csv");
    const AlignmentRun sim = io::write_raw_log(seed, "seed", log, LogFormat::counts);
    std::string config = read_text(source("scenarios/real_log_config.toml"));
    config = replace(config, "duration_s = 600.0", "duration_s = 120.0");
    config = replace(config, "average_from_s = 450.0", "average_from_s = 90.0");
    const std::string cfg = tmp.path("config.toml");
    write_text(cfg, config);
    const Scenario c = io::load_scenario(cfg);
    ASSERT_FALSE(c.has_truth);
    io::LogReport rep;
    const AlignmentRun run = io::align_from_log(c, log, io::LogOptions{}, {}, &rep);
    // the estimator sees only the configuration: the same estimate as with the seed's truth
    EXPECT_EQ(run.filter.alpha_rad, sim.filter.alpha_rad);
    EXPECT_EQ(run.filter.eps3_radps, sim.filter.eps3_radps);
    // analytic: the solution of the log's own means
    const AnalyticSolution a = analytic_alignment(c.site(), rep.checks.mean_specific_force_mps2,
                                                  rep.checks.mean_rate_radps);
    EXPECT_EQ(run.analytic.beta_rad, a.beta_rad);
    // ... which are the true means to the pulse quantization: one 0.1" pulse over 120 s is
    // 8e-4 deg/h, 0.27' of azimuth through (26)
    EXPECT_LT(
        arcmin((run.analytic.beta_rad - static_run(seed).analytic.beta_rad).cwiseAbs().maxCoeff()),
        0.3);
    const auto j = io::alignment_json(c, run, true);
    EXPECT_FALSE(j.contains("truth"));
    EXPECT_FALSE(j["filter"].contains("minus_truth"));
    EXPECT_FALSE(j["analytic"].contains("method_error"));
    EXPECT_TRUE(j["filter"].contains("minus_analytic"));
    std::ostringstream table;
    io::print_table(table, c, run, true);
    EXPECT_EQ(table.str().find("alpha(0)"), std::string::npos);
    EXPECT_NE(table.str().find("alpha^ (44)"), std::string::npos);

    // the command line: align works, the simulating commands refuse
    const std::string js = tmp.path("out.json");
    CliRun e = run_cli("align '" + cfg + "' --data '" + log + "' --json '" + js + "'", tmp);
    ASSERT_EQ(e.status, 0) << e.err;
    const auto out = nlohmann::json::parse(read_text(js));
    EXPECT_FALSE(out.contains("truth"));
    EXPECT_FALSE(out["filter"].contains("minus_truth"));
    EXPECT_TRUE(out.contains("log_checks"));
    EXPECT_NE(e.out.find("alpha^ (44)"), std::string::npos);
    for (const std::string& cmd :
         {"simulate '" + cfg + "' --csv '" + tmp.path("x.csv") + "'",
          "montecarlo '" + cfg + "' --runs 2 --seed 1", "fly '" + cfg + "' --data '" + log + "'",
          "align '" + cfg + "'"}) {
        e = run_cli(cmd, tmp);
        EXPECT_EQ(e.status, 2) << cmd;
        EXPECT_NE(e.err.find("a configuration without truth"), std::string::npos) << e.err;
    }
}

// --- 2. metadata and physics -------------------------------------------------------------------

TEST(LogChecks, LogOfAnotherLatitudeIsRefusedNamingTheLatitude) {
    TempDir tmp;
    const Scenario seed = seed_of(600.0);  // recorded at 45°
    const std::string log = tmp.path("seed.csv");
    io::write_raw_log(seed, "seed", log, LogFormat::increments);
    Scenario at62 = seed;
    at62.latitude_rad = deg_to_rad(62.0);
    // the metadata names it first
    {
        const std::string m = refusal_of(at62, log, "aligned a 45 deg log at 62 deg");
        EXPECT_NE(m.find("latitude_deg = 45: the scenario's site.latitude_deg = 62 deg"),
                  std::string::npos)
            << m;
        EXPECT_NE(m.find("--force"), std::string::npos) << m;
    }
    // without metadata (renamed, stripped) the physics does
    const std::string bare = tmp.path("bare.csv");
    write_text(bare, drop_lines(read_text(log), "# latitude_deg"));
    {
        const std::string m = refusal_of(at62, bare, "aligned a 45 deg log at 62 deg");
        EXPECT_NE(m.find("gives latitude 45."), std::string::npos) << m;
        EXPECT_NE(m.find("site.latitude_deg = 62"), std::string::npos) << m;
    }
    // the right latitude passes quietly; the measured latitude is close to 45°
    io::LogReport rep;
    io::align_from_log(seed, bare, io::LogOptions{}, {}, &rep);
    EXPECT_TRUE(rep.warnings.empty()) << rep.warnings.front();
    EXPECT_NEAR(rad_to_deg(rep.checks.latitude_measured_rad), 45.0, 1.0);
    EXPECT_NEAR(rep.checks.specific_force_norm_mps2, rep.checks.site_g_mps2, 0.01);
    EXPECT_TRUE(rep.checks.latitude_conclusive);
    RecordProperty("measured_latitude_deg", shortest(rad_to_deg(rep.checks.latitude_measured_rad)));

    // the command line: exit 2 naming both values; --force: exit 0 and a warning
    const std::string js = tmp.path("x.json");
    const std::string cfg = tmp.path("at62.toml");
    write_text(cfg, replace(read_text(source("scenarios/seed.toml")), "latitude_deg = 45.0",
                            "latitude_deg = 62.0"));
    CliRun e = run_cli("align '" + cfg + "' -q --data '" + log + "' --json '" + js + "'", tmp);
    EXPECT_EQ(e.status, 2);
    EXPECT_NE(e.err.find("latitude_deg = 45"), std::string::npos) << e.err;
    EXPECT_NE(e.err.find("62"), std::string::npos) << e.err;
    EXPECT_FALSE(fs::exists(js));
    e = run_cli("align '" + cfg + "' -q --data '" + bare + "' --json '" + js + "'", tmp);
    EXPECT_EQ(e.status, 2);
    EXPECT_NE(e.err.find("gives latitude 45."), std::string::npos) << e.err;
    e = run_cli("align '" + cfg + "' -q --force --data '" + log + "' --json '" + js + "'", tmp);
    EXPECT_EQ(e.status, 0) << e.err;
    EXPECT_NE(e.err.find("warning"), std::string::npos) << e.err;
    EXPECT_NE(e.err.find("gives latitude 45."), std::string::npos) << e.err;
    const auto j = nlohmann::json::parse(read_text(js));
    EXPECT_EQ(j["log_checks"]["findings"][0]["code"], "latitude");
}

TEST(LogChecks, PulseWeightsAndSiteInTheMetadata) {
    TempDir tmp;
    const Scenario s = seed_of(20.0);
    const std::string log = tmp.path("log.csv");
    io::write_raw_log(s, "renamed.toml", log, LogFormat::counts);
    const std::string text = read_text(log);
    EXPECT_NE(text.find("# latitude_deg = 45\n"), std::string::npos);
    EXPECT_NE(text.find("# azimuth_deg = 45\n"), std::string::npos);
    Scenario other = s;
    other.azimuth_rad = deg_to_rad(-30.0);
    {
        const std::string m = refusal_of(other, log, "aligned a log of azimuth 45 at -30");
        EXPECT_NE(m.find("azimuth_deg = 45: the scenario's site.azimuth_deg = -30"),
                  std::string::npos)
            << m;
    }
    io::LogOptions force;
    force.force = true;
    io::LogReport rep;
    EXPECT_NO_THROW(io::align_from_log(other, log, force, {}, &rep));
    ASSERT_FALSE(rep.warnings.empty());
    EXPECT_NE(rep.warnings[0].find("aligned anyway (--force)"), std::string::npos);
    // 405 deg is the same azimuth as 45
    other.azimuth_rad = deg_to_rad(405.0);
    EXPECT_NO_THROW(io::align_from_log(other, log, LogFormat::automatic));
}

TEST(LogChecks, WrongGravityIsRefused) {
    // a log read with half the pulse weight (an increments log of another scale): |f| = g / 2
    TempDir tmp;
    const Scenario s = seed_of(60.0);
    const std::string log = tmp.path("log.csv");
    io::write_raw_log(s, "x", log, LogFormat::increments);
    std::vector<Row> rows = read_increments(log, s);
    for (Row& r : rows) r.inc.tail<3>() *= 0.5;
    const std::string half = tmp.path("half.csv");
    write_increments(half, s, rows);
    const std::string m = refusal_of(s, half, "aligned a log of halved accelerometers");
    EXPECT_NE(m.find("mean specific force |f| = 4.9"), std::string::npos) << m;
}

TEST(LogChecks, BumpedLogIsFlaggedWithItsTime) {
    // The seed's 600 s; at 300 s the launcher turns by 30" about a skew axis in 0.5 s (a ramp)
    // and stays there: the increments of the ticks after it are those of the turned body.
    TempDir tmp;
    const Scenario s = seed_of(600.0);
    const std::string log = tmp.path("log.csv");
    io::write_raw_log(s, "x", log, LogFormat::increments);
    std::vector<Row> rows = read_increments(log, s);
    const Vec3 axis = Vec3(1.0, -2.0, 0.5).normalized();
    const double turn = arcsec_to_rad(30.0), t_bump = 300.0, ramp = 0.5,
                 t1 = s.timing.sample_period_s;
    for (std::size_t n = 0; n < rows.size(); ++n) {
        const double t = static_cast<double>(n + 1) * t1;  // end of the tick
        if (t <= t_bump) continue;
        const double share = std::min(1.0, (t - t_bump) / ramp);
        const double share_before = std::min(1.0, std::max(0.0, (t - t1 - t_bump) / ramp));
        // body after = body before turned by R(share): vectors in it are R^T v
        const Quat q = from_rotation_vector(axis * (turn * share));
        const Vec3 dtheta =
            to_turned(q, Vec3(rows[n].inc.head<3>())) + axis * (turn * (share - share_before));
        const Vec3 dv = to_turned(q, Vec3(rows[n].inc.tail<3>()));
        rows[n].inc.head<3>() = dtheta.array();
        rows[n].inc.tail<3>() = dv.array();
    }
    const std::string bumped = tmp.path("bumped.csv");
    write_increments(bumped, s, rows);

    io::LogReport clean, bump;
    io::align_from_log(s, log, io::LogOptions{}, {}, &clean);
    for (const LogFinding& f : clean.checks.findings) ADD_FAILURE() << "clean log: " << f.message;
    io::align_from_log(s, bumped, io::LogOptions{}, {}, &bump);
    ASSERT_EQ(bump.checks.findings.size(), 1u);
    const LogFinding& f = bump.checks.findings[0];
    EXPECT_EQ(f.code, "turn");
    EXPECT_EQ(f.severity, Severity::warning);
    EXPECT_NEAR(f.t_s, 300.25, 1.0) << f.message;
    EXPECT_NEAR(f.value, 30.0, 3.0) << f.message;
    ASSERT_EQ(bump.warnings.size(), 1u);
    EXPECT_NE(bump.warnings[0].find("at t = 300."), std::string::npos) << bump.warnings[0];
    RecordProperty("bump_t_s", shortest(f.t_s));
    RecordProperty("bump_arcsec", shortest(f.value));
    RecordProperty("clean_turn_median_arcsec", shortest(clean.checks.turn_median_arcsec));
    RecordProperty(
        "clean_turn_max_arcsec",
        shortest(io::log_checks_json(s, clean)["motion"]["largest_turn_arcsec"].get<double>()));
    std::printf("bumped log: %s\n", f.message.c_str());
    std::printf("clean log: median turn %.3f arcsec, threshold %.1f\n",
                clean.checks.turn_median_arcsec, clean.checks.turn_threshold_arcsec);
}

// --- 3. imu-text --------------------------------------------------------------------------------

namespace {

/// Native increments log and its imu-text form of a scenario: both aligned, the estimates.
struct Pair {
    AlignmentRun native, foreign;
};

Pair native_and_imu_text(Scenario s, const TempDir& tmp, bool rates, const char* sep,
                         double t0 = 345600.0) {
    const std::string log = tmp.path("native.csv");
    io::write_raw_log(s, "x", log, LogFormat::increments);
    const std::vector<Row> rows = read_increments(log, s);
    const std::string txt = tmp.path("imu.txt");
    s.imu = foreign_axes();
    s.imu.rates = rates;
    write_imu_text(txt, rows, s.imu, s.timing.sample_period_s, t0, 0.004, rates, sep);
    Pair p;
    p.native = io::align_from_log(s, log, LogFormat::automatic);
    io::LogOptions o;
    o.format = LogFormat::imu_text;
    io::LogReport rep;
    p.foreign = io::align_from_log(s, txt, o, {}, &rep);
    EXPECT_NEAR(rep.first_time_s, t0 + s.timing.sample_period_s, 0.01 * s.timing.sample_period_s);
    for (const std::string& w : rep.warnings) ADD_FAILURE() << w;
    return p;
}

double max_alpha_diff_arcmin(const Pair& p) {
    return arcmin((p.native.filter.alpha_rad - p.foreign.filter.alpha_rad).cwiseAbs().maxCoeff());
}

}  // namespace

TEST(ImuText, ForeignAxesAndGpsTimeGiveTheNativeEstimate) {
    TempDir tmp;
    const Pair inc = native_and_imu_text(seed_of(120.0), tmp, false, " ");
    EXPECT_LE(max_alpha_diff_arcmin(inc), 1e-6);
    EXPECT_EQ(inc.native.filter.alpha_rad, inc.foreign.filter.alpha_rad);  // exact: negation only
    const Pair rates = native_and_imu_text(seed_of(120.0), tmp, true, ", ");
    EXPECT_LE(max_alpha_diff_arcmin(rates), 1e-6);
    EXPECT_LE(std::abs(radps_to_degph(rates.native.filter.eps3_radps.x() -
                                      rates.foreign.filter.eps3_radps.x())),
              1e-9);
    RecordProperty("increments_diff_arcmin", shortest(max_alpha_diff_arcmin(inc)));
    RecordProperty("rates_diff_arcmin", shortest(max_alpha_diff_arcmin(rates)));
    std::printf("imu-text vs native: increments %.3g arcmin, rates %.3g arcmin\n",
                max_alpha_diff_arcmin(inc), max_alpha_diff_arcmin(rates));
}

TEST(ImuText, TwoHundredHertz) {
    TempDir tmp;
    Scenario s = seed_of(120.0);
    s.timing.sample_period_s = 0.005;  // T = 0.05: 10 ticks per step
    ASSERT_EQ(s.timing.ratio(), 10);
    const AlignmentRun sim = simulate_alignment(s);
    const Pair p = native_and_imu_text(s, tmp, false, "\t");
    EXPECT_LE(max_alpha_diff_arcmin(p), 1e-6);
    EXPECT_LE(arcmin((sim.filter.alpha_rad - p.foreign.filter.alpha_rad).cwiseAbs().maxCoeff()),
              1e-6);
}

TEST(ImuText, GapsStepsBackAndJitterAreJudgedWithTheLine) {
    TempDir tmp;
    Scenario s = seed_of(20.0);
    s.imu = foreign_axes();
    const std::string log = tmp.path("native.csv");
    io::write_raw_log(s, "x", log, LogFormat::increments);
    const std::vector<Row> rows = read_increments(log, s);
    const std::string txt = tmp.path("imu.txt");
    write_imu_text(txt, rows, s.imu, s.timing.sample_period_s, 345600.0, 0.0, false);
    std::vector<std::string> lines;
    {
        std::istringstream in(read_text(txt));
        for (std::string l; std::getline(in, l);) lines.push_back(l);
    }
    io::LogOptions o;
    o.format = LogFormat::imu_text;
    const auto expect = [&](std::vector<std::string> l, long line, const std::string& what) {
        const std::string bad = tmp.path("bad.txt");
        std::string text;
        for (const auto& x : l) text += x + "\n";
        write_text(bad, text);
        try {
            io::align_from_log(s, bad, o);
            ADD_FAILURE() << "accepted: " << what;
        } catch (const io::InputError& e) {
            const std::string m = e.what();
            EXPECT_EQ(m.rfind(bad + ":" + std::to_string(line) + ": ", 0), 0u) << m;
            EXPECT_NE(m.find(what), std::string::npos) << m;
        }
    };
    const auto with_time = [&](std::vector<std::string> l, std::size_t i, double t) {
        l[i] = shortest(t) + l[i].substr(l[i].find(' '));
        return l;
    };
    // line 1 is the comment, row n is line n + 1
    {
        auto l = lines;
        l.erase(l.begin() + 100);
        expect(l, 101, "gap: time = ");
    }
    expect(with_time(lines, 100, 345600.0 + 99 * 0.001 - 0.0001), 101, "does not increase");
    expect(with_time(lines, 100, 345600.0 + 100 * 0.001 + 0.00003), 101, "a step of");
    {
        auto l = lines;
        l[50] += " 7";
        expect(l, 51, "8 fields, expected 7");
    }
    {
        auto l = lines;
        l.pop_back();
        expect(l, static_cast<long>(lines.size()), "the log ends after 19999 rows");
    }
    // jitter within 1 % passes; a header line and blank lines are skipped
    auto l = with_time(lines, 100, 345600.0 + 100 * 0.001 + 0.000004);
    l.insert(l.begin() + 1, "time gx gy gz ax ay az");
    l.insert(l.begin() + 500, "");
    std::string text;
    for (const auto& x : l) text += x + "\n";
    write_text(txt, text);
    EXPECT_NO_THROW(io::align_from_log(s, txt, o));
}

TEST(ImuText, AxesTable) {
    const std::string config = read_text(source("scenarios/real_log_config.toml"));
    const Scenario a = io::parse_scenario(
        config + "\n[imu]\naxes = [\"-y\", \"x\", \"z\"]\nrows = \"rates\"\n", "c.toml");
    EXPECT_EQ(a.imu.axis, (std::array<int, 3>{1, 0, 2}));
    EXPECT_EQ(a.imu.sign, (std::array<int, 3>{-1, 1, 1}));
    EXPECT_TRUE(a.imu.rates);
    const auto refused = [&](const std::string& table, const std::string& what) {
        try {
            io::parse_scenario(config + "\n[imu]\n" + table + "\n", "c.toml");
            ADD_FAILURE() << table;
        } catch (const io::InputError& e) {
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    };
    refused("axes = [\"y\", \"x\", \"z\"]", "imu.axes = [\"y\", \"x\", \"z\"]: must be a rotation");
    refused("axes = [\"x\", \"x\", \"z\"]", "exactly once");
    refused("axes = [\"x\", \"w\", \"z\"]", "must be an array of 3 strings");
    refused("rows = \"counts\"", "must be \"increments\"");
    EXPECT_NO_THROW(
        io::parse_scenario(config + "\n[imu]\naxes = [\"-x\", \"-y\", \"z\"]\n", "c.toml"));
}

TEST(ImuText, TheExampleLogAligns) {
    TempDir tmp;
    const std::string js = tmp.path("ex.json");
    const CliRun e = run_cli("align '" + source("scenarios/imu_text_example.toml") + "' --data '" +
                                 source("tests/data/imu_text_example.txt") +
                                 "' --data-format imu-text --json '" + js + "'",
                             tmp);
    ASSERT_EQ(e.status, 0) << e.err;
    EXPECT_EQ(e.err, "");
    const auto j = nlohmann::json::parse(read_text(js));
    EXPECT_FALSE(j.contains("truth"));
    EXPECT_EQ(j["log_checks"]["format"], "imu-text");
    EXPECT_GT(j["log_checks"]["first_time_s"].get<double>(), 345600.0);
}

// Issue 21: the scenario's expected means (ExpectedMeans, a check written for simulation
// scenarios) were never given to the checks of `align --data`: the seed's log with its gyro x and
// y columns swapped aligned 7,193' off in heading with exit 0 (no other check sees a swap that
// keeps |omega|, |f| and their angle). A simulation scenario now says what its sensors read.
TEST(LogChecks, ALogOfOtherSensorsIsRefusedAgainstTheScenariosMeans) {
    TempDir tmp;
    const Scenario seed = seed_of(120.0);
    const std::string log = tmp.path("seed.csv");
    io::write_raw_log(seed, "seed", log, LogFormat::increments);
    io::align_from_log(seed, log, LogFormat::automatic);  // the clean log passes
    write_text(tmp.path("swapped.csv"), remap_columns(read_text(log), 1, 2));  // gyro x, y
    const std::string m =
        refusal_of(seed, tmp.path("swapped.csv"), "aligned a log with its gyro x and y swapped");
    EXPECT_NE(m.find("the scenario's sensors give Omega_1^c"), std::string::npos) << m;
}

// The expected means of a swaying scenario carry the sway's second-order means (coning, the
// lever arm's centripetal force): a legitimate log of 120" at 5 Hz with coning phases and a lever
// arm of 4.7 m (coning 1.55 deg/h) is not taken for other sensors, nor, with its lever arm, for
// an inconsistent IMU.
TEST(LogChecks, ASwayingScenariosOwnLogPasses) {
    TempDir tmp;
    Scenario s = seed_of(180.0);
    s.accel.disturbance = Vec3::Zero();
    s.gyro.disturbance = Vec3::Zero();
    s.sway.amplitude_rad = Vec3::Constant(units::arcsec_to_rad(120.0));
    s.sway.frequency_hz = 5.0;
    s.sway.phase_rad = Vec3(0.0, 1.5708, 3.7699);
    s.sway.lever_arm_m = Vec3(3.0, 3.0, 2.0);
    const std::string log = tmp.path("sway.csv");
    io::write_raw_log(s, "sway", log, LogFormat::increments);
    io::LogReport rep;
    EXPECT_NO_THROW(io::align_from_log(s, log, io::LogOptions{}, {}, &rep));
    // the same log against the static scenario (no sway): the coning is not in its means
    Scenario still = s;
    still.sway = SwayParams{};
    EXPECT_THROW(io::align_from_log(still, log, LogFormat::automatic), io::InputError);
    // a low, slow sway at a long lever arm: the sensors' translation turns the specific force
    s.sway.amplitude_rad = Vec3::Constant(units::arcsec_to_rad(78.0));
    s.sway.frequency_hz = 0.42;
    s.sway.lever_arm_m = Vec3(2.0, 3.0, 1.5);
    write_text(log, "");
    io::write_raw_log(s, "sway", log, LogFormat::increments);
    EXPECT_NO_THROW(io::align_from_log(s, log, io::LogOptions{}, {}, &rep));
}

// The consistency check is the only one that sees two triads logged in different axes on a
// moving pad when no scenario says what the sensors read (a configuration without truth): under
// 90" of slow wind (0.05 Hz, damping 0.5, no lever arm, no (3)) the seed's log with gyro x and y
// swapped aligned 134.6 deg off in heading had it passed; it is refused naming the slope. A
// noise estimate of the turns from each window's mean less the mean of its ends (tried in issue
// 21) counted this wind as gyro noise and let the swap through: this test holds the check to it.
TEST(LogChecks, GyrosSwappedOnASwayingPadAreRefusedByTheConsistencyCheck) {
    TempDir tmp;
    Scenario s = seed_of(600.0);
    s.accel.disturbance = Vec3::Zero();
    s.gyro.disturbance = Vec3::Zero();
    s.sway.random_rms_rad = Vec3::Constant(units::arcsec_to_rad(90.0));
    s.sway.random_frequency_hz = 0.05;
    s.sway.random_damping = 0.5;
    const std::string log = tmp.path("wind.csv"), swapped = tmp.path("swapped.csv");
    io::write_raw_log(s, "wind", log, LogFormat::increments);
    write_text(swapped, remap_columns(read_text(log), 1, 2));  // gyro x, y
    Scenario config = s;  // what a recorded log comes with: no truth, so no expected means
    config.has_truth = false;
    io::LogReport rep;
    EXPECT_NO_THROW(io::align_from_log(config, log, io::LogOptions{}, {}, &rep));
    EXPECT_TRUE(rep.checks.consistency_conclusive);
    EXPECT_NEAR(rep.checks.consistency_slope, 1.0, 0.1);
    const std::string m =
        refusal_of(config, swapped, "gyro x and y swapped on a swaying pad aligned with exit 0");
    EXPECT_NE(m.find("do not see the tilts the gyros measure"), std::string::npos) << m;
}

// The seed's disturbance (3) (2.9 m/s^2 at 0.25 Hz) turns the windows' mean specific force by
// about 17,000" from window to window: the consistency check above cannot see a swaying pad's
// tilts through it. On scenarios/seed_sway.toml ((3), 60" at 2 Hz with coning phases, 30" of
// wind, the sensors 3 m from the pivot) in a configuration without truth, gyro x and y swapped
// aligned 121 deg off in heading with exit 0, gyro z negated 67 deg, accelerometers x and z
// swapped 16 deg (issue 21). The rigid-body test (check_rigid) detrends half-second segments,
// so (3) drops out, and asks whether the specific force's changes are perpendicular to the
// turns, which holds for any rigid IMU whatever its lever arm: a swapped or negated gyro or
// accelerometer is refused, the clean log passes within 4 standard errors.
TEST(LogChecks, AxesSwappedOnASwayingPadAreRefusedByTheRigidTest) {
    TempDir tmp;
    const Scenario s = io::load_scenario(source("scenarios/seed_sway.toml"));  // 600 s
    const std::string log = tmp.path("sway.csv"), bad = tmp.path("bad.csv");
    io::write_raw_log(s, "sway", log, LogFormat::increments);
    Scenario config = s;
    config.has_truth = false;
    io::LogReport rep;
    EXPECT_NO_THROW(io::align_from_log(config, log, io::LogOptions{}, {}, &rep));
    EXPECT_FALSE(rep.checks.consistency_conclusive);  // (3) swamps the windows' tilts
    EXPECT_GT(rep.checks.rigid_segments, 900);
    EXPECT_LT(std::abs(rep.checks.rigid_z), 4.0);
    const std::string text = read_text(log);
    // (gyro x, y swapped: +4.3 at 8.1 standard errors; gyro z negated: -23 at 25; accelerometers
    // x, z swapped: +3.3 at 7.0; on 300 s the first is at 5.7, below the refusal)
    for (const auto& [a, b] : {std::pair{1, 2}, {3, 0}, {4, 6}}) {
        write_text(bad, remap_columns(text, a, b));
        const std::string m = refusal_of(
            config, bad,
            "columns " + std::to_string(a) + ", " + std::to_string(b) + " aligned with exit 0");
        EXPECT_NE(m.find("not perpendicular to the gyros' turns"), std::string::npos)
            << a << ", " << b << ": " << m;
    }
}

// The rigid-body test must not take a lever arm for inconsistent axes: the sensors' accelerations
// r x (d2 theta/dt2) are as large as 48 times the tilt at 2 Hz and 3 m, yet add nothing to the
// mean of (change of f) . theta. Clean logs with (3), harmonic sway from 1 to 5 Hz, wind and
// lever arms up to 6 m pass it within 4 standard errors in a configuration without truth.
TEST(LogChecks, TheRigidTestHoldsAtAnyLeverArm) {
    TempDir tmp;
    struct Case {
        double amplitude_arcsec, frequency_hz, wind_arcsec, wind_hz;
        Vec3 phase_deg, lever_arm_m;
    };
    const Case cases[] = {
        {60.0, 2.0, 30.0, 0.3, {0.0, 90.0, 216.0}, {0.5, 3.0, 0.5}},
        {120.0, 1.0, 60.0, 0.5, {0.0, 45.0, 100.0}, {2.0, -4.0, 1.5}},
        {20.0, 5.0, 0.0, 0.3, {0.0, 90.0, 216.0}, {0.0, 6.0, 0.0}},
        {100.0, 1.5, 0.0, 0.3, {0.0, 0.0, 0.0}, {0.3, 3.0, -0.4}},
    };
    for (const Case& c : cases) {
        Scenario s = seed_of(180.0);
        s.sway.amplitude_rad = Vec3::Constant(units::arcsec_to_rad(c.amplitude_arcsec));
        s.sway.frequency_hz = c.frequency_hz;
        s.sway.phase_rad = c.phase_deg * deg_to_rad(1.0);
        s.sway.lever_arm_m = c.lever_arm_m;
        s.sway.random_rms_rad = Vec3::Constant(units::arcsec_to_rad(c.wind_arcsec));
        s.sway.random_frequency_hz = c.wind_hz;
        s.sway.random_damping = 0.1;
        const std::string log = tmp.path("sway.csv");
        write_text(log, "");
        io::write_raw_log(s, "sway", log, LogFormat::increments);
        Scenario config = s;
        config.has_truth = false;
        io::LogReport rep;
        EXPECT_NO_THROW(io::align_from_log(config, log, io::LogOptions{}, {}, &rep))
            << c.frequency_hz << " Hz";
        EXPECT_LT(std::abs(rep.checks.rigid_z), 4.0) << c.frequency_hz << " Hz";
    }
}

// A noisy gyro on a still pad (0.05 deg/sqrt(h) with accelerometers of 0.0005 m/s/sqrt(h)): its
// random walk turned the windows by about 10" that the accelerometers did not see, and the
// consistency check refused the clean log as one with swapped axes (slope 0.00). The turns must
// now be seen by the accelerometers in some axes (the tilts explained by the best linear map of
// the turns, over the predicted ones: 1e-6 here, 0.70 on the real log's rocking, 0.94 under 90"
// of wind) before their slope is judged.
TEST(LogChecks, ANoisyGyroOnAStillPadIsNotTakenForSwappedAxes) {
    TempDir tmp;
    Scenario s = seed_of(600.0);
    s.accel.disturbance = Vec3::Zero();
    s.gyro.disturbance = Vec3::Zero();
    s.random.gyro_arw_radprs = deg_to_rad(0.05) / 60.0;  // deg/sqrt(h) -> rad/sqrt(s)
    s.random.accel_vrw_mpsprs = 0.0005 / 60.0;
    s.pulses.accel_mps = 1e-5;
    s.pulses.gyro_rad = units::arcsec_to_rad(0.001);
    const std::string log = tmp.path("still.csv");
    io::write_raw_log(s, "still", log, LogFormat::increments);
    Scenario config = s;
    config.has_truth = false;
    io::LogReport rep;
    EXPECT_NO_THROW(io::align_from_log(config, log, io::LogOptions{}, {}, &rep));
    EXPECT_GT(rep.checks.consistency_snr, 5.0);  // the slope alone would have been judged
    EXPECT_LT(rep.checks.consistency_seen, 0.01);
    EXPECT_FALSE(rep.checks.consistency_conclusive);
    // so nothing confirms the axes, and the log checks say so (a note, in the JSON)
    const auto axes = std::find_if(rep.checks.findings.begin(), rep.checks.findings.end(),
                                   [](const LogFinding& f) { return f.code == "axes"; });
    ASSERT_NE(axes, rep.checks.findings.end());
    EXPECT_EQ(axes->severity, Severity::note);
}

// Issue 21: one row's velocity step inside a fixed window, under the seed's disturbance (3)
// whose window-to-window force changes raise the motion thresholds to about 3 m/s^2: 12.6 m/s
// in one tick moved the pitch by 24' with exit 0, and 0.63 m/s by 1'. Refused now by the
// accelerometers' largest tick-to-tick jump per window against the record's typical one.
TEST(LogChecks, ASpikeRowInAFixedWindowIsRefused) {
    TempDir tmp;
    const Scenario seed = seed_of(120.0);
    const std::string log = tmp.path("seed.csv");
    io::write_raw_log(seed, "seed", log, LogFormat::increments);
    for (const double jump : {12.6, 0.63}) {
        std::istringstream in(read_text(log));
        std::ostringstream out;
        std::string line;
        long row = 0;
        while (std::getline(in, line)) {
            if (!line.empty() && line[0] != '#' && line[0] != 't' && ++row == 85000) {
                const auto b = line.rfind(',');  // dv_z, the last column
                line = line.substr(0, b + 1) + shortest(std::stod(line.substr(b + 1)) + jump);
            }
            out << line << '\n';
        }
        write_text(tmp.path("spike.csv"), out.str());
        const std::string m = refusal_of(seed, tmp.path("spike.csv"),
                                         "aligned a log with a " + shortest(jump) + " m/s spike");
        EXPECT_NE(m.find("a spike: the accelerometers' increment"), std::string::npos) << m;
        EXPECT_NE(m.find("log time 80.001-90.000 s"), std::string::npos) << m;
    }
}

// Issue 21: a gyro spike row in a fixed-window record was seen only by the turn check, whose
// warning (10") is below its refusal (40"): 1e-4 rad (20.6") in one 1 ms row of gyro x1 at 100 s
// of the seed's 120 s record gave exit 0 and moved the heading by 14.4' (by 19.7' at 520 s of
// the 600 s record). Each channel's tick-to-tick jump is judged now, as the accelerometers'
// were: 206 x the channel's typical largest jump per window (1 pulse, 0.1").
TEST(LogChecks, AGyroSpikeRowInAFixedWindowIsRefused) {
    TempDir tmp;
    const Scenario seed = seed_of(120.0);
    const std::string log = tmp.path("seed.csv");
    io::write_raw_log(seed, "seed", log, LogFormat::increments);
    std::istringstream in(read_text(log));
    std::ostringstream out;
    std::string line;
    long row = 0;
    while (std::getline(in, line)) {
        if (!line.empty() && line[0] != '#' && line[0] != 't' && ++row == 100000) {
            const auto a = line.find(','), b = line.find(',', a + 1);  // dtheta_x, the second
            line = line.substr(0, a + 1) +
                   shortest(std::stod(line.substr(a + 1, b - a - 1)) + 1e-4) + line.substr(b);
        }
        out << line << '\n';
    }
    const std::string spiked = tmp.path("spike.csv");
    write_text(spiked, out.str());
    const auto refusal = [&](const io::LogOptions& opt, const Scenario& config) {
        try {
            io::align_from_log(config, spiked, opt, {}, nullptr);
        } catch (const io::InputError& e) {
            return std::string(e.what());
        }
        return std::string("aligned");
    };
    io::LogOptions whole;
    const std::string m = refusal(whole, seed);
    EXPECT_NE(m.find("a spike: the gyros' increment on x1 jumps by 20.6"), std::string::npos) << m;
    EXPECT_NE(m.find("row 100000 of the record (log time 100.000 s"), std::string::npos) << m;
    EXPECT_NE(m.find(" reads 20.6"), std::string::npos) << m;
    const auto x = m.find(" x the channel's typical largest jump per window (0.1 arcsec)");
    ASSERT_NE(x, std::string::npos) << m;
    const double factor = std::stod(m.substr(m.rfind(' ', x - 1) + 1));
    EXPECT_GE(factor, 205.0) << m;
    EXPECT_LE(factor, 208.0) << m;
    io::LogOptions window;  // --from 20 --to 110, a 90 s record: its row 80000
    window.window.from_s = 20.0;
    window.window.to_s = 110.0;
    const std::string w = refusal(window, seed_of(90.0));
    EXPECT_NE(w.find("a spike: the gyros' increment on x1"), std::string::npos) << w;
    EXPECT_NE(w.find("row 80000 of the record (log time 100.000 s"), std::string::npos) << w;
    // forced, it aligns: the heading it moves against the clean log
    io::LogOptions forced;
    forced.force = true;
    const AlignmentRun clean = io::align_from_log(seed, log, forced, {}, nullptr);
    const AlignmentRun bad = io::align_from_log(seed, spiked, forced, {}, nullptr);
    const double moved_arcmin =
        rad_to_arcmin((bad.filter.alpha_rad - clean.filter.alpha_rad).norm());
    RecordProperty("heading_moved_arcmin", shortest(moved_arcmin));
    EXPECT_GT(moved_arcmin, 10.0);  // 14.4'
    EXPECT_LT(moved_arcmin, 20.0);
}
