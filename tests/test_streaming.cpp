// Issue 21, F3/F4/F12: campaigns and sweeps that stream their results. A campaign that keeps no
// run (CampaignOptions::keep_runs false, the CLI's montecarlo) gives the statistics, the summary
// and the per-run CSV of one that keeps them, byte for byte, also when stopped; the reorder
// buffer consumes in order with a bounded buffer; the two-pass statistics read their spilled
// rows back bit for bit; a campaign stopped before its first run reports no runs and no
// prediction, and the CLI then writes nothing and exits 130.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "io/montecarlo_report.hpp"
#include "io/scenario_toml.hpp"
#include "io/sweep.hpp"
#include "support/cli.hpp"
#include "support/temp_dir.hpp"

using namespace sinsalign;
using sinsalign::testing::TempDir;

namespace {

const std::string kSrc = SINSALIGN_SOURCE_DIR;

/// The seed's Monte Carlo case, 60 s long, with every [dispersion] spread and random errors.
Scenario short_scenario(const TempDir& tmp, bool random_errors) {
    std::string text = sinsalign::testing::read_text(kSrc + "/scenarios/seed_montecarlo.toml");
    const auto edit = [&](const std::string& from, const std::string& to) {
        const auto at = text.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        if (at != std::string::npos) text.replace(at, from.size(), to);
    };
    edit("duration_s = 600.0", "duration_s = 60.0");
    edit("average_from_s = 450.0", "average_from_s = 45.0");
    if (random_errors) {
        edit("quantum_mps = 1e-3", "quantum_mps = 1e-3\nvrw_mps_rth = 0.01");
        edit("quantum_arcsec = 0.1", "quantum_arcsec = 0.1\narw_deg_rth = 0.003");
        edit("accel_scale_sigma = [0.0, 0.0, 0.0]", "accel_scale_sigma = [1e-4, 1e-4, 1e-4]");
        edit("alpha0_sigma_arcmin = [0.0, 0.0, 0.0]", "alpha0_sigma_arcmin = [5.0, 5.0, 5.0]");
        edit("phase_uniform = false", "phase_uniform = true");
    }
    const std::string path = tmp / (random_errors ? "random.toml" : "short.toml");
    std::ofstream(path) << text;
    return io::load_scenario(path);
}

struct Outputs {
    Campaign campaign;
    std::string json, csv;
};

/// The summary and the CSV as the CLI makes them: from the kept runs, or streamed.
Outputs run_and_report(const Scenario& s, CampaignOptions o, bool keep) {
    const Site site = s.site();
    Outputs out;
    std::ostringstream csv;
    io::McRunStream stream(site,
                           keep ? std::vector<std::ostream*>{} : std::vector<std::ostream*>{&csv});
    o.keep_runs = keep;
    if (!keep) o.sink = [&stream](const McRun& r) { stream(r); };
    out.campaign = run_campaign(s, o);
    if (keep) {
        io::write_montecarlo_csv(csv, out.campaign, &site);
        out.json = io::montecarlo_json(s, out.campaign).dump(2);
    } else {
        const io::McNedStats ned = stream.ned_statistics();
        out.json = io::montecarlo_json(s, out.campaign, &ned).dump(2);
    }
    out.csv = csv.str();
    return out;
}

void expect_same(const Outputs& kept, const Outputs& streamed) {
    EXPECT_EQ(kept.campaign.runs, streamed.campaign.runs);
    EXPECT_EQ(kept.campaign.partial, streamed.campaign.partial);
    EXPECT_EQ(kept.json, streamed.json);
    EXPECT_EQ(kept.csv, streamed.csv);
    EXPECT_TRUE(streamed.campaign.results.empty());
    EXPECT_EQ(static_cast<long>(kept.campaign.results.size()), kept.campaign.runs);
}

}  // namespace

TEST(Streaming, ACampaignWithoutItsRunsGivesTheSameSummaryAndCsv) {
    const TempDir tmp;
    for (const bool random : {false, true}) {
        const Scenario s = short_scenario(tmp, random);
        CampaignOptions o;
        o.runs = 37;  // four full batches and a short one
        o.seed = 5;
        o.threads = 2;
        expect_same(run_and_report(s, o, true), run_and_report(s, o, false));
        o.threads = 1;
        o.batch = 1;
        expect_same(run_and_report(s, o, true), run_and_report(s, o, false));
    }
}

TEST(Streaming, AStoppedCampaignStreamsTheSamePrefix) {
    const TempDir tmp;
    const Scenario s = short_scenario(tmp, true);
    CampaignOptions o;
    o.runs = 100;
    o.seed = 9;
    o.threads = 1;  // one worker: the stop after the 4th poll always leaves 4 batches
    const auto stopped = [&] {
        auto polls = std::make_shared<std::atomic<int>>(0);
        o.stop = [polls] { return polls->fetch_add(1) >= 4; };
        return o;
    };
    const Outputs kept = run_and_report(s, stopped(), true);
    const Outputs streamed = run_and_report(s, stopped(), false);
    EXPECT_TRUE(kept.campaign.partial);
    EXPECT_EQ(kept.campaign.runs, 4 * kMcBatchLanes);
    expect_same(kept, streamed);
}

TEST(Streaming, SpilledRowsGiveTheStatisticsOfSampleStatistics) {
    std::mt19937_64 gen(3);
    std::normal_distribution<double> normal(1e-3, 2e-4);
    const int cols = 5;
    const long rows = 1000;
    SampleColumns spilled(cols, 7), in_memory(cols);  // 993 rows through the temporary file
    std::vector<std::vector<double>> v(cols);
    for (long r = 0; r < rows; ++r) {
        double row[cols];
        for (int i = 0; i < cols; ++i)
            v[static_cast<std::size_t>(i)].push_back(row[i] = normal(gen));
        spilled.add(row);
        in_memory.add(row);
    }
    const auto a = spilled.statistics(), b = in_memory.statistics();
    for (int i = 0; i < cols; ++i) {
        const ErrorStats ref = sample_statistics(v[static_cast<std::size_t>(i)]);
        for (const ErrorStats& e :
             {a[static_cast<std::size_t>(i)], b[static_cast<std::size_t>(i)]}) {
            EXPECT_EQ(std::memcmp(&e.mean, &ref.mean, sizeof(double)), 0);
            EXPECT_EQ(std::memcmp(&e.std, &ref.std, sizeof(double)), 0);
            EXPECT_EQ(std::memcmp(&e.rms, &ref.rms, sizeof(double)), 0);
            EXPECT_EQ(std::memcmp(&e.max_abs, &ref.max_abs, sizeof(double)), 0);
        }
    }
    EXPECT_EQ(SampleColumns(3).statistics().size(), 3u);  // no rows: zeros, no file
}

TEST(Streaming, TheReorderBufferConsumesInOrderWithABoundedBuffer) {
    const long n = 5000, window = 6;
    std::vector<long> seen;
    std::atomic<long> in_flight{0}, most{0};
    OrderedSink<long> sink(window, [&](long position, long& item) {
        EXPECT_EQ(position, item);
        seen.push_back(item);
    });
    std::atomic<long> next{0};
    std::vector<std::thread> pool;
    for (int t = 0; t < 4; ++t)
        pool.emplace_back([&, t] {
            std::mt19937 gen(static_cast<unsigned>(t));
            for (;;) {
                const long k = next.fetch_add(1);
                if (k >= n || !sink.acquire(k)) return;
                // at most `window` positions past the consumed ones are ever produced
                const long ahead = k - sink.consumed();
                long m = most.load();
                while (ahead > m && !most.compare_exchange_weak(m, ahead)) {
                }
                ++in_flight;
                std::this_thread::sleep_for(std::chrono::microseconds(gen() % 50));
                sink.put(k, long{k});
                --in_flight;
            }
        });
    for (auto& th : pool) th.join();
    ASSERT_EQ(static_cast<long>(seen.size()), n);
    for (long k = 0; k < n; ++k) ASSERT_EQ(seen[static_cast<std::size_t>(k)], k);
    EXPECT_LT(most.load(), window);
    EXPECT_EQ(sink.consumed(), n);
}

TEST(Streaming, AStopBeforeTheFirstRunReportsNoRunsAndNoPrediction) {
    const TempDir tmp;
    const Scenario s = short_scenario(tmp, false);
    CampaignOptions o;
    o.runs = kMaxCampaignRuns;  // the set-up is O(1): no per-run array to make before the stop
    o.seed = 1;
    o.threads = 2;
    o.keep_runs = false;
    o.stop = [] { return true; };
    const auto t0 = std::chrono::steady_clock::now();
    const Campaign c = run_campaign(s, o);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
    EXPECT_TRUE(c.partial);
    EXPECT_EQ(c.runs, 0);
    EXPECT_EQ(c.requested_runs, kMaxCampaignRuns);
    EXPECT_TRUE(c.results.empty());
    EXPECT_EQ(c.prediction.source, McPredictionSource::none);
}

TEST(InterruptCli, SigintBeforeAnyRunFinishedWritesNothingAndExits130) {
    // The signal arrives during the set-up: the command waits for its scenario on a FIFO, gets
    // SIGINT there, then the text. The campaign then stops before its first run: no summary of
    // zeros, no CSV, no temporary file, one line on standard error, exit 130.
    TempDir tmp;
    const std::string fifo = tmp / "scenario.toml", err = tmp / "err.txt";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const int writer = ::open(fifo.c_str(), O_RDWR);  // does not wait for the reader
    ASSERT_GE(writer, 0);
    std::vector<std::string> words = {sinsalign::testing::cli_path(),
                                      "montecarlo",
                                      fifo,
                                      "--runs",
                                      "10000000",
                                      "--seed",
                                      "1",
                                      "--threads",
                                      "2",
                                      "-q",
                                      "--json",
                                      tmp / "mc.json",
                                      "--csv",
                                      tmp / "mc.csv"};
    std::vector<char*> argv;
    for (auto& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = ::fork();
    if (pid == 0) {  // a child with every signal unblocked and default, whatever the test has
        sigset_t none;
        sigemptyset(&none);
        ::sigprocmask(SIG_SETMASK, &none, nullptr);
        ::signal(SIGINT, SIG_DFL);
        const int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(fd, 2);
        ::close(writer);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // it waits in read()
    ::kill(pid, SIGINT);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const std::string text =
        sinsalign::testing::read_text(kSrc + "/scenarios/seed_montecarlo.toml");
    ASSERT_EQ(::write(writer, text.data(), text.size()), static_cast<ssize_t>(text.size()));
    ::close(writer);
    int status = 0;
    for (int i = 0; i < 600 && ::waitpid(pid, &status, WNOHANG) == 0; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (::waitpid(pid, &status, WNOHANG) == 0) {  // never hang the suite
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &status, 0);
        FAIL() << "the campaign did not stop";
    }
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string message = sinsalign::testing::read_text(err);
    EXPECT_EQ(sinsalign::testing::exit_status_of(status), 130) << message;
    EXPECT_NE(message.find("interrupted before any run finished"), std::string::npos) << message;
    EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << message;  // one line
    EXPECT_LT(took, 0.6 + 5.0);  // the set-up is not O(runs) and no batch is waited for
    EXPECT_EQ(tmp.entries(), (std::vector<std::string>{"err.txt", "scenario.toml"}));
}

TEST(Streaming, TheSweepStreamWritesTheBytesOfTheWholeDocument) {
    // every prefix of the points (0, some, all: a partial document has "partial" and
    // "points_done" before the points) gives sweep_document's dump(2) and write_sweep_csv
    io::SweepOptions o;
    o.file = kSrc + "/scenarios/seed.toml";
    o.axes = io::sweep_axes({"site.latitude_deg=40,50,65"});
    o.threads = 2;
    o.seed = 3;
    const auto points = io::edited_points(o.file, o.axes, false, "sweep");
    std::vector<long> all = {0, 1, 2};
    const io::SweepEntries entries = io::run_sweep_points(points, all, o, {}, {});
    ASSERT_EQ(entries.size(), 3u);
    for (std::size_t k = 0; k <= entries.size(); ++k) {
        const io::SweepEntries prefix(entries.begin(), entries.begin() + static_cast<long>(k));
        const auto doc = io::sweep_document(o, points, prefix);
        io::SweepStream stream(o, points);
        for (const auto& [p, text] : prefix) stream.add(p, nlohmann::ordered_json::parse(text));
        std::ostringstream json, csv, ref_csv;
        stream.write_json(json);
        stream.write_csv(csv);
        io::write_sweep_csv(ref_csv, o.axes, doc["points"], false);
        EXPECT_EQ(json.str(), doc.dump(2) + "\n") << k;
        EXPECT_EQ(csv.str(), ref_csv.str()) << k;
    }
    io::SweepStream stream(o, points);
    EXPECT_THROW(stream.add(1, nlohmann::ordered_json::object()), std::logic_error);
}
