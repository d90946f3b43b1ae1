// End-to-end tests of the command: exit status, one-line messages, no partial outputs, JSON keys.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

struct Result {
    int status;
    std::string err;
};

fs::path temp_dir() {
    const fs::path d = fs::temp_directory_path() / ("sinsalign_cli_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
}

Result run(const std::string& args) {
    const fs::path err = temp_dir() / "stderr.txt";
    const std::string cmd =
        std::string(SINSALIGN_CLI) + " " + args + " >/dev/null 2>'" + err.string() + "'";
    const int rc = std::system(cmd.c_str());
    std::ifstream in(err);
    std::stringstream ss;
    ss << in.rdbuf();
    return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, ss.str()};
}

std::string seed_text() {
    std::ifstream in(std::string(SINSALIGN_SOURCE_DIR) + "/scenarios/seed.toml");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

fs::path write_scenario(const std::string& name, const std::string& text) {
    const fs::path p = temp_dir() / name;
    std::ofstream(p) << text;
    return p;
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
    const auto pos = s.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    if (pos != std::string::npos) s.replace(pos, from.size(), to);
    return s;
}

}  // namespace

TEST(Cli, SeedCaseWritesTheJsonContract) {
    const fs::path out = temp_dir() / "seed.json";
    fs::remove(out);
    const Result r = run("align '" + std::string(SINSALIGN_SOURCE_DIR) +
                         "/scenarios/seed.toml' --json '" + out.string() + "' -q");
    ASSERT_EQ(r.status, 0) << r.err;
    std::ifstream in(out);
    const auto j = nlohmann::json::parse(in);
    for (const char* k : {"alpha0_arcmin", "eps3_degph", "eps3_sigma_degph", "delta_a0_sigma_mps2",
                          "delta_a3_sigma_mps2"})
        EXPECT_EQ(j["truth"][k].size(), 3u) << k;
    EXPECT_EQ(j["analytic"]["beta_arcmin"].size(), 3u);
    EXPECT_TRUE(j["analytic"]["delta_ay0_mps2"].is_number());
    EXPECT_EQ(j["analytic"]["method_error"]["alpha_arcmin"].size(), 3u);
    EXPECT_EQ(j["analytic"]["method_error"]["eps3_degph"].size(), 3u);
    EXPECT_EQ(j["filter"]["quaternion"].size(), 4u);
    EXPECT_EQ(j["filter"]["eps1_degph"].size(), 3u);
    EXPECT_DOUBLE_EQ(j["filter"]["eps3_degph"][2].get<double>(), 0.0);
    EXPECT_NEAR(j["analytic"]["beta_arcmin"][1].get<double>(), 579.829, 5e-4);
    EXPECT_NEAR(j["filter"]["alpha_arcmin"][1].get<double>(), 579.829, 0.05);
    // the methodical errors as the seed's table and SEED-NOTES report them
    const auto& me = j["analytic"]["method_error"];
    EXPECT_NEAR(me["alpha_arcmin"][0].get<double>(), 0.5649, 5e-5);
    EXPECT_NEAR(me["alpha_arcmin"][1].get<double>(), -39.83, 5e-3);
    EXPECT_NEAR(me["eps3_degph"][0].get<double>(), -0.00138, 1e-5);
}

TEST(Cli, BadInputGivesOneLineNonZeroExitAndNoOutput) {
    const std::string seed = seed_text();
    const std::vector<std::pair<std::string, std::string>> cases = {
        {replace(seed, "latitude_deg = 45.0", "latitude_dg = 45.0"), "latitude_dg"},
        {replace(seed, "quantum_mps = 1e-3", "quantum_mps = \"fast\""), "quantum_mps"},
        {replace(seed, "latitude_deg = 45.0", "latitude_deg = nan"), "latitude_deg"},
        {replace(seed, "latitude_deg = 45.0", "latitude_deg = 88.0"), "latitude_deg"},
        {replace(seed, "t_s = 0.05", "t_s = 0.0035"), "t_s"},
        {replace(seed, "t_s = 0.05", "t_s = -0.05"), "t_s"},
        {replace(seed, "average_from_s = 450.0", "average_from_s = 700.0"), "average_from_s"},
        {"this is not = = toml", "not TOML"},
    };
    int k = 0;
    for (const auto& [text, needle] : cases) {
        const fs::path scen = write_scenario("bad" + std::to_string(k++) + ".toml", text);
        const fs::path out = temp_dir() / "bad.json";
        fs::remove(out);
        const Result r = run("align '" + scen.string() + "' --json '" + out.string() + "'");
        EXPECT_EQ(r.status, 2) << needle;
        EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(scen.filename().string()), std::string::npos) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_FALSE(fs::exists(out)) << needle;
    }
    const Result missing =
        run("align /nonexistent/scenario.toml --json " + (temp_dir() / "x.json").string());
    EXPECT_EQ(missing.status, 2);
    EXPECT_NE(missing.err.find("/nonexistent/scenario.toml"), std::string::npos);
    EXPECT_FALSE(fs::exists(temp_dir() / "x.json"));
}

TEST(Cli, SimulateWritesTheTwentyHertzOutputs) {
    const fs::path out = temp_dir() / "sim.csv";
    const Result r = run("simulate '" + std::string(SINSALIGN_SOURCE_DIR) +
                         "/scenarios/seed.toml' --csv '" + out.string() + "'");
    ASSERT_EQ(r.status, 0) << r.err;
    std::ifstream in(out);
    std::string header;
    std::getline(in, header);
    EXPECT_EQ(
        header.rfind(
            "t_s,a1_x_mps2,a1_y_mps2,a1_z_mps2,omega1_x_degph,omega1_y_degph,omega1_z_degph", 0),
        0u);
    long rows = 0;
    for (std::string line; std::getline(in, line);) ++rows;
    EXPECT_EQ(rows, 12000);
}
