// Random errors act in every command (issue 12): a file's random-error keys change what
// `simulate` and `align` produce, the same --seed repeats the bits, another seed gives another
// realization, and `align --seed S --run K` replays run K of `montecarlo --seed S`.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "io/scenario_toml.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/sim/montecarlo.hpp"
#include "sinsalign/sim/simulation.hpp"

namespace fs = std::filesystem;
using namespace sinsalign;

namespace {

fs::path dir() {
    const fs::path d = fs::temp_directory_path() / ("sinsalign_rand_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
}

std::string read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

int cli(const std::string& args) {
    const std::string cmd = std::string(SINSALIGN_CLI) + " " + args + " >/dev/null 2>&1";
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string seed_text() { return read(std::string(SINSALIGN_SOURCE_DIR) + "/scenarios/seed.toml"); }

/// The seed's case, two minutes long, with ARW and VRW written under [gyro] and [accel].
std::string noisy_text(bool noise) {
    std::string t = seed_text();
    const auto put = [&](const std::string& table, const std::string& line) {
        const auto at = t.find("[" + table + "]");
        const auto eol = t.find('\n', at);
        t.insert(eol + 1, line + "\n");
    };
    const auto set = [&](const std::string& from, const std::string& to) {
        const auto at = t.find(from);
        t.replace(at, from.size(), to);
    };
    set("duration_s = 600.0", "duration_s = 120.0");
    set("average_from_s = 450.0", "average_from_s = 90.0");
    if (noise) {
        put("gyro", "arw_deg_rth = 0.05");
        put("accel", "vrw_mps_rth = 0.05");
    }
    return t;
}

fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir() / name;
    std::ofstream(p) << text;
    return p;
}

}  // namespace

TEST(RandomEverywhere, SimulateRawDiffersRepeatsAndFollowsTheSeed) {
    const fs::path clean = write("clean.toml", noisy_text(false));
    const fs::path noisy = write("noisy.toml", noisy_text(true));
    const auto raw = [&](const fs::path& f, const std::string& seed, const std::string& out) {
        EXPECT_EQ(cli("simulate " + f.string() + " --raw " + (dir() / out).string() +
                      (seed.empty() ? "" : " --seed " + seed)),
                  0);
        std::string s = read(dir() / out);
        const auto header = s.find("\nt_s");  // the comment lines name the scenario file
        return s.substr(header);
    };
    const std::string c = raw(clean, "", "c.csv");
    const std::string n0 = raw(noisy, "", "n0.csv");
    const std::string n0b = raw(noisy, "0", "n0b.csv");
    const std::string n1 = raw(noisy, "1", "n1.csv");
    EXPECT_NE(c, n0) << "the noise keys must act";
    EXPECT_EQ(n0, n0b) << "--seed defaults to 0 and repeats bit for bit";
    EXPECT_NE(n0, n1) << "another seed, another realization";
}

TEST(RandomEverywhere, AlignDiffersRepeatsAndFollowsTheSeed) {
    const Scenario clean = io::parse_scenario(noisy_text(false), "clean.toml");
    const Scenario noisy = io::parse_scenario(noisy_text(true), "noisy.toml");
    RunOptions o0, o1;
    o1.seed = 1;
    const AlignmentRun c = simulate_alignment(clean, o0);
    const AlignmentRun a = simulate_alignment(noisy, o0);
    const AlignmentRun b = simulate_alignment(noisy, o0);
    const AlignmentRun d = simulate_alignment(noisy, o1);
    EXPECT_NE(c.filter.alpha_rad, a.filter.alpha_rad);
    EXPECT_EQ(a.filter.alpha_rad, b.filter.alpha_rad);
    EXPECT_EQ(a.filter.eps3_radps, b.filter.eps3_radps);
    EXPECT_NE(a.filter.alpha_rad, d.filter.alpha_rad);
    // the clean file ignores the seed: no random key, no random number
    const AlignmentRun c1 = simulate_alignment(clean, o1);
    EXPECT_EQ(c.filter.alpha_rad, c1.filter.alpha_rad);
}

TEST(RandomEverywhere, AlignReplaysAMonteCarloRun) {
    std::string t = noisy_text(true) +
                    "\n[dispersion]\naccel_bias_sigma_mps2 = [1e-3, 1e-3, 1e-3]\n"
                    "gyro_drift_sigma_degph = [0.1, 0.1, 0.1]\n";
    const fs::path f = write("mc.toml", t);
    const Scenario s = io::parse_scenario(t, "mc.toml");
    const McRun run3 = run_monte_carlo_one(s, 42, 3);
    ASSERT_EQ(cli("align " + f.string() + " --seed 42 --run 3 -q --json " +
                  (dir() / "run3.json").string()),
              0);
    const auto j = nlohmann::json::parse(read(dir() / "run3.json"));
    const auto& minus = j["filter"]["minus_truth"]["alpha_arcmin"];
    for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(minus[i].get<double>(), run3.filter[i] / units::kRadPerArcmin, 1e-9)
            << "component " << i;
}
