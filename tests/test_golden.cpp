// Change indication (issue 22): the seed's case through the built command, compared number by
// number with the files in tests/golden/ (exact: the JSON holds every double to round trip, the
// CSV the digits it prints). A difference names the key or the row and column and both values.
// The volatile fields (tool_version, scenario_file) are left out. Refresh on purpose with
// tools/update_golden.sh (SINSALIGN_UPDATE_GOLDEN=1); docs/architecture.md says when a golden
// change is legitimate. A new method adds its seed_<method>.json and one line below.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "sinsalign/estimator/methods/registry.hpp"
#include "support/cli.hpp"
#include "support/temp_dir.hpp"

using nlohmann::ordered_json;
using namespace sinsalign::testing;  // tests/support
namespace fs = std::filesystem;

namespace {

constexpr const char* kVolatile[] = {"tool_version", "scenario_file"};
constexpr std::size_t kMaxReported = 20;

std::string golden_path(const std::string& name) {
    return std::string(SINSALIGN_SOURCE_DIR) + "/tests/golden/" + name;
}

bool updating() {
    const char* e = std::getenv("SINSALIGN_UPDATE_GOLDEN");
    return e != nullptr && std::string(e) == "1";
}

std::string number(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

/// Every difference between the golden value `want` and `got`, one line each, under `path`.
void diff_json(const ordered_json& want, const ordered_json& got, const std::string& path,
               std::vector<std::string>& out) {
    const std::string at = path.empty() ? "(top)" : path;
    if (want.is_number() && got.is_number()) {
        const double w = want.get<double>(), g = got.get<double>();
        if (!(w == g))  // exact: a change of one bit is a change
            out.push_back(at + ": golden " + number(w) + ", now " + number(g));
        return;
    }
    if (want.type() != got.type()) {
        out.push_back(at + ": golden " + want.dump() + ", now " + got.dump());
        return;
    }
    if (want.is_object()) {
        for (const auto& [k, v] : want.items()) {
            const std::string p = path.empty() ? k : path + "." + k;
            if (!got.contains(k))
                out.push_back(p + ": in the golden file, missing now");
            else
                diff_json(v, got[k], p, out);
        }
        for (const auto& [k, v] : got.items())
            if (!want.contains(k))
                out.push_back((path.empty() ? k : path + "." + k) + ": new key, now " + v.dump());
    } else if (want.is_array()) {
        if (want.size() != got.size()) {
            out.push_back(at + ": golden " + std::to_string(want.size()) + " elements, now " +
                          std::to_string(got.size()));
            return;
        }
        for (std::size_t i = 0; i < want.size(); ++i)
            diff_json(want[i], got[i], path + "[" + std::to_string(i) + "]", out);
    } else if (want != got) {
        out.push_back(at + ": golden " + want.dump() + ", now " + got.dump());
    }
}

::testing::AssertionResult report(const std::string& file, const std::vector<std::string>& d) {
    if (d.empty()) return ::testing::AssertionSuccess();
    std::ostringstream os;
    os << file << ": " << d.size() << " difference(s) (tools/update_golden.sh refreshes it, "
       << "on purpose only: docs/architecture.md):";
    for (std::size_t i = 0; i < d.size() && i < kMaxReported; ++i) os << "\n  " << d[i];
    if (d.size() > kMaxReported) os << "\n  ... and " << d.size() - kMaxReported << " more";
    return ::testing::AssertionFailure() << os.str();
}

/// Runs `align scenarios/seed.toml` with `options`, output to `file` in tmp; its text.
std::string align_seed(const TempDir& tmp, const std::string& options, const std::string& file) {
    const std::string out = tmp.path(file);
    const CliRun r = run_cli("align '" + std::string(SINSALIGN_SOURCE_DIR) +
                                 "/scenarios/seed.toml' -q " + options + " '" + out + "'",
                             tmp);
    EXPECT_EQ(r.status, 0) << r.err;
    return read_text(out);
}

ordered_json without_volatile(ordered_json j) {
    for (const char* k : kVolatile) j.erase(k);
    return j;
}

void write_golden(const std::string& name, const std::string& text) {
    std::ofstream(golden_path(name), std::ios::binary | std::ios::trunc) << text;
    std::printf("updated tests/golden/%s\n", name.c_str());
}

void expect_seed_json(const std::string& method) {
    TempDir tmp;
    const std::string name = "seed_" + method + ".json";
    const std::string text = align_seed(tmp, "--method " + method + " --json", "out.json");
    ASSERT_FALSE(text.empty());
    const ordered_json got = without_volatile(ordered_json::parse(text));
    if (updating()) return write_golden(name, got.dump(2) + "\n");
    const std::string golden = read_text(golden_path(name));
    ASSERT_FALSE(golden.empty()) << "no golden file tests/golden/" << name
                                 << " (tools/update_golden.sh writes it)";
    std::vector<std::string> d;
    diff_json(without_volatile(ordered_json::parse(golden)), got, "", d);
    EXPECT_TRUE(report("tests/golden/" + name, d));
}

std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    return cells;
}

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> v;
    std::stringstream ss(text);
    std::string l;
    while (std::getline(ss, l)) v.push_back(l);
    return v;
}

/// A cell: the number it holds when the whole cell is one, else the text compared as is.
void diff_cell(const std::string& w, const std::string& g, const std::string& at,
               std::vector<std::string>& out) {
    char *ew = nullptr, *eg = nullptr;
    const double vw = std::strtod(w.c_str(), &ew), vg = std::strtod(g.c_str(), &eg);
    const bool nw = !w.empty() && *ew == '\0', ng = !g.empty() && *eg == '\0';
    if (nw && ng) {
        if (!(vw == vg)) out.push_back(at + ": golden " + w + ", now " + g);
    } else if (w != g) {
        out.push_back(at + ": golden \"" + w + "\", now \"" + g + "\"");
    }
}

/// Row by row, column by column; the column named by the header, the row by its first cell.
std::vector<std::string> diff_csv(const std::string& want, const std::string& got) {
    const auto w = lines_of(want), g = lines_of(got);
    std::vector<std::string> out;
    if (w.empty() || g.empty()) return {"empty CSV"};
    const auto header = split(w[0]);
    if (w[0] != g[0]) out.push_back("header: golden " + w[0] + "\n  now " + g[0]);
    if (w.size() != g.size())
        out.push_back("rows: golden " + std::to_string(w.size() - 1) + ", now " +
                      std::to_string(g.size() - 1));
    for (std::size_t r = 1; r < w.size() && r < g.size(); ++r) {
        const auto cw = split(w[r]), cg = split(g[r]);
        const std::string row =
            "row " + std::to_string(r) + " (" + header[0] + " = " + (cw.empty() ? "" : cw[0]) + ")";
        if (cw.size() != cg.size()) {
            out.push_back(row + ": golden " + std::to_string(cw.size()) + " columns, now " +
                          std::to_string(cg.size()));
            continue;
        }
        for (std::size_t c = 0; c < cw.size(); ++c)
            diff_cell(cw[c], cg[c], row + ", " + (c < header.size() ? header[c] : "?"), out);
    }
    return out;
}

}  // namespace

TEST(Golden, SeedLuenbergerJson) { expect_seed_json("luenberger"); }
TEST(Golden, SeedKalmanJson) { expect_seed_json("kalman"); }
TEST(Golden, SeedI0Json) { expect_seed_json("i0"); }
TEST(Golden, SeedI0KfJson) { expect_seed_json("i0kf"); }

TEST(Golden, SeedHistoryCsv) {  // the 20 Hz history of the default method
    TempDir tmp;
    const std::string got = align_seed(tmp, "--csv", "history.csv");
    ASSERT_FALSE(got.empty());
    if (updating()) return write_golden("seed_history.csv", got);
    const std::string golden = read_text(golden_path("seed_history.csv"));
    ASSERT_FALSE(golden.empty()) << "no golden file tests/golden/seed_history.csv";
    EXPECT_TRUE(report("tests/golden/seed_history.csv", diff_csv(golden, got)));
}

TEST(Golden, EveryMethodHasAGoldenFile) {  // a new method lands with its golden JSON
    for (const std::string& m : sinsalign::method_names())
        EXPECT_TRUE(fs::exists(golden_path("seed_" + m + ".json")))
            << "method " << m << ": no tests/golden/seed_" << m
            << ".json (add it with tools/update_golden.sh and a TEST(Golden, Seed...Json) line)";
}

// The comparison itself finds a change and names it (a golden test that cannot fail is none).
TEST(Golden, ComparisonNamesTheKeyAndBothValues) {
    const ordered_json want = ordered_json::parse(R"({"a": {"b": [1.0, 2.0]}, "c": "x"})");
    ordered_json got = want;
    got["a"]["b"][1] = std::nextafter(2.0, 3.0);  // one bit
    got["d"] = 1;
    std::vector<std::string> d;
    diff_json(want, got, "", d);
    ASSERT_EQ(d.size(), 2u);
    EXPECT_EQ(d[0], "a.b[1]: golden 2, now 2.0000000000000004");
    EXPECT_EQ(d[1], "d: new key, now 1");
    const auto c = diff_csv("t_s,x\n0.050,1.5\n", "t_s,x\n0.050,1.25\n");
    ASSERT_EQ(c.size(), 1u);
    EXPECT_EQ(c[0], "row 1 (t_s = 0.050), x: golden 1.5, now 1.25");
}
