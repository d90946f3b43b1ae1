// `sinsalign montecarlo FILE --runs N --seed S [--threads K] [--json OUT] [--csv RUNS] [--plot
// DIR]` (issue 6): a Monte Carlo campaign of the scenario's [dispersion] and random sensor errors
// (docs/montecarlo.md). Registered from main.cpp by add_montecarlo_command; the action it stores
// runs inside main's error handling (InputError, std::invalid_argument -> exit 2).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <functional>
#include <iostream>
#include <memory>
#include <string>

#include "io/errors.hpp"
#include "io/montecarlo_report.hpp"
#include "io/output.hpp"
#include "io/scenario_toml.hpp"

namespace {

using namespace sinsalign;

struct MonteCarloOptions {
    std::string file;
    long runs = 0;
    std::string seed;
    int threads = 0;
    std::string json;
    std::string csv;
    std::string plot;
    bool quiet = false;
};

/// The campaign seed: a decimal integer in [0, 2^64 − 1], nothing else (no sign, no wrap-around).
std::uint64_t parse_seed(const std::string& text) {
    std::uint64_t v = 0;
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, v);
    if (text.empty() || ec != std::errc() || ptr != end)
        throw io::InputError("montecarlo: --seed " + text +
                             ": must be a decimal integer in [0, 18446744073709551615]");
    return v;
}

int run_montecarlo(const MonteCarloOptions& o) {
    const Scenario s = io::load_scenario(o.file);
    const std::uint64_t seed = parse_seed(o.seed);
    if (o.runs < 1 || o.runs > 10000000)
        throw io::InputError("montecarlo: --runs " + std::to_string(o.runs) +
                             ": must be in [1, 10000000]");
    if (o.threads < 0 || o.threads > 1024)
        throw io::InputError("montecarlo: --threads " + std::to_string(o.threads) +
                             ": must be in [0, 1024] (0 = all cores)");
    io::check_output_paths({&o.json, &o.csv});
    io::check_output_directory(o.plot);

    const bool tty = ::isatty(STDERR_FILENO) != 0;
    const auto t0 = std::chrono::steady_clock::now();
    const auto seconds = [&t0]() {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    ProgressCallback progress;
    if (tty) {
        progress = [&seconds](long done, long total) {
            std::fprintf(stderr, "\rmontecarlo: %ld/%ld runs, %.1f s", done, total, seconds());
            if (done == total) std::fputc('\n', stderr);
            std::fflush(stderr);
        };
    }
    CampaignOptions co;
    co.runs = o.runs;
    co.seed = seed;
    co.threads = o.threads;
    const Campaign c = run_campaign(s, co, progress);
    const double elapsed = seconds();

    const auto summary = [&]() {
        auto j = io::montecarlo_json(s, c);
        j["scenario_file"] = o.file;
        return j;
    };
    if (!o.quiet && o.json != "-") {
        io::print_montecarlo_table(std::cout, c);
        std::printf("%ld runs in %.3f s on %d threads (%.1f runs/s)\n", c.runs, elapsed, c.threads,
                    static_cast<double>(c.runs) / elapsed);
    }
    io::OutputTransaction out;  // every output of the command, or none
    if (!o.json.empty())
        out.add(o.json, [&](std::ostream& os) { os << summary().dump(2) << '\n'; });
    if (!o.csv.empty()) out.add(o.csv, [&](std::ostream& os) { io::write_montecarlo_csv(os, c); });
    if (!o.plot.empty())
        io::plot_with_tool(
            out, "plot_montecarlo.py", o.plot, "runs.csv",
            [&](std::ostream& os) { io::write_montecarlo_csv(os, c); }, "summary.json",
            [&](std::ostream& os) { os << summary().dump(2) << '\n'; });
    out.commit();
    return 0;
}

}  // namespace

/// Registers `montecarlo` on `app`; when it is the parsed subcommand, `action` becomes the
/// function that runs it (it throws io::InputError / std::invalid_argument on bad input).
void add_montecarlo_command(CLI::App& app, std::function<int()>& action) {
    auto o = std::make_shared<MonteCarloOptions>();
    auto* mc = app.add_subcommand(
        "montecarlo",
        "Monte Carlo campaign: dispersion and random sensor errors, error statistics");
    mc->add_option("FILE", o->file, "scenario file (TOML) with a [dispersion] table")->required();
    mc->add_option("--runs", o->runs, "number of runs N (1 to 10^7)")->required();
    mc->add_option("--seed", o->seed, "campaign seed S (0 to 2^64-1); run k depends on (S, k) only")
        ->required();
    mc->add_option("--threads", o->threads, "worker threads (default 0 = all cores)");
    mc->add_option("--json", o->json, "write the summary as JSON ('-' = standard output)");
    mc->add_option("--csv", o->csv, "write one row per run as CSV");
    mc->add_option("--plot", o->plot, "draw histograms and scatter plots into this directory");
    mc->add_flag("-q,--quiet", o->quiet, "do not print the table");
    mc->callback([o, &action] { action = [o] { return run_montecarlo(*o); }; });
}
