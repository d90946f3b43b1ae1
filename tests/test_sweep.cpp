// Issue 22: the sweep is one function of apps/io (io::run_sweep), callable without the command
// line: its document equals `sinsalign sweep --json` bit for bit, single runs and campaigns; a
// stop before the first point gives a partial document with no points.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "io/sweep.hpp"
#include "support/cli.hpp"
#include "support/temp_dir.hpp"

using namespace sinsalign;
using sinsalign::testing::TempDir;

namespace {

const std::string kSrc = SINSALIGN_SOURCE_DIR;

io::SweepOptions options(const std::string& file, long runs) {
    io::SweepOptions o;
    o.file = kSrc + "/scenarios/" + file;
    o.axes = io::sweep_axes({"site.latitude_deg=40,65", "body.alpha0_arcmin[1]=540,600"});
    o.runs = runs;
    o.threads = 2;
    o.seed = 3;
    o.method = runs > 0 ? "kalman" : "luenberger";
    return o;
}

void expect_cli_equal(const io::SweepOptions& o, const std::string& extra) {
    TempDir tmp;
    long last_done = -1, last_total = -1;
    const auto doc = io::run_sweep(o, [&](long done, long total) {
        last_done = done;
        last_total = total;
    });
    const auto r = sinsalign::testing::run_cli(
        "sweep '" + o.file +
            "' --set site.latitude_deg=40,65 --set body.alpha0_arcmin[1]=540,600 --seed 3 "
            "--threads 2 -q --json '" +
            tmp / "sweep.json" + "' " + extra,
        tmp);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(doc.dump(2) + "\n", sinsalign::testing::read_text(tmp / "sweep.json"));
    EXPECT_EQ(doc["points"].size(), 4u);
    EXPECT_EQ(last_total, o.runs > 0 ? 4 * o.runs : 4);
    EXPECT_EQ(last_done, last_total);
}

}  // namespace

TEST(SweepIo, SingleRunsEqualTheCommand) { expect_cli_equal(options("seed.toml", 0), ""); }

TEST(SweepIo, CampaignsEqualTheCommand) {
    expect_cli_equal(options("seed_montecarlo.toml", 3), "--runs 3 --method kalman");
}

TEST(SweepIo, AStopBeforeTheFirstPointIsPartial) {
    const auto doc = io::run_sweep(options("seed.toml", 0), {}, [] { return true; });
    EXPECT_TRUE(doc["partial"].get<bool>());
    EXPECT_EQ(doc["points_done"].get<long>(), 0);
    EXPECT_TRUE(doc["points"].empty());
    EXPECT_EQ(doc["points_total"].get<long>(), 4);
}
