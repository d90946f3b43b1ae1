// Issue 21 (all but the log reading path): no wrong answer with exit 0, no lost work. Each test
// is a finding of the campaign (docs of the reproducers: the findings table of the issue's
// closing note) and failed before its fix.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "io/errors.hpp"
#include "io/interrupt.hpp"
#include "io/output.hpp"
#include "io/scenario_toml.hpp"
#include "sinsalign/core/text.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/estimator/log_checks.hpp"
#include "sinsalign/sim/dispersion.hpp"
#include "sinsalign/sim/montecarlo.hpp"
#include "support/cli.hpp"
#include "support/temp_dir.hpp"
#include "support/text.hpp"

using namespace sinsalign;
using sinsalign::testing::Cli;
using sinsalign::testing::CliRun;
using sinsalign::testing::one_line_error;
using sinsalign::testing::read_text;
using sinsalign::testing::replace;
using sinsalign::testing::short_seed;
using sinsalign::testing::source_file;
using sinsalign::testing::TempDir;
using sinsalign::testing::write_text;
namespace fs = std::filesystem;

namespace {

/// The hidden temporary files of the output transaction in `dir` (".NAME.<hex>.tmp").
std::vector<std::string> temporaries(const fs::path& dir) {
    std::vector<std::string> v;
    for (const auto& n : TempDir::entries_of(dir))
        if (n.size() > 4 && n[0] == '.' && n.compare(n.size() - 4, 4, ".tmp") == 0) v.push_back(n);
    return v;
}

}  // namespace

// --- outputs all or nothing: a refused rename of the second file --------------------------------

TEST(OutputsAllOrNothing, SecondRenameRefusedTakesTheFirstBack) {
    for (const bool first_exists : {true, false}) {
        TempDir d;
        if (first_exists) write_text(d / "a.json", "old a\n");
        write_text(d / "b.csv", "old b\n");
        io::OutputTransaction out;
        out.add(d / "a.json", [](std::ostream& os) { os << "new a\n"; });
        out.add(d / "b.csv", [&](std::ostream& os) {
            os << "new b\n";
            // the second target stops being a file before the renames: its rename is refused
            fs::remove(d / "b.csv");
            fs::create_directory(d / "b.csv");
        });
        try {
            out.commit();
            ADD_FAILURE() << "the commit succeeded";
        } catch (const io::InputError& e) {
            const std::string m = e.what();
            EXPECT_EQ(m.rfind(d / "b.csv" + ": cannot ", 0), 0u) << m;  // names the file
            EXPECT_NE(m.find("no output was written"), std::string::npos) << m;
        }
        if (first_exists) {
            EXPECT_EQ(read_text(d / "a.json"), "old a\n");
            EXPECT_EQ(d.entries(), (std::vector<std::string>{"a.json", "b.csv"}));
        } else {
            EXPECT_EQ(d.entries(), std::vector<std::string>{"b.csv"});
        }
        EXPECT_TRUE(fs::is_directory(d.path() / "b.csv"));
    }
}

TEST(OutputsCli, ImmutableSecondTargetChangesNothing) {
    TempDir d;
    write_text(d / "s.toml", short_seed());
    write_text(d / "a.json", "old a\n");
    write_text(d / "b.csv", "old b\n");
    // an immutable file refuses to be replaced, even by root (a sticky directory does not)
    if (std::system(("chattr +i '" + (d / "b.csv") + "' 2>/dev/null").c_str()) != 0)
        GTEST_SKIP() << "chattr +i needs root and a filesystem with the attribute";
    Cli cli(d);
    const CliRun r =
        cli.run({"align", d / "s.toml", "-q", "--json", d / "a.json", "--csv", d / "b.csv"});
    (void)std::system(("chattr -i '" + (d / "b.csv") + "'").c_str());
    EXPECT_TRUE(one_line_error(r));
    EXPECT_NE(r.err.find(d / "b.csv: cannot replace the file (Operation not permitted)"),
              std::string::npos)
        << r.err;
    EXPECT_TRUE(read_text(d / "a.json") == "old a\n") << "a.json was replaced";
    EXPECT_TRUE(read_text(d / "b.csv") == "old b\n") << "b.csv was replaced";
    EXPECT_EQ(d.entries(), (std::vector<std::string>{"a.json", "b.csv", "s.toml"}));
}

// --- an output that is an input is refused before anything runs --------------------------------

TEST(OutputsCli, AnOutputThatIsAnInputIsRefusedBeforeAnythingRuns) {
    TempDir d;
    write_text(d / "s.toml", short_seed());
    write_text(d / "mc.toml", short_seed(read_text(source_file("scenarios/seed_montecarlo.toml"))));
    write_text(d / "fly.toml", short_seed(read_text(source_file("scenarios/seed_flight.toml"))));
    Cli cli(d);
    ASSERT_EQ(cli.run({"simulate", d / "s.toml", "--raw", d / "log.csv"}).status, 0);
    fs::create_symlink("s.toml", d.path() / "link.toml");
    fs::create_directory(d.path() / "plots");
    fs::create_hard_link(d.path() / "log.csv", d.path() / "plots/history.csv");
    fs::create_directory(d.path() / "responses");
    fs::create_hard_link(d.path() / "s.toml", d.path() / "responses/filter_t.csv");
    const std::string cfg = source_file("scenarios/real_log_config.toml");
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
        {{"align", d / "s.toml", "--json", d / "s.toml"}, "s.toml"},
        {{"align", d / "link.toml", "--json", d.path().string() + "/./s.toml"}, "s.toml"},
        {{"align", d / "s.toml", "--csv", d / "link.toml"}, "s.toml"},
        {{"align", cfg, "--data", d / "log.csv", "--csv", d / "log.csv"}, "log.csv"},
        {{"align", cfg, "--data", d / "log.csv", "--plot", d / "plots"}, "log.csv"},
        {{"simulate", d / "s.toml", "--raw", d / "s.toml"}, "s.toml"},
        {{"simulate", d / "s.toml", "--csv", d / "link.toml"}, "s.toml"},
        {{"fly", d / "fly.toml", "--json", d / "fly.toml"}, "fly.toml"},
        {{"compare", d / "s.toml", "--csv", d / "s.toml"}, "s.toml"},
        {{"montecarlo", d / "mc.toml", "--runs", "2", "--seed", "1", "--csv", d / "mc.toml"},
         "mc.toml"},
        {{"sweep", d / "s.toml", "--set", "site.azimuth_deg=10,20", "--json", d / "s.toml"},
         "s.toml"},
        {{"filters", d / "s.toml", "--csv", d / "responses"}, "s.toml"},
    };
    for (const auto& [args, victim] : cases) {
        const std::string before = read_text(d / victim);
        const CliRun r = cli.run(args);
        EXPECT_TRUE(one_line_error(r)) << args[0] << " " << args.back();
        EXPECT_NE(r.err.find("is the input"), std::string::npos) << r.err;
        EXPECT_TRUE(r.out.empty()) << "ran before refusing: " << r.out;
        EXPECT_TRUE(read_text(d / victim) == before) << args[0] << " changed " << victim;
        EXPECT_TRUE(temporaries(d.path()).empty());
    }
}

// --- one signal handler: a second Ctrl-C while writing removes the temporary files --------------

TEST(SignalCleanup, SecondSigintWhileWritingRemovesTheTemporaries) {
    for (const bool campaign_over : {true, false}) {
        TempDir d;
        const pid_t pid = ::fork();
        ASSERT_GE(pid, 0);
        if (pid == 0) {
            io::install_interrupt_handlers();  // a campaign command
            if (campaign_over) io::end_interruptible();
            io::OutputTransaction out;
            out.add(d / "a.json", [](std::ostream& os) { os << "{}\n"; });
            out.add(d / "b.csv", [](std::ostream& os) {
                os << std::string(1 << 20, 'x');
                os.flush();
                ::raise(SIGINT);  // the first: recorded while the campaign is interruptible
                ::raise(SIGINT);  // the second (or the first after the campaign) ends it
            });
            out.commit();
            ::_exit(0);
        }
        int status = 0;
        ASSERT_EQ(::waitpid(pid, &status, 0), pid);
        EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT) << status;
        EXPECT_TRUE(d.entries().empty()) << d.entries().size() << " files left";
    }
}

TEST(InterruptCli, TwoSigintsWhileMontecarloWritesLeaveNoTemporary) {
    TempDir d;
    std::string mc = read_text(source_file("scenarios/seed_montecarlo.toml"));
    mc = replace(replace(mc, "duration_s = 600.0", "duration_s = 1.0"), "average_from_s = 450.0",
                 "average_from_s = 0.5");
    write_text(d / "mc.toml", mc);
    Cli cli(d);
    const pid_t pid =
        cli.start({"montecarlo", d / "mc.toml", "--runs", "400000", "--seed", "1", "--threads", "2",
                   "-q", "--csv", d / "runs.csv", "--json", d / "mc.json"});
    bool seen = false;
    for (int i = 0; i < 12000 && !seen; ++i) {  // until a temporary file exists (at most 120 s)
        seen = !temporaries(d.path()).empty();
        if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_TRUE(seen);
    ::kill(pid, SIGINT);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ::kill(pid, SIGINT);
    const CliRun r = cli.wait(pid);
    EXPECT_EQ(r.status, 130) << r.err;
    EXPECT_TRUE(temporaries(d.path()).empty()) << temporaries(d.path()).front();
}

// --- integer options: decimal digits in the range, nothing else ---------------------------------

TEST(CliOptions, IntegerOptionsAreStrictDecimal) {
    TempDir d;
    std::string mc = read_text(source_file("scenarios/seed_montecarlo.toml"));
    mc = replace(replace(mc, "duration_s = 600.0", "duration_s = 1.0"), "average_from_s = 450.0",
                 "average_from_s = 0.5");
    write_text(d / "mc.toml", mc);
    write_text(d / "s.toml", short_seed());
    Cli cli(d);
    // "010" is ten runs (CLI11 read it as octal 8)
    CliRun r = cli.run({"montecarlo", d / "mc.toml", "--runs", "010", "--seed", "1", "-q", "--json",
                        d / "mc.json"});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(read_text(d / "mc.json").find("\"runs\": 10,"), std::string::npos);
    const std::vector<std::pair<std::vector<std::string>, std::string>> refused = {
        {{"montecarlo", d / "mc.toml", "--runs", "0x10", "--seed", "1"},
         "montecarlo: --runs 0x10: must be a decimal integer in [1, 10000000]"},
        {{"montecarlo", d / "mc.toml", "--runs", "1e3", "--seed", "1"},
         "montecarlo: --runs 1e3: must be a decimal integer in [1, 10000000]"},
        {{"montecarlo", d / "mc.toml", "--runs", "99999999999999999999999", "--seed", "1"},
         "montecarlo: --runs 99999999999999999999999: must be a decimal integer in [1, 10000000]"},
        {{"montecarlo", d / "mc.toml", "--runs", "4", "--seed", "1", "--threads", "-1"},
         "montecarlo: --threads -1: must be a decimal integer in [0, 1024] (0 = all cores)"},
        {{"montecarlo", d / "mc.toml", "--runs", "4", "--seed", "1", "--lanes", "9"},
         "montecarlo: --lanes 9: must be a decimal integer in [0, 8]"},
        {{"sweep", d / "s.toml", "--set", "site.azimuth_deg=1,2", "--runs", "1e3"},
         "sweep: --runs 1e3: must be a decimal integer in [0, 10000000] (0 = one run per point)"},
        {{"align", d / "s.toml", "--run", "0b11"},
         "--run 0b11: must be a decimal integer in [0, 10000000]"},
    };
    for (const auto& [args, message] : refused) {
        r = cli.run(args);
        EXPECT_TRUE(one_line_error(r)) << args[0];
        EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    }
}

// --- numbers in messages are never cut ----------------------------------------------------------

TEST(Format, HugeNumbersAreNeverCut) {
    EXPECT_EQ(format_number("%.1f", 1e65), "1e+65");
    EXPECT_EQ(format_number("%+.4f", -2.5e300), "-2.5e+300");
    EXPECT_EQ(format_number("%12.5f", 1e20), "       1e+20");
    EXPECT_EQ(format_number("%.1f", 0.25), "0.2");
    EXPECT_EQ(format_number("%.3f", 123456789012.0), "123456789012.000");
    EXPECT_EQ(format_number("%.6g", 1e300), "1e+300");
    EXPECT_EQ(format_number("%.1f", std::numeric_limits<double>::infinity()), "inf");
    // the log checks' messages (they printed 1e65 as 63 of its 66 digits)
    Scenario s;
    LogChecker checker(s.config());
    Array6 cum = Array6::Zero();
    for (long n = 1; n <= 200000; ++n) {
        cum[4] += 1e62;  // dv_y of 1e62 m/s per tick: |f| = 1e65 m/s^2
        checker.add(cum, static_cast<double>(n) * s.timing.sample_period_s);
    }
    const LogCheckResult res = checker.finish();
    ASSERT_FALSE(res.findings.empty());
    for (const LogFinding& f : res.findings) {
        int run = 0, longest = 0;
        for (char ch : f.message) {
            run = std::isdigit(static_cast<unsigned char>(ch)) ? run + 1 : 0;
            longest = std::max(longest, run);
        }
        EXPECT_LE(longest, 17) << f.message;
    }
}

// --- TOML syntax errors name the key, the value and what it holds ------------------------------

TEST(ScenarioSyntax, ErrorsNameTheKeyTheValueAndWhatIsExpected) {
    const std::string seed = read_text(source_file("scenarios/seed.toml"));
    const auto refusal = [](const std::string& text) {
        try {
            (void)io::parse_scenario(text, "s.toml");
        } catch (const io::InputError& e) {
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    std::string m = refusal(replace(seed, "azimuth_deg = 45.0", "azimuth_deg = 45.0.0"));
    EXPECT_EQ(m.rfind("s.toml:7:", 0), 0u) << m;
    EXPECT_NE(m.find("site.azimuth_deg = 45.0.0"), std::string::npos) << m;
    EXPECT_NE(m.find(": not TOML ("), std::string::npos) << m;
    EXPECT_NE(m.find("; expected N, launch azimuth"), std::string::npos) << m;
    m = refusal(replace(seed, "latitude_deg = 45.0", "latitude_deg = 45.0\nlatitude_deg = 46"));
    EXPECT_NE(m.find("site.latitude_deg = 46: not TOML ("), std::string::npos) << m;
    m = refusal(replace(seed, "quantum_mps = 1e-3", "quantum_mps = \"abc"));
    EXPECT_NE(m.find("accel.quantum_mps = \"abc: not TOML ("), std::string::npos) << m;
    m = refusal(replace(seed, "[timing]", "[timing"));
    EXPECT_NE(m.find("[timing]: not TOML ("), std::string::npos) << m;
}

// --- defaults valid on their own: a sway part needs its frequency -------------------------------

TEST(ScenarioDefaults, ASwayPartNeedsItsOwnFrequencyAndNoDefaultIsBlamed) {
    const std::string seed = read_text(source_file("scenarios/seed.toml"));
    const auto refusal = [](const std::string& text) {
        try {
            (void)io::parse_scenario(text, "s.toml");
        } catch (const io::InputError& e) {
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    std::string m = refusal(seed + "[sway]\nrandom_rms_arcsec = [10.0, 10.0, 10.0]\n");
    EXPECT_NE(m.find("missing key 'sway.random_frequency_hz'"), std::string::npos) << m;
    EXPECT_NE(m.find("missing key 'sway.random_damping'"), std::string::npos) << m;
    EXPECT_EQ(m.find("(default)"), std::string::npos) << m;
    m = refusal(seed + "[sway]\namplitude_arcsec = [10.0, 0.0, 0.0]\n");
    EXPECT_NE(m.find("missing key 'sway.frequency_hz'"), std::string::npos) << m;
    EXPECT_EQ(m.find("(default)"), std::string::npos) << m;
    EXPECT_EQ(
        refusal(seed + "[sway]\nrandom_rms_arcsec = [10.0, 10.0, 10.0]\nrandom_frequency_hz = "
                       "0.7\nrandom_damping = 0.3\namplitude_arcsec = [10.0, 0.0, 0.0]\n"
                       "frequency_hz = 1.0\n"),
        "accepted");
    EXPECT_EQ(refusal(seed + "[sway]\nlever_arm_m = [1.0, 0.0, 0.0]\n"), "accepted");
}

// --- every dispersed value of a Monte Carlo run is validated ------------------------------------

TEST(MonteCarloDispersion, ASpreadAroundANominalNearItsLimitIsRefused) {
    std::string mc = read_text(source_file("scenarios/seed_montecarlo.toml"));
    mc = replace(mc, "bias_mps2 = [0.001, 0.001, 0.001]", "bias_mps2 = [0.45, 0.001, 0.001]");
    mc = replace(mc, "accel_bias_sigma_mps2 = [1e-3, 1e-3, 1e-3]",
                 "accel_bias_sigma_mps2 = [0.1, 1e-3, 1e-3]");
    try {
        (void)io::parse_scenario(mc, "mc.toml");
        ADD_FAILURE() << "accepted";
    } catch (const io::InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("dispersion.accel_bias_sigma_mps2[0] = 0.1: must be in [0, 0.01]"),
                  std::string::npos)
            << m;
        EXPECT_NE(m.find("around accel.bias_mps2[0] = 0.45"), std::string::npos) << m;
    }
}

TEST(MonteCarloDispersion, EveryRunsDrawIsValidatedWithItsIndex) {
    // built in code (no reader): a spread that throws most runs outside |alpha_x| < 80 deg
    Scenario s = io::parse_scenario(read_text(source_file("scenarios/seed_montecarlo.toml")), "x");
    s.timing.duration_s = 1.0;
    s.timing.average_from_s = 0.5;
    s.observer.start_s = 0.2;
    s.observer.coarse_from_s = 0.0;
    s.observer.filter_start_s = 0.0;
    s.alpha0_rad.x() = units::arcmin_to_rad(4700.0);
    s.dispersion.alpha0_sigma_rad.x() = units::arcmin_to_rad(600.0);
    long refused = 0;
    for (long k = 0; k < 16; ++k) {
        try {
            (void)run_monte_carlo_one(s, 1, k);
        } catch (const DispersionError& e) {
            ++refused;
            const std::string m = e.what();
            EXPECT_EQ(m.rfind("Monte Carlo run " + std::to_string(k) + " of seed 1 drew", 0), 0u)
                << m;
            EXPECT_NE(m.find("body.alpha0_arcmin[0] = "), std::string::npos) << m;
            EXPECT_NE(m.find("must be in (-4800, 4800) (arcmin)"), std::string::npos) << m;
        }
    }
    EXPECT_GE(refused, 4);  // P(z > 1/6) = 0.43 per run
    CampaignOptions co;
    co.runs = 16;
    co.seed = 1;
    co.threads = 2;
    EXPECT_THROW((void)run_campaign(s, co), DispersionError);
}

// --- the ranges of docs/scenario.md are the reader's --------------------------------------------

namespace {

/// One bound of an "allowed" cell; T1 and T in it stand for the seed's 0.001 s and 0.05 s.
struct DocBound {
    bool present = false;
    bool closed = false;
    double value = 0.0;
};

struct DocRange {
    bool each = false;          ///< a vector key: every element
    bool outside_only = false;  ///< more conditions follow: only the refusals are probed
    DocBound lo, hi;
};

double doc_number(std::string t) {
    double div = 1.0;
    if (const auto slash = t.find('/'); slash != std::string::npos) {
        const std::string d = t.substr(slash + 1);
        div = d == "T1" ? 0.001 : d == "T" ? 0.05 : std::nan("");
        t = t.substr(0, slash);
    }
    std::size_t used = 0;
    const double v = std::stod(t, &used);
    return used == t.size() ? v / div : std::nan("");
}

/// The first clause of an "allowed" cell in the grammar the tables use: "(a, b)", "[a, b]",
/// "> a", "≥ a", "< b", "\|·\| < b", "\|·\| ≤ b", each optionally after "each " or "each in ";
/// false for anything else (a bound naming another key, prose).
bool parse_doc_range(std::string cell, DocRange& r) {
    r.outside_only = false;
    cell = cell.substr(0, cell.find(';'));
    if (const auto more = cell.find(", a whole"); more != std::string::npos) {
        r.outside_only = true;
        cell = cell.substr(0, more);
    }
    for (const std::string each : {"each in ", "each "})
        if (cell.rfind(each, 0) == 0) {
            r.each = true;
            cell = cell.substr(each.size());
        }
    if (cell.find('`') != std::string::npos) return false;
    const auto bound = [](const std::string& t, bool closed) {
        DocBound b{true, closed, doc_number(t)};
        return b;
    };
    try {
        if ((cell[0] == '(' || cell[0] == '[') && (cell.back() == ')' || cell.back() == ']')) {
            const auto comma = cell.find(", ");
            if (comma == std::string::npos) return false;
            r.lo = bound(cell.substr(1, comma - 1), cell[0] == '[');
            r.hi = bound(cell.substr(comma + 2, cell.size() - comma - 3), cell.back() == ']');
        } else if (cell.rfind("> ", 0) == 0) {
            r.lo = bound(cell.substr(2), false);
        } else if (cell.rfind("≥ ", 0) == 0) {
            r.lo = bound(cell.substr(4), true);
        } else if (cell.rfind("\\|·\\| < ", 0) == 0 || cell.rfind("\\|·\\| ≤ ", 0) == 0) {
            const bool closed = cell.find("≤") != std::string::npos;
            r.hi = bound(cell.substr(cell.find(closed ? "≤" : "<") + (closed ? 4 : 2)), closed);
            r.lo = {true, closed, -r.hi.value};
        } else {
            return false;
        }
    } catch (const std::exception&) {
        return false;
    }
    return !(r.lo.present && std::isnan(r.lo.value)) && !(r.hi.present && std::isnan(r.hi.value));
}

/// `text` with `table.key = value` set (the key's old line in that table removed).
std::string with_key(const std::string& text, const std::string& table, const std::string& key,
                     const std::string& value) {
    std::istringstream in(text);
    std::string out, line, current;
    bool placed = false;
    while (std::getline(in, line)) {
        const std::string t = line.substr(0, line.find_first_of(" =#"));
        if (!line.empty() && line[0] == '[') current = line.substr(1, line.find(']') - 1);
        if (current == table && t == key) continue;
        out += line + "\n";
        if (!line.empty() && line[0] == '[' && current == table && !placed) {
            out += key + " = " + value + "\n";
            placed = true;
        }
    }
    if (!placed) out += "[" + table + "]\n" + key + " = " + value + "\n";
    return out;
}

/// The problems of the reader naming `full` ("table.key" or "table.key[i]") for `text`.
std::vector<std::string> problems_of(const std::string& text, const std::string& full) {
    std::vector<std::string> out;
    try {
        (void)io::parse_scenario(text, "d.toml");
    } catch (const io::InputError& e) {
        for (const auto& p : e.problems()) {
            const std::string rest = p.substr(p.find(": ") + 2);  // after "d.toml:LINE: "
            if (rest.rfind(full + " = ", 0) == 0 || rest.rfind(full + "[", 0) == 0)
                out.push_back(p);
        }
    }
    return out;
}

std::string doc_value(double v, bool each) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    std::string s = buf;
    if (s.find_first_of(".en") == std::string::npos) s += ".0";
    return each ? "[" + s + ", " + s + ", " + s + "]" : s;
}

}  // namespace

/// The cells of a Markdown table row ("\\|" inside a cell is not a separator), trimmed.
std::vector<std::string> table_cells(const std::string& row) {
    std::vector<std::string> cells;
    std::string cur;
    for (std::size_t i = 1; i < row.size(); ++i) {
        if (row[i] == '\\' && i + 1 < row.size() && row[i + 1] == '|') {
            cur += "\\|";
            ++i;
        } else if (row[i] == '|') {
            const auto b = cur.find_first_not_of(' '), e = cur.find_last_not_of(' ');
            cells.push_back(b == std::string::npos ? "" : cur.substr(b, e - b + 1));
            cur.clear();
        } else {
            cur += row[i];
        }
    }
    return cells;
}

TEST(DocsScenario, AllowedColumnMatchesTheReader) {
    std::string base = read_text(source_file("scenarios/seed_montecarlo.toml")) +
                       "[flight]\n[kalman]\n[sway]\namplitude_arcsec = [10.0, 10.0, 10.0]\n"
                       "frequency_hz = 1.0\nrandom_rms_arcsec = [5.0, 5.0, 5.0]\n"
                       "random_frequency_hz = 0.7\nrandom_damping = 0.3\n";
    ASSERT_NO_THROW((void)io::parse_scenario(base, "d.toml"));
    std::istringstream doc(read_text(source_file("docs/scenario.md")));
    std::string line, table;
    std::size_t allowed_col = 0;
    int probed = 0;
    while (std::getline(doc, line)) {
        if (line.rfind("### `[", 0) == 0) table = line.substr(6, line.find(']') - 6);
        if (line.rfind("| key |", 0) == 0) {
            const auto head = table_cells(line);
            allowed_col = std::find(head.begin(), head.end(), "allowed") - head.begin();
        }
        if (line.rfind("| `", 0) != 0 || table.empty() || table == "imu") continue;
        const std::vector<std::string> cells = table_cells(line);
        if (allowed_col >= cells.size()) continue;
        std::string key = cells[0].substr(1, cells[0].find('`', 1) - 1), tbl = table;
        if (const auto dot = key.find('.'); dot != std::string::npos) {
            tbl = key.substr(0, dot);
            key = key.substr(dot + 1);
        }
        const std::string& cell = cells[allowed_col];
        DocRange r;
        if (!parse_doc_range(cell, r)) continue;
        const std::string full = tbl + "." + key;
        for (const DocBound* b : {&r.lo, &r.hi}) {
            if (!b->present) continue;
            const double step = 1e-6 * std::max(1.0, std::abs(b->value));
            const double out = b == &r.lo ? b->value - step : b->value + step;
            const double in = b->closed ? b->value : b == &r.lo ? b->value + step : b->value - step;
            const auto probe = [&](double v) {
                return problems_of(with_key(base, tbl, key, doc_value(v, r.each)), full);
            };
            if (!r.outside_only) {
                EXPECT_TRUE(probe(in).empty())
                    << full << " = " << in << " refused (" << probe(in)[0] << "); docs: " << cell;
            }
            EXPECT_FALSE(probe(out).empty()) << full << " = " << out << " accepted; docs: " << cell;
            if (!b->closed) {
                EXPECT_FALSE(probe(b->value).empty())
                    << full << " = " << b->value << " (an open bound) accepted; docs: " << cell;
            }
            ++probed;
        }
    }
    EXPECT_GE(probed, 60);  // every numeric key of the tables, most with two bounds
}

// --- single corrupt ticks (issue 21: --window auto sent a spiked log to another stretch) -------

namespace {

/// 600 s at 100 Hz of a static IMU with white noise on every channel (gyros 0.5″, accelerometers
/// 1e-4 m/s per tick: Gaussian, so that the largest of 60,000 isolated deviations is about 6 σ)
/// into `checker`; at tick `spike_tick` of channel `spike_channel` (when it is >= 0) the reading
/// is `spike` when `replace`, else the noise plus `spike`.
void feed_white_record(LogChecker& checker, int spike_channel, long spike_tick, double spike,
                       bool replace) {
    std::mt19937_64 rng(21);
    std::normal_distribution<double> unit(0.0, 1.0);
    const double sigma[6] = {2.4e-6, 2.4e-6, 2.4e-6, 1e-4, 1e-4, 1e-4};
    const Array6 mean = (Array6() << 5e-7, 2e-7, 3e-7, 0.01, 0.095, 0.02).finished();
    Array6 cum = Array6::Zero();
    for (long n = 1; n <= 60000; ++n) {
        Array6 x = mean;
        for (int c = 0; c < 6; ++c) x[c] += sigma[c] * unit(rng);
        if (spike_channel >= 0 && n == spike_tick)
            x[spike_channel] = replace ? spike : x[spike_channel] + spike;
        cum += x;
        checker.add(cum, static_cast<double>(n) * 0.01);
    }
}

/// That record with one tick of `spike_channel` replaced by `spike`: the glitch search's worst.
std::optional<LogGlitch> glitch_of(int spike_channel, long spike_tick, double spike) {
    Scenario s;
    s.timing.sample_period_s = 0.01;
    LogChecker checker(s.config());
    checker.find_glitches();
    feed_white_record(checker, spike_channel, spike_tick, spike, true);
    return checker.worst_glitch();
}

}  // namespace

TEST(LogGlitches, WhiteNoiseHasNoneAndOneSpikeIsFoundWithItsTick) {
    EXPECT_FALSE(glitch_of(-1, 0, 0.0).has_value());
    // 40 σ on a gyro: below 50 x its typical step (2σ/√π = 1.13 σ): none
    EXPECT_FALSE(glitch_of(0, 30000, 5e-7 + 80.0 * 2.4e-6 * 0.5).has_value());
    const auto g = glitch_of(4, 41234, 1.2);  // 1.2 m/s in one tick on accelerometer y1
    ASSERT_TRUE(g.has_value());
    EXPECT_EQ(g->channel, 4);
    EXPECT_EQ(g->tick, 41234);
    EXPECT_NEAR(g->log_time_s, 412.34, 1e-9);
    EXPECT_NEAR(g->value, 1.2, 1e-9);  // from the cumulative readings
    EXPECT_NE(g->message.find("accelerometer y1 reads 1.2 m/s in one tick"), std::string::npos)
        << g->message;
    const auto h = glitch_of(2, 777, -1e-3);  // -206″ on gyro z1
    ASSERT_TRUE(h.has_value());
    EXPECT_EQ(h->channel, 2);
    EXPECT_EQ(h->tick, 777);
}

// --- spike rows in any record (issue 21: a gyro spike row in a fixed window was not refused) --

namespace {

/// The same record (without the glitch search), `spike` added to one tick of `spike_channel`
/// when it is >= 0; the checks' findings with code "spike".
std::vector<LogFinding> spikes_of(int spike_channel, long spike_tick, double spike) {
    Scenario s;
    s.timing.sample_period_s = 0.01;
    LogChecker checker(s.config());
    feed_white_record(checker, spike_channel, spike_tick, spike, false);
    std::vector<LogFinding> out;
    for (const LogFinding& f : checker.finish().findings)
        if (f.code == "spike") out.push_back(f);
    return out;
}

}  // namespace

// Every channel's spike row is refused with its channel, row, log time and factor; the record's
// own largest jump (about 8 sigma of 60,000 ticks against a typical largest per window of about
// 4.6 sigma) is far below 50 x typical, and a spike of 100 sigma (22 x typical) is not refused.
TEST(LogSpikes, ASpikeRowOnAnyChannelIsRefusedWithItsRowAndFactor) {
    EXPECT_TRUE(spikes_of(-1, 0, 0.0).empty());
    const double sigma[6] = {2.4e-6, 2.4e-6, 2.4e-6, 1e-4, 1e-4, 1e-4};
    const char* names[6] = {"gyros' increment on x1",          "gyros' increment on y1",
                            "gyros' increment on z1",          "accelerometers' increment on x1",
                            "accelerometers' increment on y1", "accelerometers' increment on z1"};
    for (int c = 0; c < 6; ++c) {
        EXPECT_TRUE(spikes_of(c, 41234, 100.0 * sigma[c]).empty()) << c;
        const std::vector<LogFinding> f = spikes_of(c, 41234, 2000.0 * sigma[c]);
        ASSERT_EQ(f.size(), 1u) << c;
        const std::string& m = f[0].message;
        EXPECT_EQ(f[0].severity, Severity::refusal);
        EXPECT_NE(m.find(std::string("a spike: the ") + names[c]), std::string::npos) << m;
        EXPECT_NE(m.find("row 41234 of the record (log time 412.340 s, in the window at log time "
                         "410.010-420.000 s)"),
                  std::string::npos)
            << m;
        EXPECT_NEAR(f[0].log_time_s, 412.34, 1e-9);
        EXPECT_NEAR(f[0].value, 2000.0 * sigma[c], 10.0 * sigma[c]);  // the jump
        // the limit: 50 x the typical largest jump per window, ~4.6 sigma
        EXPECT_GT(f[0].threshold, 50.0 * 3.5 * sigma[c]) << m;
        EXPECT_LT(f[0].threshold, 50.0 * 6.0 * sigma[c]) << m;
        const auto x = m.find(" x the channel's typical");
        ASSERT_NE(x, std::string::npos) << m;
        const double factor = std::stod(m.substr(m.rfind(' ', x - 1) + 1));
        EXPECT_GT(factor, 2000.0 / 6.0) << m;
        EXPECT_LT(factor, 2000.0 / 3.5) << m;
    }
}

// Issue 22: the estimator knows no file. Its log-check messages name the configuration's entries
// in plain words; the CLI and Python give them the scenario file's keys from the schema table.
TEST(LogCheckNames, TheEstimatorSpeaksPlainWordsAndTheFileLayerItsKeys) {
    Scenario s;
    s.timing.sample_period_s = 0.01;
    const auto gravity_message = [&](const LogCheckThresholds& th) {
        LogChecker checker(s.config(), th);
        Array6 cum = Array6::Zero();
        for (long n = 1; n <= 6000; ++n) {  // |f| = 9.0 m/s^2 against g = 9.8
            cum[4] += 0.09;
            checker.add(cum, static_cast<double>(n) * 0.01);
        }
        const LogCheckResult r = checker.finish();
        for (const LogFinding& f : r.findings)
            if (f.code == "gravity") return f.message;
        return std::string();
    };
    const std::string plain = gravity_message(LogCheckThresholds{});
    EXPECT_NE(plain.find("the accelerometers' pulse weight"), std::string::npos) << plain;
    EXPECT_NE(plain.find("the site's latitude (deg) = "), std::string::npos) << plain;
    EXPECT_EQ(plain.find("accel.quantum_mps"), std::string::npos) << plain;
    const std::string keys = gravity_message(io::file_log_check_thresholds());
    EXPECT_NE(keys.find("(accel.quantum_mps)"), std::string::npos) << keys;
    EXPECT_NE(keys.find("site.latitude_deg = "), std::string::npos) << keys;
    EXPECT_EQ(io::scenario_key("timing", "t1_s"), "timing.t1_s");
    EXPECT_THROW((void)io::scenario_key("timing", "t_1s"), std::logic_error);
}

namespace {

/// The record uncertainty of the means (LogChecker::finish, mean_uncertainty) of a 600 s record
/// at 100 Hz whose gyros read `rate` plus white noise of `sigma` per tick (a random walk of the
/// angle) and whose accelerometers read `force` plus a harmonic of `amplitude` m/s^2 at
/// `frequency`; with the record's error of the mean and the windows' root sum of squares (the
/// estimate used before, per triad).
struct MeanSpread {
    LogCheckResult r;
    double rate_error = 0.0, force_error = 0.0;  ///< |mean - truth|
    double rate_rss = 0.0, force_rss = 0.0;      ///< over the duration
};

MeanSpread mean_spread(std::mt19937_64& rng, double sigma, double amplitude, double frequency) {
    Scenario s;
    s.timing.sample_period_s = 0.01;
    LogChecker checker(s.config());
    std::normal_distribution<double> unit(0.0, 1.0);
    const Array6 mean = (Array6() << 5e-7, 2e-7, 3e-7, 0.01, 0.095, 0.02).finished();  // per tick
    const double phase = 6.2831853 * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    Array6 cum = Array6::Zero(), window_start = Array6::Zero();
    double sq_g = 0.0, sq_a = 0.0;
    for (long n = 1; n <= 60000; ++n) {
        Array6 x = mean;
        for (int c = 0; c < 3; ++c) x[c] += sigma * unit(rng);
        const double t = static_cast<double>(n) * 0.01;
        // the velocity's increment of A sin(2 pi f t + phase) over the tick, exactly
        const double w = 6.2831853 * frequency;
        const double dv =
            amplitude / w * (std::cos(w * (t - 0.01) + phase) - std::cos(w * t + phase));
        x[3] += dv;
        x[4] += 0.5 * dv;
        cum += x;
        checker.add(cum, t);
        if (n % 1000 == 0) {  // the 10 s windows' integrals less the true mean's
            const Array6 d = cum - window_start - 1000.0 * mean;
            sq_g += d.head<3>().square().sum();
            sq_a += d.tail<3>().square().sum();
            window_start = cum;
        }
    }
    MeanSpread m;
    m.r = checker.finish();
    m.rate_error = (m.r.mean_rate_radps - mean.head<3>().matrix() / 0.01).norm();
    m.force_error = (m.r.mean_specific_force_mps2 - mean.tail<3>().matrix() / 0.01).norm();
    m.rate_rss = std::sqrt(sq_g) / 600.0;
    m.force_rss = std::sqrt(sq_a) / 600.0;
    return m;
}

}  // namespace

// Issue 21: the record's uncertainty of the means was the root sum of squares of the windows'
// integrals, right for a random walk but once per window for a bounded motion (the seed's (3):
// 0.084 m/s^2 on 600 s where the error is at most 0.011), so a 2 % scale error of a column passed
// against the scenario's means. It now counts a bounded motion once. Held to both truths: over
// 100 records of a gyro random walk, |error|^2 / u^2 averages 1 (chi-square over 3 axes) and
// exceeds 12 (0.7 %) at most twice; over 20 records each of a 2.9 m/s^2 harmonic at a random phase
// the uncertainty bounds the error and is below a quarter of the old root sum of squares at the
// seed's 0.25 Hz, below 0.75 of it at 0.27 Hz (0.62: the lag-1 model takes part of it for a
// random walk, the conservative side).
TEST(LogUncertainty, ARandomWalkKeepsItsSpreadABoundedMotionCountsOnce) {
    std::mt19937_64 rng(2112);
    double sum = 0.0;
    int beyond = 0;
    for (int k = 0; k < 100; ++k) {
        const MeanSpread m = mean_spread(rng, 2e-7, 0.0, 0.27);
        const double q = std::pow(m.rate_error / m.r.rate_uncertainty_radps, 2);
        sum += q;
        beyond += q > 12.0;
    }
    EXPECT_NEAR(sum / 100.0, 1.0, 0.3);
    EXPECT_LE(beyond, 2);
    for (int k = 0; k < 20; ++k) {
        // the seed's 0.25 Hz: the windows' integrals alternate, the harmonic counts once
        const MeanSpread seed = mean_spread(rng, 0.0, 2.9, 0.25);
        EXPECT_GE(seed.r.specific_force_uncertainty_mps2, seed.force_error) << k;
        EXPECT_LT(seed.r.specific_force_uncertainty_mps2, seed.force_rss / 4.0) << k;
        // 0.27 Hz turns by 0.6 pi from window to window: partly taken for a random walk
        const MeanSpread other = mean_spread(rng, 0.0, 2.9, 0.27);
        EXPECT_GE(other.r.specific_force_uncertainty_mps2, other.force_error) << k;
        EXPECT_LT(other.r.specific_force_uncertainty_mps2, 0.75 * other.force_rss) << k;
    }
}
