// Scenario files: the seed's file loads to the right SI values, and every class of bad input is
// rejected with a one-line message that names the file, the line, the key and the value.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "io/errors.hpp"
#include "io/scenario_toml.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/sim/scenario.hpp"

namespace {

using sinsalign::Scenario;
using sinsalign::io::InputError;
using sinsalign::io::load_scenario;
using sinsalign::io::parse_scenario;
namespace units = sinsalign::units;

const std::string kScenarios = std::string(SINSALIGN_SOURCE_DIR) + "/scenarios/";

std::string read_text(const std::string& path) {
    std::ifstream in(path);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

const std::string& seed_text() {
    static const std::string text = read_text(kScenarios + "seed.toml");
    return text;
}

/// 1-based number of the first line that starts (after spaces) with `start`; 0 if none.
int line_starting(const std::string& text, const std::string& start) {
    std::istringstream in(text);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
        const auto first = line.find_first_not_of(' ');
        if (first != std::string::npos && line.compare(first, start.size(), start) == 0) return n;
    }
    return 0;
}

/// The text with the first line starting with `start` replaced by `replacement` ("" deletes
/// the line's content but keeps the line, so later line numbers do not move).
std::string with_line(const std::string& text, const std::string& start,
                      const std::string& replacement) {
    std::istringstream in(text);
    std::ostringstream out;
    std::string line;
    bool done = false;
    while (std::getline(in, line)) {
        const auto first = line.find_first_not_of(' ');
        if (!done && first != std::string::npos && line.compare(first, start.size(), start) == 0) {
            line = replacement;
            done = true;
        }
        out << line << '\n';
    }
    EXPECT_TRUE(done) << "no line starts with " << start;
    return out.str();
}

/// The message of parsing `text` as "scen.toml"; fails the test if it parses.
std::string error_of(const std::string& text) {
    try {
        parse_scenario(text, "scen.toml");
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_EQ(m.find('\n'), std::string::npos) << "message is not one line: " << m;
        return m;
    }
    ADD_FAILURE() << "parsed without error";
    return "";
}

std::string at_line(int line) { return "scen.toml:" + std::to_string(line) + ":"; }

#define EXPECT_HAS(message, part) \
    EXPECT_NE((message).find(part), std::string::npos) << "'" << (part) << "' not in: " << (message)

/// Error of the seed with one key's line replaced by `key = value`; checks key, value and line.
std::string expect_rejected(const std::string& key_in_table, const std::string& full_key,
                            const std::string& value, const std::string& shown_value) {
    const int line = line_starting(seed_text(), key_in_table + " =");
    EXPECT_GT(line, 0);
    const std::string m =
        error_of(with_line(seed_text(), key_in_table + " =", key_in_table + " = " + value));
    EXPECT_HAS(m, at_line(line));
    EXPECT_HAS(m, full_key + " = " + shown_value);
    return m;
}

// --- the seed's file -------------------------------------------------------------------------

TEST(ScenarioToml, SeedLoadsToSiValues) {
    const Scenario s = load_scenario(kScenarios + "seed.toml");
    const double pi = std::numbers::pi;
    EXPECT_DOUBLE_EQ(s.latitude_rad, pi / 4);
    EXPECT_DOUBLE_EQ(s.azimuth_rad, pi / 4);
    EXPECT_DOUBLE_EQ(s.alpha0_rad.x(), 6.0 * pi / 180);
    EXPECT_DOUBLE_EQ(s.alpha0_rad.y(), 9.0 * pi / 180);
    EXPECT_DOUBLE_EQ(s.alpha0_rad.z(), 47.0 * pi / 180);
    for (int i = 0; i < 3; ++i) {
        EXPECT_DOUBLE_EQ(s.accel.bias[i], 0.001);
        EXPECT_DOUBLE_EQ(s.accel.scale_error[i], 2e-4);
        EXPECT_DOUBLE_EQ(s.accel.disturbance[i], 2.934);
        EXPECT_DOUBLE_EQ(s.gyro.bias[i], 0.134 * pi / 180 / 3600);  // °/h -> rad/s
        EXPECT_DOUBLE_EQ(s.gyro.scale_error[i], 2e-4);
        EXPECT_DOUBLE_EQ(s.gyro.disturbance[i], 4.512 * pi / 180 / 3600);
        EXPECT_EQ(s.disturbance_phase_rad[i], 0.0);
    }
    EXPECT_DOUBLE_EQ(s.pulses.accel_mps, 1e-3);
    EXPECT_DOUBLE_EQ(s.pulses.gyro_rad, 0.1 * pi / 180 / 3600);  // 0.1″ -> rad
    EXPECT_DOUBLE_EQ(s.disturbance_frequency_hz, 0.25);
    EXPECT_DOUBLE_EQ(s.timing.sample_period_s, 0.001);
    EXPECT_DOUBLE_EQ(s.timing.step_period_s, 0.05);
    EXPECT_DOUBLE_EQ(s.timing.duration_s, 600.0);
    EXPECT_DOUBLE_EQ(s.timing.average_from_s, 450.0);
    EXPECT_EQ(s.timing.ratio(), 50);
    EXPECT_EQ(s.timing.ticks_t1(), 600000);
    EXPECT_EQ(s.timing.ticks_t(), 12000);
    // Optional tables absent: the struct's defaults.
    const Scenario d;
    EXPECT_EQ(s.earth.g_equator_mps2, d.earth.g_equator_mps2);
    EXPECT_EQ(s.earth.omega_radps, 7.292e-5);
    EXPECT_EQ(s.filters.t1.edge_hz, d.filters.t1.edge_hz);
    EXPECT_EQ(s.filters.t1.order, 4);
    EXPECT_EQ(s.filters.t.order, 2);
    EXPECT_EQ(s.filters.chi.order, 4);
    EXPECT_EQ(s.observer.start_s, d.observer.start_s);
    EXPECT_FALSE(s.random.any());
    EXPECT_FALSE(s.flight.present);
    EXPECT_TRUE(sinsalign::validate(s).empty());
}

TEST(ScenarioToml, EnvelopeExampleLoads) {
    const Scenario s = load_scenario(kScenarios + "envelope_example.toml");
    EXPECT_DOUBLE_EQ(s.latitude_rad, units::deg_to_rad(-62.0));
    EXPECT_DOUBLE_EQ(s.azimuth_rad, units::deg_to_rad(200.0));
    EXPECT_DOUBLE_EQ(s.alpha0_rad.x(), units::arcmin_to_rad(-1500.0));
    EXPECT_DOUBLE_EQ(s.alpha0_rad.y(), units::arcmin_to_rad(1200.0));
    EXPECT_DOUBLE_EQ(s.alpha0_rad.z(), units::arcmin_to_rad(3300.0));
    EXPECT_EQ(s.timing.ticks_t(), 18000);
}

TEST(ScenarioToml, IntegersAcceptedWhereNumbersExpected) {
    std::string text = with_line(seed_text(), "latitude_deg =", "latitude_deg = 45");
    text = with_line(text, "alpha0_arcmin =", "alpha0_arcmin = [360, 540.0, 2820]");
    text = with_line(text, "duration_s =", "duration_s = 600");
    const Scenario a = parse_scenario(text, "scen.toml");
    const Scenario b = parse_scenario(seed_text(), "seed.toml");
    EXPECT_EQ(a.latitude_rad, b.latitude_rad);
    EXPECT_EQ(a.alpha0_rad, b.alpha0_rad);
    EXPECT_EQ(a.timing.duration_s, 600.0);
}

TEST(ScenarioToml, OptionalKeysConvertUnits) {
    const std::string text = seed_text() +
                             "[earth]\nomega_radps = 7.2921159e-5\n"
                             "[filters]\nt1_edge_hz = 2\nchi_ripple_db = 0.1\n"
                             "[observer]\nstart_s = 40.0\n"
                             "[dispersion]\ngyro_drift_sigma_degph = [0.01, 0.02, 0.03]\n"
                             "alpha0_sigma_arcmin = [1, 2, 3]\nphase_uniform = true\n"
                             "[flight]\nthrust_mps2 = 25\npitch_rate_degps = -1.5\n";
    const std::string with_random =
        with_line(with_line(text, "quantum_arcsec =",
                            "quantum_arcsec = 0.1\narw_deg_rth = 0.005\n"
                            "bias_instability_degph = 0.01\nbias_correlation_s = 300"),
                  "quantum_mps =", "quantum_mps = 1e-3\nvrw_mps_rth = 0.01");
    const Scenario s = parse_scenario(with_random, "scen.toml");
    EXPECT_EQ(s.earth.omega_radps, 7.2921159e-5);
    EXPECT_EQ(s.filters.t1.edge_hz, 2.0);
    EXPECT_EQ(s.filters.chi.ripple_db, 0.1);
    EXPECT_EQ(s.observer.start_s, 40.0);
    EXPECT_DOUBLE_EQ(s.dispersion.gyro_drift_sigma_radps.z(), units::degph_to_radps(0.03));
    EXPECT_DOUBLE_EQ(s.dispersion.alpha0_sigma_rad.y(), units::arcmin_to_rad(2.0));
    EXPECT_TRUE(s.dispersion.phase_uniform);
    EXPECT_TRUE(s.flight.present);
    EXPECT_EQ(s.flight.thrust_mps2, 25.0);
    EXPECT_DOUBLE_EQ(s.flight.pitch_rate_radps, units::deg_to_rad(-1.5));
    EXPECT_EQ(s.flight.duration_s, Scenario{}.flight.duration_s);
    EXPECT_DOUBLE_EQ(s.random.gyro_arw_radprs, 0.005 * std::numbers::pi / 180 / 60);
    EXPECT_DOUBLE_EQ(s.random.gyro_bias_instability_radps, units::degph_to_radps(0.01));
    EXPECT_EQ(s.random.gyro_bias_correlation_s, 300.0);
    EXPECT_DOUBLE_EQ(s.random.accel_vrw_mpsprs, 0.01 / 60);
    EXPECT_TRUE(s.random.any());
}

TEST(ScenarioToml, EmptyFlightTableSetsPresent) {
    const Scenario s = parse_scenario(seed_text() + "[flight]\n", "scen.toml");
    EXPECT_TRUE(s.flight.present);
}

// --- the structure of the file ---------------------------------------------------------------

TEST(ScenarioToml, MissingKey) {
    const std::string m = error_of(with_line(seed_text(), "t_s =", ""));
    EXPECT_HAS(m, "scen.toml: missing key 'timing.t_s' (T, s, > 0");
}

TEST(ScenarioToml, MissingTable) {
    std::string text = seed_text();
    text = with_line(text, "[disturbance]", "");
    text = with_line(text, "frequency_hz =", "");
    text = with_line(text, "phase_deg =", "");
    const std::string m = error_of(text);
    EXPECT_HAS(m,
               "scen.toml: missing table [disturbance] (required keys: frequency_hz, "
               "phase_deg)");
}

TEST(ScenarioToml, StringWhereNumber) {
    const std::string m = expect_rejected("latitude_deg", "site.latitude_deg", "\"45\"", "\"45\"");
    EXPECT_HAS(m, "must be a number (deg)");
}

TEST(ScenarioToml, BooleanWhereNumberAndNumberWhereBoolean) {
    std::string m = expect_rejected("quantum_mps", "accel.quantum_mps", "true", "true");
    EXPECT_HAS(m, "must be a number (m/s)");
    const std::string text = seed_text() + "[dispersion]\nphase_uniform = 1\n";
    m = error_of(text);
    EXPECT_HAS(m, at_line(line_starting(text, "phase_uniform")));
    EXPECT_HAS(m, "dispersion.phase_uniform = 1: must be true or false");
}

TEST(ScenarioToml, ArrayOfWrongLength) {
    const std::string m =
        expect_rejected("alpha0_arcmin", "body.alpha0_arcmin", "[360.0, 540.0]", "[");
    EXPECT_HAS(m, "540.0");
    EXPECT_HAS(m, "must be an array of exactly 3 numbers (arcmin)");
    // A number where an array is expected, and a string inside the array.
    EXPECT_HAS(expect_rejected("bias_mps2", "accel.bias_mps2", "0.001", "0.001"),
               "must be an array of exactly 3 numbers (m/s^2)");
    EXPECT_HAS(expect_rejected("drift_degph", "gyro.drift_degph[2]", "[0.1, 0.1, \"x\"]", "\"x\""),
               "must be a number (deg/h)");
}

TEST(ScenarioToml, UnknownKeyTypo) {
    const int line = line_starting(seed_text(), "latitude_deg =");
    const std::string m = error_of(with_line(seed_text(), "latitude_deg =", "latitude_dg = 45.0"));
    EXPECT_HAS(m, at_line(line) + " unknown key 'site.latitude_dg'");
    EXPECT_HAS(m, "did you mean 'latitude_deg'?");
    EXPECT_HAS(m, "allowed in [site]: latitude_deg, geodetic_latitude_deg, height_m, azimuth_deg");
    // The typo is reported; the key it failed to set is missing too.
    EXPECT_HAS(m, "missing key 'site.latitude_deg' or 'site.geodetic_latitude_deg'");
}

TEST(ScenarioToml, UnknownOptionalKeyNeverFallsBackToDefault) {
    const std::string text = seed_text() + "[observer]\nstart_sec = 40.0\n";
    const std::string m = error_of(text);
    EXPECT_HAS(m, at_line(line_starting(text, "start_sec")) +
                      " unknown key 'observer.start_sec' (did you mean 'start_s'?");
}

TEST(ScenarioToml, UnknownTable) {
    const std::string text = seed_text() + "\n[sitee]\nlatitude_deg = 45.0\n";
    const std::string m = error_of(text);
    EXPECT_HAS(m, at_line(line_starting(text, "[sitee]")) + " unknown table [sitee]");
    EXPECT_HAS(m, "allowed: site, body");
}

TEST(ScenarioToml, NestedTableAndTopLevelKey) {
    std::string text = seed_text() + "[site.extra]\nx = 1\n";
    EXPECT_HAS(error_of(text), "unknown key 'site.extra'");
    text = "debug = true\n" + seed_text();
    EXPECT_HAS(error_of(text), "scen.toml:1: unknown key 'debug' = true outside any table");
}

TEST(ScenarioToml, NanRejected) {
    const std::string m = expect_rejected("quantum_mps", "accel.quantum_mps", "nan", "nan");
    EXPECT_HAS(m, "must be finite (m/s)");
}

TEST(ScenarioToml, InfRejected) {
    std::string m =
        expect_rejected("bias_mps2", "accel.bias_mps2[1]", "[0.001, inf, 0.001]", "inf");
    EXPECT_HAS(m, "must be finite (m/s^2)");
    m = expect_rejected("azimuth_deg", "site.azimuth_deg", "-inf", "-inf");
    EXPECT_HAS(m, "must be finite (deg)");
}

TEST(ScenarioToml, NotToml) {
    const std::string text = "[site]\nlatitude_deg = = 45\n";
    try {
        parse_scenario(text, "bad.toml");
        FAIL() << "parsed";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_EQ(m.rfind("bad.toml:2:", 0), 0u) << m;
        EXPECT_HAS(m, "site.latitude_deg = = 45: not TOML (");
        EXPECT_EQ(m.find('\n'), std::string::npos);
    }
}

TEST(ScenarioToml, NonexistentFile) {
    try {
        load_scenario("nosuch.toml");
        FAIL() << "loaded";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()).rfind("nosuch.toml: cannot open file", 0), 0u) << e.what();
    }
    EXPECT_THROW(load_scenario(kScenarios), InputError);  // a directory
}

// --- the physics envelope --------------------------------------------------------------------

TEST(ScenarioToml, LatitudeNearPoleRejected) {
    const std::string m = expect_rejected("latitude_deg", "site.latitude_deg", "89.0", "89");
    EXPECT_HAS(m, "must be in [-80, 80] (deg)");
    EXPECT_HAS(m, "pole");
}

TEST(ScenarioToml, LatitudeOnTheBoundaryAccepted) {
    for (const char* v : {"80.0", "-80.0", "80"}) {
        const Scenario s = parse_scenario(
            with_line(seed_text(), "latitude_deg =", std::string("latitude_deg = ") + v),
            "scen.toml");
        EXPECT_DOUBLE_EQ(std::abs(s.latitude_rad), units::deg_to_rad(80.0));
    }
}

TEST(ScenarioToml, ZeroTRejected) {
    EXPECT_HAS(expect_rejected("t_s", "timing.t_s", "0.0", "0"), "must be > 0 (s)");
    EXPECT_HAS(expect_rejected("t_s", "timing.t_s", "0", "0"), "must be > 0 (s)");
}

TEST(ScenarioToml, NegativeT1Rejected) {
    EXPECT_HAS(expect_rejected("t1_s", "timing.t1_s", "-0.001", "-0.001"), "must be > 0 (s)");
}

TEST(ScenarioToml, TNotAWholeMultipleOfT1) {
    const std::string m = expect_rejected("t_s", "timing.t_s", "0.0035", "0.0035");
    EXPECT_HAS(m, "must be a whole multiple (>= 1) of timing.t1_s = 0.001");
    // t_s < t1_s is not a whole multiple either.
    EXPECT_HAS(expect_rejected("t_s", "timing.t_s", "0.0005", "0.0005"), "whole multiple");
}

TEST(ScenarioToml, AveragingWindowMustLieInsideTheRun) {
    EXPECT_HAS(expect_rejected("average_from_s", "timing.average_from_s", "600.0", "600"),
               "must be in [0, timing.duration_s = 600)");
    EXPECT_HAS(expect_rejected("average_from_s", "timing.average_from_s", "700", "700"),
               "must be in [0, timing.duration_s = 600)");
    EXPECT_HAS(expect_rejected("average_from_s", "timing.average_from_s", "-1", "-1"),
               "must be in [0");
    EXPECT_HAS(expect_rejected("average_from_s", "timing.average_from_s", "450.02", "450.02"),
               "whole number");
}

TEST(ScenarioToml, DurationNotAWholeMultipleOfT) {
    EXPECT_HAS(expect_rejected("duration_s", "timing.duration_s", "600.01", "600.01"),
               "whole multiple of timing.t_s = 0.05");
}

TEST(ScenarioToml, TiltsAndSensorLimits) {
    EXPECT_HAS(
        expect_rejected("alpha0_arcmin", "body.alpha0_arcmin[2]", "[360, 540, 4800]", "4800"),
        "above the horizon");
    EXPECT_HAS(
        expect_rejected("alpha0_arcmin", "body.alpha0_arcmin[1]", "[360, 10801, 2820]", "10801"),
        "must be in [-10800, 10800] (arcmin)");
    EXPECT_HAS(expect_rejected("quantum_mps", "accel.quantum_mps", "-0.001", "-0.001"),
               "must be in (0, 1) (m/s)");
    EXPECT_HAS(expect_rejected("quantum_arcsec", "gyro.quantum_arcsec", "100", "100"),
               "must be in (0, 100) (arcsec)");
    EXPECT_HAS(expect_rejected("drift_degph", "gyro.drift_degph[0]", "[-150, 0, 0]", "-150"),
               "must be in (-100, 100) (deg/h)");
    EXPECT_HAS(expect_rejected("disturbance_mps2", "accel.disturbance_mps2[0]", "[-1, 0, 0]", "-1"),
               "must be in [0, 1000] (m/s^2)");
}

TEST(ScenarioToml, DefaultThatViolatesIsNamedAsDefault) {
    // observer.start_s is written, observer.coarse_from_s is not; its default must come before
    // the start.
    char coarse[32];
    std::snprintf(
        coarse, sizeof coarse, "%.12g",
        sinsalign::resolve_time_line(Scenario{}.observer, Scenario{}.timing).coarse_from_s);
    const std::string m = error_of(seed_text() + "[observer]\nstart_s = 1.5\n");
    EXPECT_HAS(m, std::string("scen.toml: observer.coarse_from_s = ") + coarse +
                      " (default): must be < observer.start_s = 1.5 (s)");
}

TEST(ScenarioToml, ShortRunShrinksTheUnwrittenObserverTimeLine) {
    const Scenario s = sinsalign::io::parse_scenario(
        with_line(seed_text(), "average_from_s =", "average_from_s = 1.0"), "scen.toml");
    const sinsalign::ResolvedTimeLine tl = sinsalign::resolve_time_line(s.observer, s.timing);
    EXPECT_NEAR(tl.start_s, 0.4, 1e-12);
    EXPECT_NEAR(tl.coarse_from_s, 0.4 / 30.0, 1e-15);
    // a Scenario built in code follows the same rule as one read from a file
    sinsalign::Scenario c;
    c.timing.average_from_s = 1.0;
    EXPECT_EQ(sinsalign::resolve_time_line(c.observer, c.timing).start_s, tl.start_s);
}

TEST(ScenarioToml, FlightDurationMustBeWholeT1Ticks) {
    const std::string text = seed_text() + "[flight]\nduration_s = 10.0005\nthrust_mps2 = 2000\n";
    const std::string m = error_of(text);
    EXPECT_HAS(m, at_line(line_starting(text, "duration_s = 10")) +
                      " flight.duration_s = 10.0005: must be a whole multiple of timing.t1_s");
    EXPECT_HAS(m, at_line(line_starting(text, "thrust_mps2")) + " flight.thrust_mps2 = 2000");
}

TEST(ScenarioToml, CorrelationTimeNeededWithInstability) {
    const std::string text = with_line(
        seed_text(), "quantum_arcsec =", "quantum_arcsec = 0.1\nbias_instability_degph = 0.01");
    EXPECT_HAS(error_of(text),
               "scen.toml: gyro.bias_correlation_s = 0 (default): must be in (0, 1000000000] (s)");
}

TEST(ScenarioToml, SeveralViolationsReportedTogether) {
    std::string text = with_line(seed_text(), "latitude_deg =", "latitude_deg = 89");
    text = with_line(text, "quantum_mps =", "quantum_mps = -0.001");
    text = with_line(text, "t_s =", "t_s = 0");
    try {
        parse_scenario(text, "scen.toml");
        FAIL() << "parsed";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_EQ(m.find('\n'), std::string::npos);
        ASSERT_EQ(e.problems().size(), 3u) << m;
        // In file order, joined by "; ".
        EXPECT_EQ(e.problems()[0].rfind(
                      at_line(line_starting(text, "latitude_deg")) + " site.latitude_deg = 89", 0),
                  0u);
        EXPECT_EQ(e.problems()[1].rfind(at_line(line_starting(text, "quantum_mps")) +
                                            " accel.quantum_mps = -0.001: must be",
                                        0),
                  0u);
        EXPECT_EQ(
            e.problems()[2].rfind(
                at_line(line_starting(text, "t_s =")) + " timing.t_s = 0: must be > 0 (s)", 0),
            0u);
        EXPECT_EQ(m, e.problems()[0] + "; " + e.problems()[1] + "; " + e.problems()[2]);
    }
}

TEST(ScenarioToml, SeveralStructuralProblemsReportedTogether) {
    std::string text = with_line(seed_text(), "latitude_deg =", "latitude_deg = \"north\"");
    text = with_line(text, "t_s =", "");
    text += "[oberver]\n";
    const std::string m = error_of(text);
    EXPECT_HAS(m, "site.latitude_deg = \"north\"");
    EXPECT_HAS(m, "unknown table [oberver] (did you mean 'observer'?");
    EXPECT_HAS(m, "missing key 'timing.t_s'");
    EXPECT_HAS(m, "; ");
}

TEST(ScenarioToml, FilterStartBeforeObservers) {
    const Scenario s =
        parse_scenario(seed_text() + "[observer]\nfilter_start_s = 1.5\n", "scen.toml");
    EXPECT_EQ(s.observer.filter_start_s, 1.5);
    const std::string text =
        seed_text() + "[observer]\nstart_s = 40\nfilter_start_s = 40\ncoarse_from_s = -1\n";
    const std::string m = error_of(text);
    EXPECT_HAS(m, at_line(line_starting(text, "filter_start_s")) +
                      " observer.filter_start_s = 40: must be < observer.start_s = 40");
    EXPECT_HAS(m, at_line(line_starting(text, "coarse_from_s")) +
                      " observer.coarse_from_s = -1: must be >= 0");
}

// --- validate() and Timing on their own --------------------------------------------------------

TEST(ScenarioValidate, ReportsEveryViolationInFileUnits) {
    Scenario s = load_scenario(kScenarios + "seed.toml");
    s.latitude_rad = units::deg_to_rad(85.0);
    s.gyro.bias.y() = std::nan("");
    s.filters.t.edge_hz = 10.0;  // Nyquist of T = 0.05 s is 10 Hz
    s.observer.azimuth_damping = 3.5;
    const auto v = sinsalign::validate(s);
    ASSERT_EQ(v.size(), 4u);
    EXPECT_EQ(v[0].key, "site.latitude_deg");
    EXPECT_EQ(v[0].value, "85");
    EXPECT_EQ(v[1].key, "gyro.drift_degph[1]");
    EXPECT_EQ(v[1].value, "nan");
    EXPECT_EQ(v[2].key, "filters.t_edge_hz");
    EXPECT_HAS(v[2].allowed, "in (0, 10) (Hz)");
    EXPECT_EQ(v[3].key, "observer.azimuth_damping");
    EXPECT_HAS(v[3].allowed, "in (0, 3]");
}

TEST(ScenarioValidate, TimingCounts) {
    sinsalign::Timing t;
    t.sample_period_s = 0.001;
    t.step_period_s = 0.05;
    t.duration_s = 600.0;
    EXPECT_EQ(t.ratio(), 50);
    EXPECT_EQ(t.ticks_t1(), 600000);
    EXPECT_EQ(t.ticks_t(), 12000);
    t.sample_period_s = 0.0001;
    t.step_period_s = 0.003;
    EXPECT_EQ(t.ratio(), 30);  // 0.003 / 0.0001 = 29.999999999999996
    EXPECT_EQ(t.ticks_t(), 200000);
}

}  // namespace

// Issue 19: the i0kf design was not a key of the file: on a pad without the disturbance (3) its
// σ could only be the seed's conservative bound. [i0kf] sets it; validate() bounds each key.
// The estimator's noise assumptions are configuration; the one rule that fills an unwritten one
// from the data sheet (the random keys the simulation draws from) is the simulation side's
// assume_data_sheet_noise, applied by the reader.
TEST(ScenarioToml, KalmanNoiseLeftOutIsTheDataSheetsWrittenIsKept) {
    std::string text = seed_text();
    text.replace(text.find("[gyro]\n"), 7, "[gyro]\narw_deg_rth = 0.01\n");
    text.replace(text.find("[accel]\n"), 8, "[accel]\nvrw_mps_rth = 0.03\n");
    const Scenario matched = parse_scenario(text, "scen.toml");
    EXPECT_DOUBLE_EQ(matched.random.gyro_arw_radprs, units::deg_to_rad(0.01) / 60.0);
    EXPECT_EQ(matched.kalman.gyro_arw_radprs, matched.random.gyro_arw_radprs);
    EXPECT_EQ(matched.kalman.accel_vrw_mpsprs, matched.random.accel_vrw_mpsprs);
    const Scenario own = parse_scenario(text + "[kalman]\ngyro_arw_deg_rth = 0.002\n", "scen.toml");
    EXPECT_DOUBLE_EQ(own.kalman.gyro_arw_radprs, units::deg_to_rad(0.002) / 60.0);
    EXPECT_EQ(own.kalman.accel_vrw_mpsprs, own.random.accel_vrw_mpsprs);    // not written
    EXPECT_EQ(own.random.gyro_arw_radprs, matched.random.gyro_arw_radprs);  // truth untouched

    Scenario s;  // the rule itself, on the library's struct
    s.random.gyro_bias_instability_radps = 1e-7;
    s.random.gyro_bias_correlation_s = 300.0;
    s.kalman.gyro_bias_correlation_s = 50.0;
    sinsalign::KalmanNoiseWritten w;
    w.gyro_bias_correlation = true;
    sinsalign::assume_data_sheet_noise(s, w);
    EXPECT_EQ(s.kalman.gyro_bias_instability_radps, 1e-7);
    EXPECT_EQ(s.kalman.gyro_bias_correlation_s, 50.0);
    EXPECT_EQ(s.kalman.accel_vrw_mpsprs, 0.0);  // no data sheet: the floors apply
}

TEST(ScenarioToml, I0KfDesignKeysSetTheMethodsAssumptions) {
    const Scenario s = parse_scenario(seed_text() +
                                          "[i0kf]\ndisturbance_accel_mps2 = 0.001\n"
                                          "disturbance_min_frequency_hz = 0.5\n"
                                          "disturbance_damping = 0.3\nsway_velocity_mps = 0.02\n"
                                          "sway_frequency_hz = 1.5\nsway_angle_arcsec = 100\n"
                                          "lever_arm_prior_m = 4\nlever_arm_known_m = 0.01\n"
                                          "reference_s = 45\n",
                                      "scen.toml");
    EXPECT_EQ(s.i0kf.disturbance_accel_mps2, 0.001);
    EXPECT_EQ(s.i0kf.disturbance_min_frequency_hz, 0.5);
    EXPECT_EQ(s.i0kf.disturbance_damping, 0.3);
    EXPECT_EQ(s.i0kf.sway_velocity_mps, 0.02);
    EXPECT_EQ(s.i0kf.sway_frequency_hz, 1.5);
    EXPECT_DOUBLE_EQ(s.i0kf.sway_angle_rad, units::arcsec_to_rad(100.0));
    EXPECT_EQ(s.i0kf.lever_arm_prior_m, 4.0);
    EXPECT_EQ(s.i0kf.lever_arm_known_m, 0.01);
    EXPECT_EQ(s.i0kf.reference_s, 45.0);
    const Scenario d = parse_scenario(seed_text(), "seed.toml");
    EXPECT_EQ(d.i0kf.disturbance_accel_mps2, 2.934);  // the seed's A when not written
    const std::string zero = error_of(seed_text() + "[i0kf]\ndisturbance_accel_mps2 = 0\n");
    EXPECT_HAS(zero, "i0kf.disturbance_accel_mps2 = 0");
    EXPECT_HAS(zero, "(0, 1000]");
    const std::string far = error_of(seed_text() + "[i0kf]\nlever_arm_prior_m = -1\n");
    EXPECT_HAS(far, "i0kf.lever_arm_prior_m = -1");
}
