// Raw sensor logs (issue 7, docs/raw_log.md): a run from the log that the simulation wrote gives
// the simulated run's numbers (bit for bit from counts, to 1e-9 from increments), and every kind
// of damage is refused with the file, the line and what was expected.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <streambuf>
#include <string>
#include <vector>

#include "envelope.hpp"
#include "io/report.hpp"
#include "io/scenario_toml.hpp"
#include "io/sensor_log.hpp"
#include "sinsalign/sim/simulation.hpp"
#include "support/cli.hpp"
#include "support/temp_dir.hpp"
#include "test_helpers.hpp"
using namespace sinsalign;
using io::LogFormat;
using namespace sinsalign::testing;  // tests/support
namespace fs = std::filesystem;

namespace {

// --- files --------------------------------------------------------------------------------------

/// A fresh directory of this test under /tmp, removed at the end of the test.
std::string seed_toml() { return std::string(SINSALIGN_SOURCE_DIR) + "/scenarios/seed.toml"; }

std::vector<std::string> read_lines(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::vector<std::string> lines;
    std::string l;
    while (std::getline(in, l)) lines.push_back(l);
    return lines;
}

void write_lines(const std::string& path, const std::vector<std::string>& lines,
                 bool final_newline = true) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    for (size_t i = 0; i < lines.size(); ++i) {
        out << lines[i];
        if (i + 1 < lines.size() || final_newline) out << '\n';
    }
}

void write_text(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
}

/// The seed's case cut to 2 s (2000 ticks): enough rows to damage anywhere, quick to run.
Scenario short_scenario() {
    Scenario s = sinsalign::testing::seed_scenario();
    s.timing.duration_s = 2.0;
    s.timing.average_from_s = 1.0;
    return s;
}

/// The raw log of a scenario as lines, and the 1-based line number of data row 1.
struct Log {
    std::vector<std::string> lines;
    long first_row_line = 0;
    /// Line number of data row k (1-based) and its index in `lines`.
    long line_of(long k) const { return first_row_line + k - 1; }
    std::string& row(long k) { return lines[static_cast<size_t>(line_of(k) - 1)]; }
};

Log make_log(const Scenario& s, LogFormat f, const TempDir& tmp) {
    const std::string p = tmp.path(std::string("base_") + io::log_format_name(f) + ".csv");
    io::write_raw_log(s, "short", p, f);
    Log log;
    log.lines = read_lines(p);
    for (size_t i = 0; i < log.lines.size(); ++i) {
        if (log.lines[i] == io::log_header(f)) {
            log.first_row_line = static_cast<long>(i) + 2;
            break;
        }
    }
    EXPECT_GT(log.first_row_line, 1);
    EXPECT_EQ(static_cast<long>(log.lines.size()), log.first_row_line - 1 + s.timing.ticks_t1());
    return log;
}

/// Aligning on `path` must be refused with "path:line: ..." containing `what`.
void expect_refused(const Scenario& s, const std::string& path, long line, const std::string& what,
                    LogFormat f = LogFormat::automatic) {
    try {
        io::align_from_log(s, path, f);
        ADD_FAILURE() << "accepted a damaged log; expected " << path << ":" << line << ": " << what;
    } catch (const io::InputError& e) {
        const std::string msg = e.what();
        const std::string where = line > 0 ? path + ":" + std::to_string(line) + ": " : path + ": ";
        EXPECT_EQ(msg.rfind(where, 0), 0u)
            << "message: " << msg << "\nexpected it to start with " << where;
        EXPECT_NE(msg.find(what), std::string::npos)
            << "message: " << msg << "\nexpected it to contain: " << what;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
    }
}

// --- comparing runs -----------------------------------------------------------------------------

void flatten(const nlohmann::ordered_json& j, const std::string& at,
             std::vector<std::pair<std::string, double>>& out) {
    if (j.is_object()) {
        for (const auto& [k, v] : j.items()) flatten(v, at + "/" + k, out);
    } else if (j.is_array()) {
        for (size_t i = 0; i < j.size(); ++i) flatten(j[i], at + "/" + std::to_string(i), out);
    } else if (j.is_number()) {
        out.emplace_back(at, j.get<double>());
    }
}

std::vector<std::pair<std::string, double>> numbers(const nlohmann::ordered_json& j) {
    std::vector<std::pair<std::string, double>> out;
    flatten(j, "", out);
    return out;
}

/// Every JSON number of `b` equals that of `a` to `rel` relative. The fields "minus_analytic"
/// and "minus_truth" are differences of two numbers that agree to several digits: their error is
/// the error of the filter value, so they are held to `rel` of the size of that value (the
/// matching entry of "filter"), which the comparison of "filter" checks separately.
void expect_same_numbers(const nlohmann::ordered_json& a, const nlohmann::ordered_json& b,
                         double rel) {
    const auto na = numbers(a);
    const auto nb = numbers(b);
    ASSERT_EQ(na.size(), nb.size());
    const auto operand = [&](const std::string& key) {
        // /filter/minus_x/NAME[/i] -> /filter/NAME[/i]
        for (const char* d : {"/minus_analytic", "/minus_truth"}) {
            const auto p = key.find(d);
            if (p != std::string::npos) return key.substr(0, p) + key.substr(p + std::strlen(d));
        }
        return std::string();
    };
    for (size_t i = 0; i < na.size(); ++i) {
        ASSERT_EQ(na[i].first, nb[i].first);
        const double x = na[i].second, y = nb[i].second;
        double scale = std::max(std::abs(x), std::abs(y));
        const std::string op = operand(na[i].first);
        if (!op.empty()) {
            for (const auto& [k, v] : na)
                if (k == op) scale = std::max(scale, std::abs(v));
        }
        if (rel == 0.0)
            EXPECT_EQ(x, y) << na[i].first;
        else
            EXPECT_LE(std::abs(x - y), rel * scale) << na[i].first << ": " << x << " vs " << y;
    }
}

nlohmann::ordered_json json_of(const Scenario& s, const AlignmentRun& r) {
    return io::alignment_json(s, r, true);
}

void expect_same_history(const std::vector<HistoryRow>& a, const std::vector<HistoryRow>& b) {
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a[i].t_s, b[i].t_s);
        ASSERT_TRUE((a[i].rate == b[i].rate).all()) << "row " << i;
        ASSERT_TRUE((a[i].chi_f == b[i].chi_f).all()) << "row " << i;
        ASSERT_TRUE((a[i].mean == b[i].mean).all()) << "row " << i;
    }
}

/// simulate --raw, then align on the log: counts bit for bit, increments to 1e-9.
void round_trip(const Scenario& s, const TempDir& tmp) {
    const AlignmentRun sim = simulate_alignment(s, sinsalign::testing::with_history());
    const std::vector<HistoryRow>& h_sim = sim.history;
    const auto j_sim = json_of(s, sim);
    for (LogFormat f : {LogFormat::counts, LogFormat::increments}) {
        SCOPED_TRACE(io::log_format_name(f));
        const std::string p = tmp.path(std::string("raw_") + io::log_format_name(f) + ".csv");
        const AlignmentRun written =
            io::write_raw_log(s, "test", p, f, sinsalign::testing::with_history());
        const std::vector<HistoryRow>& h_w = written.history;
        expect_same_numbers(j_sim, json_of(s, written), 0.0);  // writing changes nothing
        expect_same_history(h_sim, h_w);
        const AlignmentRun from_log =
            io::align_from_log(s, p, LogFormat::automatic, sinsalign::testing::with_history());
        const std::vector<HistoryRow>& h_log = from_log.history;
        if (f == LogFormat::counts) {
            expect_same_numbers(j_sim, json_of(s, from_log), 0.0);
            expect_same_history(h_sim, h_log);
        } else {
            expect_same_numbers(j_sim, json_of(s, from_log), 1e-9);
        }
        EXPECT_EQ(from_log.filter.averaged_steps, sim.filter.averaged_steps);
    }
}

}  // namespace

// --- the same numbers as the simulated run -------------------------------------------------------

TEST(RawLog, SeedCaseFromTheLogGivesTheSimulatedNumbers) {
    TempDir tmp;
    round_trip(io::load_scenario(seed_toml()), tmp);
}

TEST(RawLog, EnvelopeCasesFromTheLogGiveTheSimulatedNumbers) {
    TempDir tmp;
    round_trip(
        io::load_scenario(std::string(SINSALIGN_SOURCE_DIR) + "/scenarios/envelope_example.toml"),
        tmp);
    Rng rng(7007);
    round_trip(sinsalign::testing::envelope_scenario(rng), tmp);
}

TEST(RawLog, IncrementSumKeepsLongSumsExact) {
    // 10^7 increments of 0.1: a plain running sum drifts by ~1e-6 relative, the compensated one
    // stays at the correctly rounded total.
    io::IncrementSum sum;
    Array6 inc = Array6::Constant(0.1);
    inc[5] = -0.001;
    for (int i = 0; i < 10000000; ++i) sum.add(inc);
    EXPECT_EQ(sum.value()[0], 1e6);
    EXPECT_EQ(sum.value()[5], -1e4);
}

TEST(RawLog, WriterStreamsRowsAsTheyAreSimulated) {
    // A stream that keeps nothing: the writer hands rows on in blocks and holds no run in memory.
    struct Counting : std::streambuf {
        std::size_t bytes = 0, writes = 0, newlines = 0;
        std::streamsize xsputn(const char* s, std::streamsize n) override {
            bytes += static_cast<std::size_t>(n);
            ++writes;
            newlines += static_cast<std::size_t>(std::count(s, s + n, '\n'));
            return n;
        }
        int overflow(int c) override {
            if (c != EOF) {
                ++bytes;
                if (c == '\n') ++newlines;
            }
            return c;
        }
    } sink;
    std::ostream os(&sink);
    const Scenario s = sinsalign::testing::seed_scenario();
    io::LogWriter w(os, LogFormat::counts, s, "seed");
    const AlignmentRun r = io::simulate_with_log(s, w);
    EXPECT_EQ(w.ticks(), s.timing.ticks_t1());
    EXPECT_EQ(sink.newlines,
              static_cast<std::size_t>(s.timing.ticks_t1()) + 10);  // 9 comments + header
    EXPECT_GT(sink.writes, 50u);  // many blocks of at most 256 KiB, not one at the end
    expect_same_numbers(json_of(s, simulate_alignment(s)), json_of(s, r), 0.0);
}

// --- formats, headers, comments ------------------------------------------------------------------

TEST(RawLog, FormatNames) {
    EXPECT_EQ(io::parse_log_format("counts"), LogFormat::counts);
    EXPECT_EQ(io::parse_log_format("increments"), LogFormat::increments);
    EXPECT_EQ(io::parse_log_format("auto"), LogFormat::automatic);
    EXPECT_THROW(io::parse_log_format("pulses"), io::InputError);
    EXPECT_STREQ(io::log_header(LogFormat::counts),
                 "t_s,gyro_x_pulses,gyro_y_pulses,gyro_z_pulses,accel_x_pulses,accel_y_pulses,"
                 "accel_z_pulses");
    EXPECT_STREQ(io::log_header(LogFormat::increments),
                 "t_s,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps,dv_z_mps");
}

TEST(RawLog, FormatComesFromTheHeaderOrMustMatchIt) {
    TempDir tmp;
    const Scenario s = short_scenario();
    const Log counts = make_log(s, LogFormat::counts, tmp);
    const std::string p = tmp.path("counts.csv");
    write_lines(p, counts.lines);
    {
        io::LogSpec spec;
        spec.t1_s = s.timing.sample_period_s;
        spec.pulses = s.pulses;
        io::LogTicks r(p, spec);
        EXPECT_EQ(r.format(), LogFormat::counts);
        io::LogTick t;
        ASSERT_TRUE(r.next(t));
        EXPECT_EQ(t.row, 1);
        EXPECT_EQ(t.index, 1);
        EXPECT_EQ(r.line(), counts.first_row_line);
        EXPECT_EQ(t.time_s, s.timing.sample_period_s);
    }
    EXPECT_NO_THROW(io::align_from_log(s, p, LogFormat::counts));
    expect_refused(s, p, counts.first_row_line - 1,
                   "this is the header of the counts format: expected the increments header",
                   LogFormat::increments);
}

TEST(RawLog, ForeignLogWithoutMetadataCrlfAndSpacesIsAccepted) {
    // A log as another tool may write it: free comments only, CRLF line ends, spaces after the
    // commas and around the header names, a leading '+'.
    TempDir tmp;
    const Scenario s = short_scenario();
    const Log inc = make_log(s, LogFormat::increments, tmp);
    std::vector<std::string> lines = {
        "# exported by some INS tool", "#",
        "t_s, dtheta_x_rad , dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps,dv_z_mps"};
    for (long k = 1; k <= s.timing.ticks_t1(); ++k) {
        std::string row = inc.lines[static_cast<size_t>(inc.line_of(k) - 1)];
        std::string spaced;
        for (char c : row) {
            spaced += c;
            if (c == ',') spaced += ' ';
        }
        lines.push_back((k == 3 ? "+" : "") + spaced + "\r");
    }
    const std::string p = tmp.path("foreign.csv");
    write_lines(p, lines);
    const std::string q = tmp.path("plain.csv");
    write_lines(q, inc.lines);
    const auto a = json_of(s, io::align_from_log(s, p, LogFormat::increments));
    const auto b = json_of(s, io::align_from_log(s, q, LogFormat::automatic));
    expect_same_numbers(a, b, 0.0);
}

TEST(RawLog, RepeatedFieldTextsReadAsTheirValues) {
    // The reader's memos of field and row texts (io::FieldMemo, io::RowMemo): texts of every
    // length repeated across rows and columns, with and without a space after the comma, give
    // the value parse_real() gives each text; a damaged row after its texts were seen is still
    // refused with its message.
    TempDir tmp;
    const double t1 = 0.001;
    const std::vector<std::string> texts = {"0",
                                            "0.007",
                                            "-0.001",
                                            "4.84813681109536e-07",
                                            "-9.69627362219072e-07",
                                            "0.009000000000000001",
                                            "1234.5",
                                            "0.0123456789012345678",
                                            "0.12345678",
                                            "-1.5e3",
                                            "0.5"};
    std::vector<std::string> lines = {io::log_header(LogFormat::increments)};
    std::vector<std::array<std::string, 6>> rows;
    for (long k = 1; k <= 400; ++k) {
        std::array<std::string, 6> r;
        std::string line = io::shortest(io::tick_time(k, t1));
        for (std::size_t i = 0; i < 6; ++i) {
            r[i] = texts[static_cast<std::size_t>(k * 7 + static_cast<long>(i) * (k % 5)) %
                         texts.size()];
            line += (k % 3 == 0 ? ", " : ",") + r[i];
        }
        rows.push_back(r);
        lines.push_back(line);
    }
    const std::string p = tmp.path("repeated.csv");
    write_lines(p, lines);
    io::LogSpec spec;
    spec.t1_s = t1;
    io::LogTicks ticks(p, spec);
    io::LogTick t;
    for (const auto& r : rows) {
        ASSERT_TRUE(ticks.next(t));
        for (std::size_t i = 0; i < 6; ++i) {
            double want = 0.0;
            ASSERT_EQ(io::parse_real(r[i].data(), r[i].data() + r[i].size(), want),
                      io::NumberError::none);
            EXPECT_EQ(std::memcmp(&want, &t.increment[static_cast<int>(i)], sizeof want), 0)
                << "row " << t.row << " field " << i << " = " << r[i];
        }
    }
    EXPECT_FALSE(ticks.next(t));
    const std::string seen = lines[1].substr(lines[1].find(','));  // a row text read before
    const std::pair<std::string, std::string> damage[] = {
        {",0.007x,0,0,0,0,0", ":402: dtheta_x_rad = '0.007x'"},
        {seen, ":402: t_s = '0.4o1'"},
        {seen + ",0", ":402: 8 fields, expected 7"}};
    for (const auto& [row, message] : damage) {
        std::vector<std::string> bad = lines;
        bad.push_back((row == damage[1].first ? std::string("0.4o1") : io::shortest(0.401)) + row);
        write_lines(p, bad);
        io::LogTicks damaged(p, spec);
        for (std::size_t k = 0; k < rows.size(); ++k) ASSERT_TRUE(damaged.next(t));
        try {
            damaged.next(t);
            ADD_FAILURE() << "the damaged row was read: " << row;
        } catch (const io::InputError& e) {
            EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
        }
    }
}

// --- damage: each refused with its line ----------------------------------------------------------

class Damage : public ::testing::Test {
  protected:
    void SetUp() override {
        s = short_scenario();
        counts = make_log(s, LogFormat::counts, tmp);
        inc = make_log(s, LogFormat::increments, tmp);
        path = tmp.path("damaged.csv");
    }
    TempDir tmp;
    Scenario s;
    Log counts, inc;
    std::string path;
};

TEST_F(Damage, FieldThatIsNotANumber) {
    Log l = counts;
    l.row(5) = "0.005,0,0,-1,3x,32,-5";
    write_lines(path, l.lines);
    expect_refused(s, path, l.line_of(5), "accel_x_pulses = '3x': expected an integer");
    l = inc;
    l.row(17) = "0.017,0,abc,0,0.007,0.007,-0.001";
    write_lines(path, l.lines);
    expect_refused(s, path, l.line_of(17), "dtheta_y_rad = 'abc': expected a number (rad)");
    l.row(17) = "0.017,0,0,0,0.007,,-0.001";
    write_lines(path, l.lines);
    expect_refused(s, path, l.line_of(17), "dv_y_mps = '': expected a number (m/s)");
}

TEST_F(Damage, CountThatIsNotAnInteger) {
    Log l = counts;
    l.row(1234) = "1.234,0,0,-1,8638.5,7403,-1234";
    write_lines(path, l.lines);
    expect_refused(s, path, l.line_of(1234), "accel_x_pulses = '8638.5': expected an integer");
    l.row(1234) = "1.234,0,0,-1,99999999999999999999,7403,-1234";
    write_lines(path, l.lines);
    expect_refused(s, path, l.line_of(1234), "out of the range of a 64-bit count");
}

TEST_F(Damage, MissingField) {
    Log l = counts;
    l.row(700) = "0.7,0,0,-1,4900,4200";
    write_lines(path, l.lines);
    expect_refused(s, path, l.line_of(700), "6 fields, expected 7: t_s,gyro_x_pulses");
}

TEST_F(Damage, ExtraField) {
    Log l = inc;
    l.row(701) += ",0";
    write_lines(path, l.lines);
    expect_refused(s, path, l.line_of(701), "8 fields, expected 7: t_s,dtheta_x_rad");
}

TEST_F(Damage, EmptyLine) {
    Log l = counts;
    l.row(50) = "";
    write_lines(path, l.lines);
    expect_refused(s, path, l.line_of(50), "empty line: expected a row of 7 fields");
}

TEST_F(Damage, TimeThatDoesNotIncrease) {
    Log l = counts;
    const std::string dup = l.row(300);
    l.lines.insert(l.lines.begin() + l.line_of(300), dup);  // row 300 twice
    write_lines(path, l.lines);
    expect_refused(
        s, path, l.line_of(301),
        "t_s = 0.3 does not increase (previous row t_s = 0.3): expected t_s = 0.301 = 301 * t1_s");
    l = inc;
    std::swap(l.row(400), l.row(401));
    write_lines(path, l.lines);
    expect_refused(s, path, l.line_of(400), "gap: t_s = 0.401 is tick 401, 1 tick of T1 missing");
    l = inc;
    std::swap(l.row(400), l.row(401));
    l.row(400).replace(0, 5, "0.400");  // row 400 right, row 401 then steps back to 0.4
    write_lines(path, l.lines);
    expect_refused(s, path, l.line_of(401), "t_s = 0.4 does not increase");
}

TEST_F(Damage, TimeOffTheT1Grid) {
    Log l = inc;
    l.row(11).replace(0, 5, "0.0115");
    write_lines(path, l.lines);
    expect_refused(s, path, l.line_of(11),
                   "t_s = 0.0115: expected t_s = 0.011 = 11 * t1_s to within 1e-6 * t1_s (row 11, "
                   "t1_s = 0.001 s)");
    l = counts;
    l.row(1).replace(0, 5, "0");  // the first row is the end of tick 1, not t = 0
    write_lines(path, l.lines);
    expect_refused(s, path, l.line_of(1), "t_s = 0: expected t_s = 0.001 = 1 * t1_s");
}

TEST_F(Damage, GapInTheStream) {
    Log l = counts;
    l.lines.erase(l.lines.begin() + l.line_of(100) - 1, l.lines.begin() + l.line_of(103) - 1);
    write_lines(path, l.lines);  // rows 100-102 missing: row 103 is where row 100 should be
    expect_refused(s, path, l.line_of(100), "gap: t_s = 0.103 is tick 103, 3 ticks of T1 missing");
}

TEST_F(Damage, LogShorterThanTheScenario) {
    Log l = inc;
    l.lines.resize(static_cast<size_t>(l.line_of(1500)));
    write_lines(path, l.lines);
    expect_refused(s, path, l.line_of(1501),
                   "the log ends after 1500 rows (t_s = 1.5): expected 2000 rows, up to t_s = "
                   "timing.duration_s = 2 s");
    l.lines.resize(static_cast<size_t>(l.first_row_line - 1));  // header only
    write_lines(path, l.lines);
    expect_refused(s, path, l.first_row_line, "the log ends after 0 rows");
}

TEST_F(Damage, LogLongerThanTheScenario) {
    Log l = counts;
    l.lines.push_back("2.001,0,0,-1,14007,12006,-2001");
    write_lines(path, l.lines);
    expect_refused(s, path, l.line_of(2001), "row 2001 (t_s = 2.001) is beyond the scenario's end");
}

TEST_F(Damage, NanAndInfinity) {
    Log l = inc;
    l.row(999) = "0.999,0,0,0,nan,0.007,-0.001";
    write_lines(path, l.lines);
    expect_refused(s, path, l.line_of(999), "dv_x_mps = 'nan': expected a finite number (m/s)");
    l.row(999) = "0.999,0,-inf,0,0.007,0.007,-0.001";
    write_lines(path, l.lines);
    expect_refused(s, path, l.line_of(999), "dtheta_y_rad = '-inf': expected a finite number");
    l.row(999) = "nan,0,0,0,0.007,0.007,-0.001";
    write_lines(path, l.lines);
    expect_refused(s, path, l.line_of(999), "t_s = 'nan': expected a finite number (s)");
    l.row(999) = "0.999,1e400,0,0,0.007,0.007,-0.001";
    write_lines(path, l.lines);
    expect_refused(s, path, l.line_of(999), "dtheta_x_rad = '1e400': out of the range of a double");
    l = counts;
    l.row(998) = "0.998,0,NaN,-1,6986,5988,-998";
    write_lines(path, l.lines);
    expect_refused(s, path, l.line_of(998), "gyro_y_pulses = 'NaN': expected an integer");
}

TEST_F(Damage, LastRowCutShort) {
    Log l = counts;
    l.lines.back().resize(l.lines.back().size() - 3);  // the file ends in the middle of a number
    write_lines(path, l.lines, /*final_newline=*/false);
    expect_refused(s, path, l.line_of(2000), "the last line has no newline: the log is cut short");
}

TEST_F(Damage, HeaderAndEmptyFile) {
    Log l = counts;
    l.lines[static_cast<size_t>(l.first_row_line - 2)] =
        "t_s,gyro_x_pulses,gyro_y_pulses,gyro_z_pulses,accel_x_pulses,accel_y_pulses";
    write_lines(path, l.lines);
    expect_refused(s, path, l.first_row_line - 1, "expected the header 't_s,gyro_x_pulses");
    write_lines(path, {"0.001,0,0,-1,7,6,-1"});  // no header at all
    expect_refused(s, path, 1, "header '0.001,0,0,-1,7,6,-1': expected the header");
    write_text(path, "");
    expect_refused(s, path, 1, "no header: expected the header");
    write_text(path, "# only a comment\n");
    expect_refused(s, path, 2, "no header");
    expect_refused(s, tmp.path("nosuch.csv"), 0, "cannot open file (No such file or directory)");
}

TEST_F(Damage, MetadataOfAnotherScenario) {
    Log l = counts;
    const auto meta_line = [&](const std::string& key) {
        for (size_t i = 0; i < l.lines.size(); ++i)
            if (l.lines[i].rfind("# " + key + " = ", 0) == 0) return static_cast<long>(i) + 1;
        return 0L;
    };
    const long a = meta_line("accel_pulse_mps");
    ASSERT_GT(a, 0);
    l.lines[static_cast<size_t>(a - 1)] = "# accel_pulse_mps = 0.0005";
    write_lines(path, l.lines);
    expect_refused(s, path, a,
                   "accel_pulse_mps = 0.0005: the scenario's accel.quantum_mps gives 0.001 m/s");
    l = counts;
    const long t = meta_line("ticks");
    l.lines[static_cast<size_t>(t - 1)] = "# ticks = 600000";
    write_lines(path, l.lines);
    expect_refused(s, path, t, "ticks = 600000: expected 2000");
    l = counts;
    const long t1 = meta_line("t1_s");
    l.lines[static_cast<size_t>(t1 - 1)] = "# t1_s = 0.002";
    write_lines(path, l.lines);
    expect_refused(s, path, t1, "t1_s = 0.002: the scenario's timing.t1_s gives 0.001 s");
}

// --- the command line: exit status, message, no output file --------------------------------------

namespace {

/// The --data option is wired into the CLI's `command` (apps/cli/main.cpp, fly.cpp).
bool cli_reads_logs(const TempDir& tmp, const std::string& command = "align") {
    const std::string out = tmp.path("help.txt");
    const std::string cmd = "'" + cli_path() + "' " + command + " --help >'" + out + "' 2>&1";
    if (std::system(cmd.c_str()) != 0) return false;
    std::ifstream in(out);
    std::string text;
    std::getline(in, text, '\0');
    return text.find("--data") != std::string::npos;
}

/// Runs the CLI with `args` (standard output dropped) and returns its peak resident memory in KiB,
/// or -1 when it fails.
long max_rss_kib(const std::vector<std::string>& args) {
    std::vector<std::string> all = {cli_path()};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) return -1;
    int status = 0;
    rusage ru{};
    if (::wait4(pid, &status, 0, &ru) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        return -1;
    return ru.ru_maxrss;
}

nlohmann::ordered_json read_json(const std::string& path) {
    std::ifstream in(path);
    return nlohmann::ordered_json::parse(in);
}

}  // namespace

TEST(RawLogCli, SimulateRawThenAlignOnItGivesTheSameJson) {
    TempDir tmp;
    ASSERT_TRUE(cli_reads_logs(tmp)) << "align --data is missing from the CLI";
    const std::string scen = seed_toml();
    const Scenario s = io::load_scenario(scen);
    ASSERT_EQ(run_cli("align '" + scen + "' -q --json '" + tmp.path("sim.json") + "'", tmp).status,
              0);
    const auto sim = read_json(tmp.path("sim.json"));
    for (const char* f : {"counts", "increments"}) {
        SCOPED_TRACE(f);
        const std::string raw = tmp.path(std::string(f) + ".csv");
        const std::string js = tmp.path(std::string(f) + ".json");
        const CliRun w =
            run_cli("simulate '" + scen + "' --raw '" + raw + "' --raw-format " + f, tmp);
        ASSERT_EQ(w.status, 0) << w.err;
        EXPECT_EQ(static_cast<long>(read_lines(raw).size()), s.timing.ticks_t1() + 10);
        const CliRun a =
            run_cli("align '" + scen + "' -q --data '" + raw + "' --json '" + js + "'", tmp);
        ASSERT_EQ(a.status, 0) << a.err;
        auto log = read_json(js);
        EXPECT_EQ(log["data_file"], raw);
        EXPECT_TRUE(log["log_checks"]["findings"].empty()) << log["log_checks"].dump();
        log.erase("log_checks");  // only a run on a log has it (tests/test_real_logs.cpp)
        EXPECT_EQ(log["log_window"]["chosen"], "whole");
        EXPECT_EQ(log["log_window"]["rows"].get<long>(), s.timing.ticks_t1());
        log.erase("log_window");
        expect_same_numbers(sim, log, std::string(f) == "counts" ? 0.0 : 1e-9);
    }
}

TEST(RawLogCli, DamagedLogIsRefusedAndNothingIsWritten) {
    TempDir tmp;
    ASSERT_TRUE(cli_reads_logs(tmp)) << "align --data is missing from the CLI";
    const std::string scen = seed_toml();
    const std::string raw = tmp.path("raw.csv");
    ASSERT_EQ(run_cli("simulate '" + scen + "' --raw '" + raw + "'", tmp).status, 0);
    std::vector<std::string> lines = read_lines(raw);
    const std::string out_dir = tmp.path("out");
    fs::create_directories(out_dir);
    const std::string js = out_dir + "/result.json";
    const std::string csv = out_dir + "/history.csv";
    struct Case {
        const char* name;
        std::function<void(std::vector<std::string>&)> damage;
        long line;
        const char* what;
    };
    const long first = 11;  // 9 comment lines, the header, then row 1
    const std::vector<Case> cases = {
        {"not a number", [](auto& l) { l[60] = "0.053,0,0,-1,37x,318,-53"; }, 61,
         "accel_x_pulses = '37x': expected an integer"},
        {"gap", [&](auto& l) { l.erase(l.begin() + first - 1 + 99); }, first + 99,
         "gap: t_s = 0.101 is tick 101, 1 tick of T1 missing"},
        {"short", [](auto& l) { l.resize(l.size() - 10); }, 600000 - 10 + first,
         "the log ends after 599990 rows"},
        {"nan", [](auto& l) { l[40000] = "39.993,0,0,-1,nan,0,0"; }, 40001,
         "accel_x_pulses = 'nan': expected an integer"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        std::vector<std::string> l = lines;
        c.damage(l);
        const std::string bad = tmp.path("bad.csv");
        write_lines(bad, l);
        const CliRun e = run_cli(
            "align '" + scen + "' -q --data '" + bad + "' --json '" + js + "' --csv '" + csv + "'",
            tmp);
        EXPECT_EQ(e.status, 2);
        EXPECT_NE(e.err.find(bad + ":" + std::to_string(c.line) + ": "), std::string::npos)
            << e.err;
        EXPECT_NE(e.err.find(c.what), std::string::npos) << e.err;
        EXPECT_EQ(std::count(e.err.begin(), e.err.end(), '\n'), 1) << e.err;
        EXPECT_TRUE(fs::is_empty(out_dir)) << "an output file was written";
    }
}

TEST(RawLogCli, MemoryStaysFlatWhateverTheLogLength) {
    // 120 s and 600 s of log: a reader that kept the rows would need 27 MB more for the longer.
    TempDir tmp;
    ASSERT_TRUE(cli_reads_logs(tmp)) << "align --data is missing from the CLI";
    std::ifstream in(seed_toml());
    std::string toml;
    std::getline(in, toml, '\0');
    const auto set = [&](const std::string& key, const std::string& value) {
        const auto p = toml.find("\n" + key + " = ");
        ASSERT_NE(p, std::string::npos) << key;
        toml.replace(p + 1, toml.find('\n', p + 1) - p - 1, key + " = " + value);
    };
    set("duration_s", "120.0");
    set("average_from_s", "90.0");
    const std::string short_toml = tmp.path("short.toml");
    write_text(short_toml, toml);
    long rss[2] = {0, 0};
    const std::string tomls[2] = {short_toml, seed_toml()};
    for (int i = 0; i < 2; ++i) {
        const std::string raw = tmp.path("raw" + std::to_string(i) + ".csv");
        ASSERT_EQ(run_cli("simulate '" + tomls[i] + "' --raw '" + raw + "'", tmp).status, 0);
        rss[i] = max_rss_kib({"align", tomls[i], "-q", "--data", raw});
        ASSERT_GT(rss[i], 0);
        fs::remove(raw);
    }
    RecordProperty("max_rss_kib_120s", std::to_string(rss[0]));
    RecordProperty("max_rss_kib_600s", std::to_string(rss[1]));
    EXPECT_LT(std::abs(rss[1] - rss[0]), 4096)
        << rss[0] << " KiB for 120 s, " << rss[1] << " KiB for 600 s";
}

TEST(RawLogCli, FlyFromTheLoggedAlignmentGivesTheSameJson) {
    // fly --data: the alignment from the log, the flight simulated as in a plain run.
    TempDir tmp;
    ASSERT_TRUE(cli_reads_logs(tmp, "fly")) << "fly --data is missing from the CLI";
    const std::string scen = std::string(SINSALIGN_SOURCE_DIR) + "/scenarios/seed_flight.toml";
    const std::string raw = tmp.path("raw.csv");
    ASSERT_EQ(run_cli("simulate '" + scen + "' --raw '" + raw + "'", tmp).status, 0);
    const CliRun a = run_cli("fly '" + scen + "' -q --json '" + tmp.path("sim.json") + "'", tmp);
    ASSERT_EQ(a.status, 0) << a.err;
    const CliRun b = run_cli(
        "fly '" + scen + "' -q --data '" + raw + "' --json '" + tmp.path("log.json") + "'", tmp);
    ASSERT_EQ(b.status, 0) << b.err;
    expect_same_numbers(read_json(tmp.path("sim.json")), read_json(tmp.path("log.json")), 0.0);
    std::vector<std::string> l = read_lines(raw);
    l.resize(l.size() / 2);
    write_lines(raw, l);
    const CliRun c = run_cli(
        "fly '" + scen + "' -q --data '" + raw + "' --json '" + tmp.path("bad.json") + "'", tmp);
    EXPECT_EQ(c.status, 2);
    EXPECT_NE(c.err.find(raw + ":" + std::to_string(l.size() + 1) + ": the log ends after"),
              std::string::npos)
        << c.err;
    EXPECT_FALSE(fs::exists(tmp.path("bad.json")));
}
