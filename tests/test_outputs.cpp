// Outputs in engineers' terms (issue 13): every JSON key documented in docs/cli.md, the version
// keys, the NED keys against the core, `init` and `check`, the plot style arguments, the tools
// directory and --plot-format.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "io/plot_style.hpp"
#include "io/report.hpp"
#include "io/scenario_toml.hpp"
#include "io/tools_dir.hpp"
#include "sinsalign/core/ned.hpp"
#include "sinsalign/core/units.hpp"

namespace fs = std::filesystem;
using namespace sinsalign;

namespace {

const std::string kSource = SINSALIGN_SOURCE_DIR;

fs::path temp_dir() {
    const fs::path d =
        fs::temp_directory_path() / ("sinsalign_outputs_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
}

std::string read_text(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

struct CliRun {
    int status;
    std::string out, err;
};

CliRun cli(const std::string& args) {
    const fs::path out = temp_dir() / "stdout.txt", err = temp_dir() / "stderr.txt";
    const std::string cmd = std::string(SINSALIGN_CLI) + " " + args + " >'" + out.string() +
                            "' 2>'" + err.string() + "'";
    const int rc = std::system(cmd.c_str());
    return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, read_text(out), read_text(err)};
}

nlohmann::json cli_json(const std::string& args, const std::string& name) {
    const fs::path out = temp_dir() / name;
    fs::remove(out);
    const CliRun r = cli(args + " --json '" + out.string() + "' -q");
    EXPECT_EQ(r.status, 0) << args << ": " << r.err;
    std::ifstream in(out);
    return nlohmann::json::parse(in);
}

void leaf_paths(const nlohmann::json& j, const std::string& prefix, std::vector<std::string>& out) {
    if (j.is_object()) {
        for (auto it = j.begin(); it != j.end(); ++it)
            leaf_paths(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
    } else {
        out.push_back(prefix);
    }
}

/// Expands every {a, b, ...} group of a key pattern (groups may repeat: the cartesian product).
std::vector<std::string> expand(const std::string& pattern) {
    const auto open = pattern.find('{');
    if (open == std::string::npos) return {pattern};
    const auto close = pattern.find('}', open);
    if (close == std::string::npos) return {pattern};
    std::vector<std::string> out;
    std::stringstream alts(pattern.substr(open + 1, close - open - 1));
    std::string alt;
    while (std::getline(alts, alt, ',')) {
        const auto b = alt.find_first_not_of(' '), e = alt.find_last_not_of(' ');
        if (b == std::string::npos) continue;
        for (const std::string& rest :
             expand(pattern.substr(0, open) + alt.substr(b, e - b + 1) + pattern.substr(close + 1)))
            out.push_back(rest);
    }
    return out;
}

/// Every key path docs/cli.md names in backticks (with its {a, b} groups expanded).
std::set<std::string> documented_keys() {
    const std::string doc = read_text(kSource + "/docs/cli.md");
    std::set<std::string> keys;
    const std::regex code("`([^`]+)`");
    for (auto it = std::sregex_iterator(doc.begin(), doc.end(), code); it != std::sregex_iterator();
         ++it)
        for (const std::string& k : expand((*it)[1].str())) keys.insert(k);
    return keys;
}

Scenario seed() { return io::load_scenario(kSource + "/scenarios/seed.toml"); }

}  // namespace

TEST(OutputsDoc, ExpandsKeyGroups) {
    const auto k = expand("a.{b, c}.{d, e}");
    EXPECT_EQ(k, (std::vector<std::string>{"a.b.d", "a.b.e", "a.c.d", "a.c.e"}));
    EXPECT_EQ(expand("x"), std::vector<std::string>{"x"});
}

TEST(OutputsDoc, EveryJsonKeyIsDocumented) {
    const std::set<std::string> doc = documented_keys();
    const std::string sc = "'" + kSource + "/scenarios/";
    const std::vector<std::pair<std::string, nlohmann::json>> docs = {
        {"align", cli_json("align " + sc + "seed.toml'", "align.json")},
        {"align --static", cli_json("align " + sc + "seed.toml' --static", "static.json")},
        {"montecarlo",
         cli_json("montecarlo " + sc + "seed_montecarlo.toml' --runs 3 --seed 1 --threads 1",
                  "mc.json")},
        {"fly", cli_json("fly " + sc + "seed_flight.toml'", "fly.json")},
    };
    long checked = 0;
    for (const auto& [what, j] : docs) {
        std::vector<std::string> paths;
        leaf_paths(j, "", paths);
        EXPECT_GT(paths.size(), 10u) << what;
        for (const std::string& p : paths) {
            EXPECT_TRUE(doc.count(p)) << what << ": key `" << p << "` is not in docs/cli.md";
            ++checked;
        }
    }
    EXPECT_GT(checked, 300);
    // data_file appears with --data only; it is documented all the same
    EXPECT_TRUE(doc.count("data_file"));
}

TEST(Outputs, EveryJsonCarriesTheVersions) {
    const Scenario s = seed();
    const AlignmentRun run = static_run(s);
    const auto j = io::alignment_json(s, run, false);
    ASSERT_TRUE(j.contains("tool_version"));
    EXPECT_EQ(j["tool_version"].get<std::string>(), SINSALIGN_VERSION);
    EXPECT_EQ(j["schema_version"].get<int>(), 2);
    EXPECT_EQ(j.begin().key(), "tool_version");  // first, before the data
    const auto mc = cli_json(
        "montecarlo '" + kSource + "/scenarios/seed_montecarlo.toml' --runs 2 --seed 3 --threads 1",
        "mc_versions.json");
    EXPECT_EQ(mc["tool_version"].get<std::string>(), SINSALIGN_VERSION);
    EXPECT_EQ(mc["schema_version"].get<int>(), 2);
    const CliRun v = cli("--version");
    EXPECT_NE(v.out.find(SINSALIGN_VERSION), std::string::npos) << v.out;
}

TEST(Outputs, NedKeysAgreeWithTheCoreAndAlpha) {
    const Scenario s = seed();
    const AlignmentRun run = static_run(s);
    const auto j = io::alignment_json(s, run, false);
    const Quat q = q_ned_body(s.site(), body_turn(s.alpha0_rad));
    const auto& t = j["truth"];
    ASSERT_EQ(t["q_ned_body"].size(), 4u);
    EXPECT_DOUBLE_EQ(t["q_ned_body"][0].get<double>(), q.w());
    EXPECT_DOUBLE_EQ(t["q_ned_body"][3].get<double>(), q.z());
    // yaw = N − α_y, pitch = α_z, roll = α_x − 90° for S_α = Y(α_y) ∘ Z(α_z) ∘ X(α_x)
    EXPECT_NEAR(t["euler_ned_deg"]["yaw"].get<double>(), 45.0 - 9.0, 1e-9);
    EXPECT_NEAR(t["euler_ned_deg"]["pitch"].get<double>(), 47.0, 1e-9);
    EXPECT_NEAR(t["euler_ned_deg"]["roll"].get<double>(), 6.0 - 90.0, 1e-9);
    EXPECT_NEAR(t["rocket_axis_deg"]["elevation"].get<double>(), 42.7080, 1e-4);
    EXPECT_NEAR(t["rocket_axis_deg"]["azimuth"].get<double>(), 207.8219, 1e-4);
    EXPECT_NEAR(t["rocket_axis_deg"]["roll"].get<double>(), -5.5673, 1e-4);
    // the analytic solution: its own quaternion turned the same way
    const Quat qa = q_ned_body(s.site(), run.analytic.q_0_1);
    EXPECT_DOUBLE_EQ(j["analytic"]["q_ned_body"][1].get<double>(), qa.x());
    EXPECT_NEAR(j["analytic"]["euler_ned_deg"]["yaw"].get<double>(),
                45.0 - units::rad_to_deg(run.analytic.beta_rad.y()), 1e-9);
    EXPECT_FALSE(j.contains("filter"));
}

TEST(Outputs, TableNamesComeFirst) {
    const CliRun r = cli("align '" + kSource + "/scenarios/seed.toml' --static");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("attitude, analytic solution, arcmin"), std::string::npos);
    EXPECT_NE(r.out.find("beta (17),(24)"), std::string::npos);
    EXPECT_NE(r.out.find("(359.435, 579.829, 2820.011)"), std::string::npos);  // numbers as before
    EXPECT_NE(r.out.find("rocket axis: elevation, azimuth, roll, truth"), std::string::npos);
    EXPECT_NE(r.out.find("(42.7080, 207.8219, -5.5673)"), std::string::npos);
}

TEST(Outputs, InitSeedTemplateIsTheSeedCase) {
    const fs::path out = temp_dir() / "seed_template.toml";
    fs::remove(out);
    const CliRun r = cli("init --seed-case '" + out.string() + "'");
    ASSERT_EQ(r.status, 0) << r.err;
    const Scenario t = io::parse_scenario(read_text(out), out.string());
    const Scenario s = seed();
    EXPECT_EQ(io::alignment_json(t, static_run(t), false).dump(),
              io::alignment_json(s, static_run(s), false).dump());
    EXPECT_EQ(t.timing.duration_s, s.timing.duration_s);
    EXPECT_EQ(t.pulses.gyro_rad, s.pulses.gyro_rad);
    EXPECT_EQ(t.pulses.accel_mps, s.pulses.accel_mps);
    EXPECT_EQ(t.disturbance_phase_rad, s.disturbance_phase_rad);
    // the default is the seed's case, on standard output
    const CliRun d = cli("init");
    EXPECT_EQ(d.status, 0);
    EXPECT_EQ(d.out, read_text(out));
    // and check accepts it with one line
    const CliRun c = cli("check '" + out.string() + "'");
    EXPECT_EQ(c.status, 0) << c.err;
    EXPECT_EQ(c.out.rfind(out.string() + ": valid (", 0), 0u) << c.out;
    // then the physical set-up (issue 24): the site, the rocket axis, the biases' limits
    EXPECT_EQ(std::count(c.out.begin(), c.out.end(), '\n'), 4) << c.out;
    EXPECT_NE(c.out.find("rocket axis y1 (truth): elevation 42.7080 deg, azimuth 207.8219 deg"),
              std::string::npos)
        << c.out;
    EXPECT_NE(c.out.find("heading -39.744 arcmin"), std::string::npos) << c.out;
}

TEST(Outputs, InitRealLogTemplate) {
    const fs::path out = temp_dir() / "real_template.toml";
    fs::remove(out);
    ASSERT_EQ(cli("init --real-log '" + out.string() + "'").status, 0);
    const std::string text = read_text(out);
    for (const char* k :
         {"[site]", "[timing]", "quantum_mps", "quantum_arcsec", "[filters]", "[observer]"})
        EXPECT_NE(text.find(k), std::string::npos) << k;
    for (const char* k : {"\n[body]", "\nbias_mps2", "\ndrift_degph", "\n[disturbance]"})
        EXPECT_EQ(text.find(k), std::string::npos) << k;  // no simulated truth
    EXPECT_EQ(cli("init --seed-case --real-log").status, 2);
}

TEST(Outputs, CheckRefusesWithTheReadersMessages) {
    const fs::path bad = temp_dir() / "bad.toml";
    std::string text = read_text(kSource + "/scenarios/seed.toml");
    text.replace(text.find("latitude_deg = 45.0"), 19, "latitude_dg = 45.0");
    text.replace(text.find("quantum_mps = 1e-3"), 18, "quantum_mps = -1e-3");
    std::ofstream(bad) << text;
    const CliRun r = cli("check '" + bad.string() + "'");
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(r.out, "");
    EXPECT_NE(r.err.find("latitude_dg"), std::string::npos) << r.err;
    EXPECT_GE(std::count(r.err.begin(), r.err.end(), '\n'), 2);  // one line per problem
    const CliRun missing = cli("check '" + (temp_dir() / "nosuch.toml").string() + "'");
    EXPECT_EQ(missing.status, 2);
    EXPECT_NE(missing.err.find("cannot open"), std::string::npos) << missing.err;
}

TEST(Outputs, PlotStyleArguments) {
    EXPECT_EQ(io::scenario_title("scenarios/seed.toml"), "seed");
    EXPECT_EQ(io::scenario_title("-"), "");
    using V = std::vector<std::string>;
    EXPECT_EQ(io::plot_style_args({"pdf", "seed"}), (V{"--format", "pdf", "--title", "seed"}));
    EXPECT_EQ(io::plot_style_args({"svg", ""}), (V{"--format", "svg"}));
    // an argument vector: a quote in the title reaches the tool as it is, no shell in between
    EXPECT_EQ(io::plot_style_args({"png", "it's"}), (V{"--format", "png", "--title", "it's"}));
    EXPECT_EQ(
        cli("align '" + kSource + "/scenarios/seed.toml' --plot-format jpg --plot /tmp/x").status,
        2);
}

TEST(Outputs, ToolsDirectory) {
    const char* old = std::getenv("SINSALIGN_TOOLS");
    const std::string saved = old ? old : "";
    ::setenv("SINSALIGN_TOOLS", "/some/where", 1);
    EXPECT_EQ(io::plot_tools_directory(), "/some/where");
    ::unsetenv("SINSALIGN_TOOLS");
    // the test binary is not installed: the source tree's tools
    const std::string dir = io::plot_tools_directory();
    EXPECT_TRUE(fs::exists(fs::path(dir) / "plot_convergence.py")) << dir;
    if (old) ::setenv("SINSALIGN_TOOLS", saved.c_str(), 1);
}

TEST(Outputs, PlotFormats) {
    if (std::system("/usr/bin/python3 -c 'import matplotlib, numpy' >/dev/null 2>&1") != 0)
        GTEST_SKIP() << "/usr/bin/python3 without matplotlib and numpy";
    const fs::path dir = temp_dir() / "plots_svg";
    fs::remove_all(dir);
    const CliRun r = cli("filters --plot '" + dir.string() + "' --plot-format svg");
    ASSERT_EQ(r.status, 0) << r.err;
    for (const char* f : {"filter_t1.svg", "filter_t.svg", "filter_chi.svg", "running_mean.svg"}) {
        EXPECT_TRUE(fs::exists(dir / f)) << f;
        EXPECT_NE(read_text(dir / f).find("default design"), std::string::npos) << f;  // the title
    }
    const fs::path mc = temp_dir() / "plots_pdf";
    fs::remove_all(mc);
    const CliRun m =
        cli("montecarlo '" + kSource +
            "/scenarios/seed_montecarlo.toml' --runs 3 --seed 1 --threads 1 -q --plot '" +
            mc.string() + "' --plot-format pdf");
    ASSERT_EQ(m.status, 0) << m.err;
    for (const char* f : {"histograms.pdf", "scatter.pdf"}) {
        ASSERT_TRUE(fs::exists(mc / f)) << f;
        EXPECT_EQ(read_text(mc / f).rfind("%PDF", 0), 0u) << f;
    }
}
