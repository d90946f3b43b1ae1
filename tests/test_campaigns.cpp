// Issue 15: the lock-step batch equals the scalar path bit for bit; a stopped campaign keeps the
// finished prefix; the progress line; `sweep` (a point equals `align` of the edited file, an
// unknown key is refused); `mpirun -np 2/3` equals one process with one thread (skipped only
// when mpirun is not installed); SIGINT leaves a valid partial summary.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "io/progress.hpp"
#include "io/scenario_toml.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/sim/montecarlo.hpp"

using namespace sinsalign;
namespace fs = std::filesystem;

namespace {

const std::string kSrc = SINSALIGN_SOURCE_DIR;
const std::string kCli = SINSALIGN_CLI;

const Scenario& mc_scenario() {
    static const Scenario s = io::load_scenario(kSrc + "/scenarios/seed_montecarlo.toml");
    return s;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_same_run(const McRun& a, const McRun& b) {
    EXPECT_EQ(a.index, b.index);
    EXPECT_EQ(a.stream_seed, b.stream_seed);
    for (int i = 0; i < kMcErrorCount; ++i) {
        EXPECT_TRUE(same_bits(a.filter[i], b.filter[i]))
            << "run " << a.index << " filter " << i << ": " << a.filter[i] << " vs " << b.filter[i];
        EXPECT_TRUE(same_bits(a.analytic[i], b.analytic[i]))
            << "run " << a.index << " analytic " << i;
    }
    for (int i = 0; i < 3; ++i) {
        EXPECT_TRUE(same_bits(a.values.accel_bias_mps2[i], b.values.accel_bias_mps2[i]));
        EXPECT_TRUE(same_bits(a.values.gyro_drift_radps[i], b.values.gyro_drift_radps[i]));
    }
}

fs::path temp_dir() {
    const fs::path d =
        fs::temp_directory_path() / ("sinsalign_campaigns_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
}

std::string read_file(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

int shell(const std::string& cmd) {
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/// The MPI launcher, or "" when none is installed (then the MPI tests skip).
std::string mpirun() {
#ifdef SINSALIGN_MPIEXEC
    if (fs::exists(SINSALIGN_MPIEXEC)) return SINSALIGN_MPIEXEC;
#endif
    if (shell("command -v mpirun >/dev/null 2>&1") == 0) return "mpirun";
    return "";
}

std::string mpi_prefix(int ranks) {
    return mpirun() + " --allow-run-as-root --oversubscribe -np " + std::to_string(ranks) + " ";
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The core: batch == scalar, stop keeps the prefix

TEST(McBatch, EqualsTheScalarRunBitForBit) {
    std::vector<long> idx;
    for (long i = 0; i < 10; ++i) idx.push_back(3 * i + 1);  // 8 lanes + 2 lanes, gaps
    const auto batch = run_monte_carlo_batch(mc_scenario(), 7, idx);
    ASSERT_EQ(batch.size(), idx.size());
    for (std::size_t k = 0; k < idx.size(); ++k)
        expect_same_run(batch[k], run_monte_carlo_one(mc_scenario(), 7, idx[k]));
}

TEST(McBatch, EqualsTheScalarRunWithRandomErrorsAndSway) {
    Scenario s = mc_scenario();
    s.random.gyro_arw_radprs = units::deg_rth_to_rad_rts(0.003);
    s.random.accel_bias_instability_mps2 = 1e-4;
    s.random.accel_bias_correlation_s = 100.0;
    s.sway.amplitude_rad = Vec3(1e-4, 2e-4, 0.5e-4);
    s.sway.frequency_hz = 0.7;
    s.sway.lever_arm_m = Vec3(0.1, 2.0, 0.0);
    const std::vector<long> idx = {0, 1, 2};
    const auto batch = run_monte_carlo_batch(s, 11, idx);
    for (std::size_t k = 0; k < idx.size(); ++k)
        expect_same_run(batch[k], run_monte_carlo_one(s, 11, idx[k]));
}

TEST(McBatch, CampaignStatisticsDoNotDependOnBatchOrThreads) {
    CampaignOptions a;
    a.runs = 12;
    a.seed = 5;
    a.threads = 1;
    a.batch = 1;  // the scalar path
    CampaignOptions b = a;
    b.threads = 2;
    b.batch = 0;
    const Campaign ca = run_campaign(mc_scenario(), a), cb = run_campaign(mc_scenario(), b);
    ASSERT_EQ(ca.results.size(), cb.results.size());
    for (std::size_t k = 0; k < ca.results.size(); ++k)
        expect_same_run(ca.results[k], cb.results[k]);
    for (int i = 0; i < kMcErrorCount; ++i) {
        EXPECT_TRUE(same_bits(ca.filter_stats[i].mean, cb.filter_stats[i].mean));
        EXPECT_TRUE(same_bits(ca.filter_stats[i].std, cb.filter_stats[i].std));
    }
    EXPECT_FALSE(ca.partial);
    EXPECT_EQ(ca.runs, 12);
}

TEST(McCampaign, StopKeepsTheFinishedPrefixAndEqualsTheShorterCampaign) {
    CampaignOptions o;
    o.runs = 40;
    o.seed = 9;
    o.threads = 2;
    std::atomic<int> polls{0};
    o.stop = [&polls] { return polls.fetch_add(1) >= 3; };  // after three batches started
    const Campaign c = run_campaign(mc_scenario(), o);
    ASSERT_TRUE(c.partial);
    ASSERT_GT(c.runs, 0);
    ASSERT_LT(c.runs, 40);
    EXPECT_EQ(c.requested_runs, 40);
    ASSERT_EQ(static_cast<long>(c.results.size()), c.runs);
    for (long k = 0; k < c.runs; ++k) EXPECT_EQ(c.results[static_cast<std::size_t>(k)].index, k);
    CampaignOptions shorter;
    shorter.runs = c.runs;
    shorter.seed = 9;
    shorter.threads = 1;
    const Campaign d = run_campaign(mc_scenario(), shorter);
    for (int i = 0; i < kMcErrorCount; ++i) {
        EXPECT_TRUE(same_bits(c.filter_stats[i].mean, d.filter_stats[i].mean));
        EXPECT_TRUE(same_bits(c.filter_stats[i].std, d.filter_stats[i].std));
        EXPECT_TRUE(same_bits(c.analytic_stats[i].rms, d.analytic_stats[i].rms));
    }
}

TEST(Progress, LineHasPercentRateAndTimeLeft) {
    io::Progress p("montecarlo", 200, "runs", false, 5.0, nullptr);
    const std::string l = p.line(50, 10.0);
    EXPECT_NE(l.find("25.0%"), std::string::npos) << l;
    EXPECT_NE(l.find("50/200 runs"), std::string::npos) << l;
    EXPECT_NE(l.find("5.0 runs/s"), std::string::npos) << l;
    EXPECT_NE(l.find("30s left"), std::string::npos) << l;
}

TEST(Progress, PlainLinesWhenNotATerminal) {
    std::FILE* f = std::tmpfile();
    ASSERT_NE(f, nullptr);
    {
        io::Progress p("sweep", 10, "runs", false, 0.0, f);
        p.set_terminal(false);
        p.update(3);
        p.finish(10);
    }
    std::rewind(f);
    char buf[512] = {};
    const std::size_t n = std::fread(buf, 1, sizeof buf - 1, f);
    std::fclose(f);
    const std::string s(buf, n);
    EXPECT_EQ(s.find('\r'), std::string::npos) << s;
    EXPECT_NE(s.find("sweep:  30.0% 3/10"), std::string::npos) << s;
    EXPECT_NE(s.find("100.0% 10/10"), std::string::npos) << s;
}

// ---------------------------------------------------------------------------------------------
// sweep

TEST(SweepCli, APointEqualsAlignOfTheEditedFile) {
    const fs::path d = temp_dir();
    const std::string seed = kSrc + "/scenarios/seed.toml";
    const fs::path sj = d / "sweep.json", csv = d / "sweep.csv";
    ASSERT_EQ(shell("'" + kCli + "' sweep '" + seed +
                    "' --set site.latitude_deg=40,65 --set "
                    "body.alpha0_arcmin[1]=540,600 --seed 3 --threads 2 -q --json '" +
                    sj.string() + "' --csv '" + csv.string() + "' 2>/dev/null"),
              0);
    const auto doc = nlohmann::ordered_json::parse(read_file(sj));
    ASSERT_EQ(doc["points"].size(), 4u);
    EXPECT_FALSE(doc.contains("partial"));
    const auto& p = doc["points"][3];  // the last: latitude 65, alpha_y 600
    EXPECT_EQ(p["set"]["site.latitude_deg"].get<double>(), 65.0);
    EXPECT_EQ(p["set"]["body.alpha0_arcmin[1]"].get<double>(), 600.0);
    EXPECT_TRUE(p.contains("analytic"));
    // the edited file: the same text with those two values
    std::string text = read_file(seed);
    const auto lat = text.find("latitude_deg = 45.0");
    ASSERT_NE(lat, std::string::npos);
    text.replace(lat, 19, "latitude_deg = 65.0");
    const auto al = text.find("alpha0_arcmin = [360.0, 540.0, 2820.0]");
    ASSERT_NE(al, std::string::npos);
    text.replace(al, 38, "alpha0_arcmin = [360.0, 600.0, 2820.0]");
    const fs::path edited = d / "edited.toml", aj = d / "align.json";
    std::ofstream(edited) << text;
    ASSERT_EQ(shell("'" + kCli + "' align '" + edited.string() + "' --seed 3 -q --json '" +
                    aj.string() + "'"),
              0);
    auto a = nlohmann::ordered_json::parse(read_file(aj));
    // a sweep's points, like a campaign's runs, do not measure the readings' noise (align does,
    // for the observers' sigma): everything else of the filter part is the same, bit for bit
    ASSERT_TRUE(a["filter"].contains("measured_noise"));
    for (const char* k : {"sigma", "sigma_note", "measured_noise"}) a["filter"].erase(k);
    EXPECT_EQ(p["filter"].dump(), a["filter"].dump());
    EXPECT_EQ(p["analytic"].dump(), a["analytic"].dump());
    const std::string rows = read_file(csv);
    EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n'), 5);
}

TEST(SweepCli, UnknownKeyIsRefusedBeforeAnyRun) {
    const fs::path d = temp_dir();
    const fs::path out = d / "bad_sweep.json", err = d / "bad_sweep.err";
    std::remove(out.c_str());
    const int rc = shell("'" + kCli + "' sweep '" + kSrc +
                         "/scenarios/seed.toml' --set "
                         "site.latitude_dgr=40,50 --json '" +
                         out.string() + "' >/dev/null 2>'" + err.string() + "'");
    EXPECT_EQ(rc, 2);
    EXPECT_NE(read_file(err).find("latitude_dgr"), std::string::npos) << read_file(err);
    EXPECT_FALSE(fs::exists(out));
    // a value out of the envelope: the reader's message too
    EXPECT_EQ(shell("'" + kCli + "' sweep '" + kSrc +
                    "/scenarios/seed.toml' --set "
                    "site.latitude_deg=40,95 -q >/dev/null 2>&1"),
              2);
}

// ---------------------------------------------------------------------------------------------
// MPI: the same bits as one process with one thread

TEST(MpiCli, MontecarloOnThreeRanksEqualsOneThread) {
    if (mpirun().empty()) GTEST_SKIP() << "mpirun is not installed";
    const fs::path d = temp_dir();
    const std::string scen = kSrc + "/scenarios/seed_montecarlo.toml";
    const fs::path one = d / "mc_one.json", three = d / "mc_three.json";
    const fs::path c1 = d / "mc_one.csv", c3 = d / "mc_three.csv";
    ASSERT_EQ(shell("'" + kCli + "' montecarlo '" + scen +
                    "' --runs 20 --seed 4 --threads 1 -q --json '" + one.string() + "' --csv '" +
                    c1.string() + "'"),
              0);
    ASSERT_EQ(shell(mpi_prefix(3) + "'" + kCli + "' montecarlo '" + scen +
                    "' --runs 20 --seed 4 --threads 1 -q --json '" + three.string() + "' --csv '" +
                    c3.string() + "'"),
              0);
    const std::string a = read_file(one), b = read_file(three);
    ASSERT_FALSE(a.empty());
    EXPECT_EQ(a, b);
    EXPECT_EQ(read_file(c1), read_file(c3));
}

TEST(MpiCli, SweepOnTwoAndThreeRanksEqualsOneThread) {
    if (mpirun().empty()) GTEST_SKIP() << "mpirun is not installed";
    const fs::path d = temp_dir();
    const std::string seed = kSrc + "/scenarios/seed.toml";
    const std::string args =
        " sweep '" + seed +
        "' --set disturbance.frequency_hz=0.2,0.25,0.3 --seed 2 --threads 1 -q --json ";
    const fs::path one = d / "sw_one.json", two = d / "sw_two.json";
    ASSERT_EQ(shell("'" + kCli + "'" + args + "'" + one.string() + "'"), 0);
    ASSERT_EQ(shell(mpi_prefix(2) + "'" + kCli + "'" + args + "'" + two.string() + "'"), 0);
    EXPECT_EQ(read_file(one), read_file(two));
    // a campaign per point, its runs over three ranks
    const std::string mc = kSrc + "/scenarios/seed_montecarlo.toml";
    const std::string margs =
        " sweep '" + mc +
        "' --set site.latitude_deg=40,50 --runs 9 --seed 2 --threads 1 -q --json ";
    const fs::path m1 = d / "swm_one.json", m3 = d / "swm_three.json";
    ASSERT_EQ(shell("'" + kCli + "'" + margs + "'" + m1.string() + "'"), 0);
    ASSERT_EQ(shell(mpi_prefix(3) + "'" + kCli + "'" + margs + "'" + m3.string() + "'"), 0);
    EXPECT_EQ(read_file(m1), read_file(m3));
    const auto doc = nlohmann::ordered_json::parse(read_file(m1));
    ASSERT_EQ(doc["points"].size(), 2u);
    EXPECT_TRUE(doc["points"][0].contains("errors"));
    EXPECT_EQ(doc["points"][0]["runs"].get<long>(), 9);
}

// ---------------------------------------------------------------------------------------------
// SIGINT: a valid partial summary, equal to the campaign of the finished runs

namespace {

enum class SignalTo { group, leader };

/// Starts `cmd` in its own process group, sends `sig` after `after_s` to the group or to its
/// leader alone (as Ctrl-C reaches mpirun: each rank has a process group of its own); returns
/// the exit status of the shell (the command's) and the seconds from the signal to the exit.
std::pair<int, double> signal_after(const std::string& cmd, double after_s, int sig,
                                    SignalTo to = SignalTo::group) {
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::setpgid(0, 0);
        ::execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
        ::_exit(127);
    }
    ::setpgid(pid, pid);
    std::this_thread::sleep_for(std::chrono::duration<double>(after_s));
    const auto t0 = std::chrono::steady_clock::now();
    ::kill(to == SignalTo::group ? -pid : pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return {WIFEXITED(status) ? WEXITSTATUS(status)
                              : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0),
            took};
}

int interrupt_after(const std::string& cmd, double after_s, int sig) {
    return signal_after(cmd, after_s, sig).first;
}

void check_partial(const fs::path& json, const std::string& scen, int expected_status, int status,
                   const std::string& prefix) {
    EXPECT_EQ(status, expected_status);
    const auto doc = nlohmann::ordered_json::parse(read_file(json));
    ASSERT_TRUE(doc.contains("partial")) << "the campaign finished before the signal";
    EXPECT_TRUE(doc["partial"].get<bool>());
    const long k = doc["runs"].get<long>();
    EXPECT_EQ(doc["requested_runs"].get<long>(), 100000);
    ASSERT_GT(k, 0);
    // the same numbers as a campaign of k runs
    const fs::path full = json.string() + ".k.json";
    ASSERT_EQ(shell(prefix + "'" + kCli + "' montecarlo '" + scen + "' --runs " +
                    std::to_string(k) + " --seed 6 -q --json '" + full.string() + "'"),
              0);
    const auto ref = nlohmann::ordered_json::parse(read_file(full));
    EXPECT_EQ(doc["errors"].dump(), ref["errors"].dump());
    EXPECT_EQ(doc["analytic_errors"].dump(), ref["analytic_errors"].dump());
}

}  // namespace

TEST(InterruptCli, SigintWritesThePartialSummary) {
    const fs::path d = temp_dir();
    const std::string scen = kSrc + "/scenarios/seed_montecarlo.toml";
    const fs::path out = d / "mc_int.json";
    std::remove(out.c_str());
    const auto t0 = std::chrono::steady_clock::now();
    const int status =
        interrupt_after("'" + kCli + "' montecarlo '" + scen +
                            "' --runs 100000 --seed 6 --threads 2 -q --json '" + out.string() + "'",
                        2.0, SIGINT);
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(took, 2.0 + 2.0);  // stops within about a second
    check_partial(out, scen, 130, status, "");
}

TEST(InterruptCli, SigtermUnderMpiStopsEveryRank) {
    if (mpirun().empty()) GTEST_SKIP() << "mpirun is not installed";
    const fs::path d = temp_dir();
    const std::string scen = kSrc + "/scenarios/seed_montecarlo.toml";
    const fs::path out = d / "mc_int_mpi.json";
    std::remove(out.c_str());
    const int status =
        interrupt_after(mpi_prefix(2) + "'" + kCli + "' montecarlo '" + scen +
                            "' --runs 100000 --seed 6 --threads 1 -q --json '" + out.string() + "'",
                        4.0, SIGTERM);
    // mpirun itself reports the ranks' status (143) or its own for a forwarded signal
    EXPECT_NE(status, 0);
    check_partial(out, scen, status, status, "");
}

namespace {

/// The seed's Monte Carlo case with random sensor errors and a sway: a batch of 8 runs takes
/// 1.5 s of CPU here, longer than the 1 s Open MPI's mpirun waits between forwarding a signal
/// to the ranks and killing them (odls_base_sigkill_timeout).
fs::path slow_campaign_scenario(const fs::path& d) {
    std::string text = read_file(kSrc + "/scenarios/seed_montecarlo.toml");
    const auto insert_after = [&text](const std::string& at, const std::string& what) {
        const std::size_t k = text.find(at);
        if (k != std::string::npos) text.insert(k + at.size(), what);
    };
    insert_after("[accel]\n", "vrw_mps_rth = 0.05\n");
    insert_after(
        "[gyro]\n",
        "arw_deg_rth = 0.003\nbias_instability_degph = 0.01\nbias_correlation_s = 300.0\n");
    text +=
        "\n[sway]\namplitude_arcsec = [20.0, 10.0, 5.0]\nfrequency_hz = 0.7\n"
        "lever_arm_m = [0.1, 2.0, 0.0]\nrandom_rms_arcsec = [5.0, 5.0, 5.0]\n"
        "random_frequency_hz = 0.3\nrandom_damping = 0.2\n";
    const fs::path p = d / "slow_mc.toml";
    std::ofstream(p) << text;
    return p;
}

}  // namespace

TEST(InterruptCli, CtrlCOnMpirunWritesThePartialSummaryWithinTheGrace) {
    // issue 21, F9: SIGINT to mpirun alone. Open MPI 4.1 sends the ranks SIGCONT, 1 s later
    // SIGTERM and about 1 s after that SIGKILL, while a batch of this case takes longer: the
    // ranks must take the finished runs without waiting for the batch in flight (2 ranks, and
    // the one rank of -np 1)
    if (mpirun().empty()) GTEST_SKIP() << "mpirun is not installed";
    const fs::path d = temp_dir() / "ctrl_c_mpirun";
    fs::create_directories(d);
    const fs::path scen = slow_campaign_scenario(d), json = d / "mc.json", csv = d / "mc.csv";
    for (const int ranks : {2, 1}) {
        SCOPED_TRACE("ranks " + std::to_string(ranks));
        const std::string cmd = mpi_prefix(ranks) + "'" + kCli + "' montecarlo '" + scen.string() +
                                "' --runs 1000 --seed 3 --threads 1 -q --json '" + json.string() +
                                "' --csv '" + csv.string() + "'";
        std::pair<int, double> r{0, 0.0};
        for (const double after_s : {6.0, 12.0}) {  // again, later, if no batch was done in time
            fs::remove(json);
            fs::remove(csv);
            r = signal_after(cmd, after_s, SIGINT, SignalTo::leader);
            if (fs::exists(json)) break;
        }
        // Open MPI's mpirun exits 1 after a signal whatever its ranks return (its handler sets
        // its status before it signals them); the ranks end with 143 (they get SIGTERM)
        EXPECT_NE(r.first, 0);
        EXPECT_LT(r.second, 5.0);
        ASSERT_TRUE(fs::exists(json)) << "no summary written (mpirun status " << r.first << ")";
        const auto doc = nlohmann::ordered_json::parse(read_file(json));
        ASSERT_TRUE(doc.contains("partial"));
        EXPECT_TRUE(doc["partial"].get<bool>());
        EXPECT_EQ(doc["requested_runs"].get<long>(), 1000);
        const long k = doc["runs"].get<long>();
        EXPECT_GT(k, 0);
        EXPECT_LT(k, 1000);
        std::istringstream rows(read_file(csv));
        long lines = 0;
        for (std::string line; std::getline(rows, line);) ++lines;
        EXPECT_EQ(lines, k + 1);  // the header and one row per run of the summary
    }
}

TEST(MpiCli, ARefusalUnderMpiEndsEveryRankWithItsStatus) {
    // an error of any rank ends them all (MPI_Abort with the status): none is left waiting in a
    // collective, and mpirun exits with the refusal's 2, the message naming the rank
    if (mpirun().empty()) GTEST_SKIP() << "mpirun is not installed";
    const fs::path d = temp_dir();
    const fs::path err = d / "mpi_refusal.err";
    const int rc = shell("timeout 120 " + mpi_prefix(2) + "'" + kCli + "' montecarlo '" + kSrc +
                         "/scenarios/seed_montecarlo.toml' --runs 4 --seed 1 --threads 1 -q "
                         "--json /nonexistent_dir_of_sinsalign/x.json 2>'" +
                         err.string() + "'");
    EXPECT_EQ(rc, 2) << read_file(err);
    EXPECT_NE(read_file(err).find("(rank "), std::string::npos) << read_file(err);
    EXPECT_NE(read_file(err).find("/nonexistent_dir_of_sinsalign"), std::string::npos);
}
